"""The closed-loop commands: `simulate --route`, `reproduce`, and the `demo`."""

import os

import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax.control.presets import (
    DEFAULT_PRESETS,
    TWO_VALVE_KINDS,
    build_controller,
    preset_gains,
)
from servopneu_jax.io.errors import InputError
from servopneu_jax.io.gains_json import gains_settings, read_gains_json
from servopneu_jax.io.trace_csv import write_trace_csv
from servopneu_jax.metrics import result_metrics
from servopneu_jax.plant.models import get_model
from servopneu_jax.routes import (
    SAMPLE_TIME,
    SampledRoute,
    named_route,
    read_route_csv,
    thesis_route,
)
from servopneu_jax.sensors.measurement import Sensors
from servopneu_jax.sim.closed_loop import simulate_closed_loop
from servopneu_jax.sim.integrator import FixedStepIntegrator


def choose_controller(controller, preset, gains_path):
    """(kind, gains, description, the gains file's recorded settings) from --controller /
    --preset / --gains, checked for conflicts.

    Example (no option: the two-valve controller with the thesis's universal tuning, K_pos = 35
    1/s of Table 3.3; a preset and a gains file together are refused):

    >>> kind, gains, described, recorded = choose_controller(None, None, None)
    >>> kind, described, recorded, round(float(gains.K_pos), 1)
    ('two-valve', 'universal preset', {}, 35.0)
    >>> choose_controller(None, "universal", "gains.json")
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: give either --preset or --gains, not both
    """
    if gains_path is not None:
        if preset is not None:
            raise InputError("give either --preset or --gains, not both")
        kind, gains, document = read_gains_json(gains_path)
        if controller is not None and controller != kind:
            raise InputError(f"{gains_path} holds gains for the {kind} controller, "
                             f"not for --controller {controller}")
        return kind, gains, f"gains from {gains_path}", gains_settings(document, kind,
                                                                        gains_path)
    kind = controller or "two-valve"
    preset = preset or DEFAULT_PRESETS[kind]
    return kind, preset_gains(kind, preset), f"{preset} preset", {}


def load_route(name_or_path, shape, seed):
    """A `SampledRoute` from a route name or a CSV path (`t_s,xref_m`).

    Example (the thesis-like S-curve route, sampled at 1 kHz):

    >>> route = load_route("thesis", "scurve", seed=0)
    >>> route.name, len(route.x_ref), route.duration
    ('thesis-scurve', 24500, 24.5)
    """
    if name_or_path.endswith(".csv") or os.path.sep in name_or_path:
        return read_route_csv(name_or_path)
    return named_route(name_or_path, shape=shape, seed=seed).sampled()


def fit_duration(route, duration):
    """The route cut or extended (holding its last set-point) to `duration` [s].

    Example (the thesis route's first 2 s; a negative duration is refused):

    >>> route = fit_duration(load_route("thesis", "scurve", seed=0), 2.0)
    >>> len(route.x_ref), route.duration
    (2000, 2.0)
    >>> fit_duration(route, -1.0)
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: --duration must lie in (0, 3600] s, got -1
    """
    if duration is None:
        return route
    if not 0 < duration <= 3600:
        raise InputError(f"--duration must lie in (0, 3600] s, got {duration:g}")
    n = int(round(duration / SAMPLE_TIME))
    x_ref, v_ref = route.x_ref[:n], route.v_ref[:n]
    if n > len(x_ref):
        x_ref = np.concatenate([x_ref, np.full(n - len(x_ref), x_ref[-1])])
        v_ref = np.concatenate([v_ref, np.zeros(n - len(v_ref))])
    return SampledRoute(x_ref=x_ref, v_ref=v_ref, name=route.name)


def two_valve_settings(kind, strategy=2, volume_scaling=False):
    """The `build_controller` settings of --strategy and --volume-scaling, which apply to the
    controllers built on the two-valve one (InputError for another kind).

    Example (the volume-scaled kind is the two-valve one with its loops scaled by volume):

    >>> two_valve_settings("two-valve"), two_valve_settings("volume-scaled")
    ({'strategy': 2}, {'strategy': 2, 'volume_scaling': True})
    >>> two_valve_settings("classical")
    {}
    >>> two_valve_settings("classical", strategy=1)
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: --strategy and --volume-scaling apply to the two-valve, scheduled, fine, volume-scaled controllers only
    """
    if kind not in TWO_VALVE_KINDS:
        if strategy != 2 or volume_scaling:
            raise InputError(f"--strategy and --volume-scaling apply to the "
                             f"{', '.join(TWO_VALVE_KINDS)} controllers only")
        return {}
    return {"strategy": strategy,
            **({"volume_scaling": True} if volume_scaling or kind == "volume-scaled" else {})}


def controller_from_args(args):
    """(kind, gains, description, `build_controller` settings) of --controller / --preset /
    --gains / --strategy / --volume-scaling, the gains file's recorded settings included.

    Example (`servopneu simulate --controller fine --strategy 1 ...`):

    >>> from servopneu_jax.cli.main import build_parser
    >>> args = build_parser().parse_args(["simulate", "--route", "thesis", "--out", "t.csv",
    ...                                   "--controller", "fine", "--strategy", "1"])
    >>> kind, gains, described, settings = controller_from_args(args)
    >>> kind, described, settings
    ('fine', 'universal preset', {'strategy': 1})
    """
    kind, gains, described, recorded = choose_controller(args.controller, args.preset,
                                                         args.gains)
    settings = two_valve_settings(kind, args.strategy,
                                  args.volume_scaling or recorded.get("volume_scaling", False))
    return kind, gains, described, settings


def closed_loop(params, kind, gains, route, seed, model="full", substeps=10, settings=None,
                ideal_sensors=False):
    """Run one closed-loop simulation (`settings`: `two_valve_settings`); raises
    NumericalFailure if it went non-finite.

    Example (the thesis route's first 2 s, its 50-mm S-curve, at 4 kg with the two-valve
    controller's universal tuning; the commands stay within the valves' 0-10 V):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> route = fit_duration(load_route("thesis", "scurve", seed=0), 2.0)
    >>> result = closed_loop(thesis_params(), "two-valve", preset_gains("two-valve"), route,
    ...                      seed=0)
    >>> result.u_A.shape, 0.0 <= float(result.u_A.min()) <= float(result.u_A.max()) <= 10.0
    ((2000,), True)
    >>> round(1e3 * float(result.states.x[-1]), 1)  # [mm]
    50.0
    """
    from servopneu_jax.cli.commands import raise_if_nonfinite

    controller = build_controller(kind, **(settings or {}))
    run = jax.jit(lambda p, g, xr, vr, key: simulate_closed_loop(
        get_model(model), p, controller, g, xr, vr, key, sensors=Sensors(ideal=ideal_sensors),
        integrator=FixedStepIntegrator(substeps=substeps)))
    result = run(params, gains, jnp.asarray(route.x_ref), jnp.asarray(route.v_ref),
                 jax.random.key(seed))
    raise_if_nonfinite(result)
    return result


def write_closed_loop_csv(path, result, metadata):
    """One row per sample k: the state at t_k, what the controller saw and what it sent.

    Example (the columns of `closed_loop`'s example run, written with its metadata):

    >>> import pathlib, tempfile
    >>> from servopneu_jax.plant.params import thesis_params
    >>> route = fit_duration(load_route("thesis", "scurve", seed=0), 2.0)
    >>> result = closed_loop(thesis_params(), "two-valve", preset_gains("two-valve"), route,
    ...                      seed=0)
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "trace.csv"
    >>> write_closed_loop_csv(path, result, {"controller": "two-valve", "mass_kg": 4.0})
    >>> print("".join(path.read_text().splitlines(keepends=True)[:3]), end="")
    # controller = two-valve
    # mass_kg = 4.0
    t_s,xref_m,vref_m_s,x_m,v_m_s,pA_Pa,pB_Pa,TA_K,TB_K,z_m,xmeas_m,pAmeas_Pa,pBmeas_Pa,vhat_m_s,ahat_m_s2,uA_V,uB_V,direction_sign
    """
    n = len(np.asarray(result.x_ref))
    s = result.states
    write_trace_csv(path, {
        "t_s": np.arange(n) * SAMPLE_TIME, "xref_m": result.x_ref, "vref_m_s": result.v_ref,
        "x_m": np.asarray(s.x)[:n], "v_m_s": np.asarray(s.v)[:n], "pA_Pa": np.asarray(s.p_A)[:n],
        "pB_Pa": np.asarray(s.p_B)[:n], "TA_K": np.asarray(s.T_A)[:n],
        "TB_K": np.asarray(s.T_B)[:n], "z_m": np.asarray(s.z)[:n],
        "xmeas_m": result.x_measured, "pAmeas_Pa": result.p_A_measured,
        "pBmeas_Pa": result.p_B_measured, "vhat_m_s": np.asarray(result.estimates)[:, 1],
        "ahat_m_s2": np.asarray(result.estimates)[:, 2], "uA_V": result.u_A, "uB_V": result.u_B,
        "direction_sign": np.asarray(result.controller_states.direction),
    }, metadata=metadata)


def print_summary(summary, prefix="  "):
    """Print a route summary (`metrics.route_summary` keys) as one line, lengths in mm.

    Example (one 10-mm step that ends 0.1 mm past its set-point, as in `route_summary`'s):

    >>> import numpy as np
    >>> from servopneu_jax.metrics import move_metrics, route_summary
    >>> x_ref = np.r_[np.zeros(100), np.full(900, 0.01)]
    >>> x = np.r_[np.zeros(100), np.full(100, 0.0105), np.full(800, 0.0101)]
    >>> print_summary(route_summary(move_metrics(x, x_ref, np.zeros(1000), np.zeros(1000))))
      1 moves: max e_ss 0.100 mm (mean 0.100 mm), max overshoot 5.0 % (mean 5.0 %), hunting in 0 moves, stable
    """
    print(f"{prefix}{summary['moves']} moves: max e_ss {1e3 * summary['max_ess_m']:.3f} mm "
          f"(mean {1e3 * summary['mean_ess_m']:.3f} mm), max overshoot "
          f"{summary['max_overshoot_pct']:.1f} % (mean {summary['avg_overshoot_pct']:.1f} %), "
          f"hunting in {summary['hunting_count']} moves, "
          f"{'UNSTABLE' if summary['unstable'] else 'stable'}")


def run_closed_loop_simulation(args, params):
    """`servopneu simulate --route ...`: the closed loop at 1 kHz, the trace CSV, the route's
    metrics.

    Example (the thesis route's first 2 s, as in `closed_loop`'s example):

    >>> import pathlib, tempfile
    >>> from servopneu_jax.cli.main import build_parser
    >>> from servopneu_jax.plant.params import thesis_params
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "trace.csv"
    >>> args = build_parser().parse_args(["simulate", "--route", "thesis", "--duration", "2",
    ...                                   "--out", str(out)])
    >>> run_closed_loop_simulation(args, thesis_params())  # doctest: +ELLIPSIS
    wrote ...trace.csv (2000 samples, 2 s, two-valve controller, universal preset, route thesis-scurve, 4 kg)
      1 moves: max e_ss 0.003 mm (mean 0.003 mm), max overshoot 0.0 % (mean 0.0 %), hunting in 0 moves, stable
    0
    """
    if not 1 <= args.substeps <= 1000:
        raise InputError(f"--substeps must lie in 1..1000, got {args.substeps}")
    kind, gains, described, settings = controller_from_args(args)
    route = fit_duration(load_route(args.route, args.shape, args.seed), args.duration)
    if len(route.x_ref) < 2:
        raise InputError("the route is shorter than two samples")
    result = closed_loop(params, kind, gains, route, args.seed, args.model, args.substeps,
                         settings, args.ideal_sensors)
    moves, summary = result_metrics(result)
    write_closed_loop_csv(args.out, result, {
        "controller": kind, "gains": described,
        "volume_scaling": settings.get("volume_scaling", False),
        "route": route.name, "mass_kg": float(params.m),
        "seed": args.seed, "model": args.model, "substeps": args.substeps,
    })
    print(f"wrote {args.out} ({len(route.x_ref)} samples, {route.duration:g} s, {kind} "
          f"controller, {described}, route {route.name}, {float(params.m):g} kg)")
    if moves:
        print_summary(summary)
    return 0


def run_reproduce(args, params):
    """`servopneu reproduce --out DIR`: chapter 4 for every controller, DIR/report.md,
    metrics.json, figures."""
    from servopneu_jax.cli.main import print_json
    from servopneu_jax.progress import Progress
    from servopneu_jax.report import diagnosis_findings, diagnosis_section, write_reproduction
    from servopneu_jax.reproduce import (
        beyond_thesis_kinds,
        diagnosis_studies,
        noise_draws,
        reproduce_chapter4,
    )

    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise InputError(f"--out {args.out} exists and is not a directory")
    if not 1 <= args.draws <= 20:
        raise InputError(f"--draws must lie in 1..20, got {args.draws}")
    kinds = ("classical", "two-valve", *beyond_thesis_kinds(args.beyond))
    bar = Progress(len(kinds) + 2, "reproduce", unit="stages", enabled=not args.json)

    def report(done, kind):
        bar.update(done, f"chapter 4 tests, {kind} controller")

    runs = reproduce_chapter4(params, seed=args.seed, model=args.model, kinds=kinds,
                              progress=report)
    bar.update(len(kinds), "two-valve controller under further noise draws")
    draws = noise_draws(params, seed=args.seed, model=args.model, draws=args.draws)
    bar.update(len(kinds) + 1, "diagnosis studies")
    studies = diagnosis_studies(params, seed=args.seed, model=args.model)
    bar.update(len(kinds) + 2, "done")
    os.makedirs(args.out, exist_ok=True)
    notes = "\n".join([diagnosis_section(studies, args.out), "Measured:", "",
                        diagnosis_findings(studies), "", DIAGNOSIS_READING])
    document = write_reproduction(args.out, runs, args.seed, args.model, notes=notes,
                                  draws=draws)
    if args.json:
        print_json(document)
    else:
        for test, by_controller in document.items():
            for key, summary in by_controller.items():
                print_summary(summary, prefix=f"  {test:19s} {key:9s} ")
        figures = sorted(name for name in os.listdir(args.out) if name.endswith(".png"))
        print(f"wrote {os.path.join(args.out, 'report.md')} (the thesis's tables beside ours, "
              f"the diagnosis), {os.path.join(args.out, 'metrics.json')} and {len(figures)} "
              f"figures ({', '.join(figures[:3])}, ...)")
    return 0


DIAGNOSIS_READING = """How to read these studies (written from the default run; the tables above are
regenerated by every run). The thesis's own plant is not available, so each study changes one
thing and shows what it does to the result with the thesis's gains:
- the classical PI-D's hunting is a stick-slip limit cycle: the static friction level
  alpha0 + alpha1 = 38.5 N against the sliding level of about 20 N lets the piston jump past
  the +-3 mm integrator dead-zone each time the slowly changing chamber pressures break it
  free. Without the Stribeck peak the same gains give the thesis's kind of result
  (e_ss of 2-3 mm, no hunting). The thesis simulated its rig with these friction numbers, so
  the peak alone does not explain the difference: the valve characteristic near the null,
  which the thesis never prints, does most of it. Ours is fitted (identification/valve) to
  the printed equilibria and the flow-pressure coefficients of Table 2.6, which pin the
  leakage at the null; its leakage, the flow through the valves about the null, damps the
  chambers' pressure build-up at rest and so how far each breakaway carries the piston.
  Doubling it (which would double Table 2.6's G_p) cuts the max e_ss from 6.7 to 3.4 mm
  (1.2x the thesis's 2.8 mm) and the worst overshoot from 230 to 29 %, though the piston
  still hunts; halving it gives 17.7 mm. Our own decisions are not the cause: the dead-zone
  read as a switch (the integral off inside +-3 mm and on the whole error outside) hunts
  more (11.7 mm), and the backward equilibrium as the null commands changes little (7.0 mm).
- the two-valve controller is well behaved over the thesis route at 2-8 kg, but within about
  5-15 mm of an end stop the auxiliary chamber is almost all dead volume (5.15e-5 m^3), its
  pressure responds several times faster than at mid-stroke, and the motion loop
  (K_vel, K_d on the auxiliary valve) limit-cycles or creeps. Doubling the dead volume removes
  it at both ends; halving K_d or K_vel helps at the +195 mm end but not at -195 mm, so no
  single gain change fixes both. The thesis does not give its sweep's set-points, which may
  have stayed further from the ends. The gains are not re-tuned here: that is the tuning
  issue's work. The volume-scaled column makes the same correction from the controller's
  side (the loops' command deviations scaled by the chamber volume, control/two_valve.py):
  with the thesis's gains it ends the sweep routes within the thesis's errors (max e_ss
  0.41 / 0.23 mm universal / specific, the thesis 0.46 / 0.20 mm).
- removing one term of the two-valve controller at a time (freeze zone, main-pressure term,
  epsilon_p term) or switching by strategy 1 degrades the 8 kg route, which is the thesis's
  own argument for each term (Figs 3.3-3.17, 3.20)."""


def run_demo(args, params):
    """`servopneu demo`: the thesis route at 4 kg with the two-valve controller, its metrics
    and a PNG."""
    from servopneu_jax.plot.closed_loop_figures import controller_signals_figure, trace_from_result

    route = thesis_route("scurve").sampled()
    result = closed_loop(params, "two-valve", preset_gains("two-valve"), route, seed=0)
    moves, summary = result_metrics(result)
    print("servopneu demo: the thesis system (full model, LuGre friction, "
          f"m = {float(params.m):g} kg) under the two-valve controller (Tables 3.2, 3.3),")
    print(f"  sensors with noise, Kalman filter, 1 kHz; the thesis-like route of {len(moves)} "
          f"S-curve moves (2-150 mm), {route.duration:g} s")
    print_summary(summary)
    worst = max(moves, key=lambda m: m["ess_m"])
    print(f"  worst move: {1e3 * worst['from_m']:.0f} -> {1e3 * worst['to_m']:.0f} mm, "
          f"e_ss {1e3 * worst['ess_m']:.3f} mm; thesis (Table 4.2): 0.22 mm, no overshoot")
    controller_signals_figure(args.out, trace_from_result(result),
                              "servopneu demo: two-valve controller, S-curve route, "
                              f"{float(params.m):g} kg")
    print(f"  wrote {args.out}")
    return 0

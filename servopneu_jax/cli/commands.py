"""Implementations of the `servopneu` commands (argument parsing lives in `main.py`)."""

import math

import jax.numpy as jnp
import numpy as np

from servopneu_jax.io.errors import InputError
from servopneu_jax.io.params_toml import load_params, write_params_toml
from servopneu_jax.io.trace_csv import read_trace_csv, write_trace_csv
from servopneu_jax.plant.equilibrium import linearise, rest_pressure, rest_state
from servopneu_jax.plant.models import PlantState, get_model
from servopneu_jax.plant.params import values_from_params
from servopneu_jax.plant.valve import restriction_conductance
from servopneu_jax.routes import SAMPLE_TIME
from servopneu_jax.sim.integrator import FixedStepIntegrator
from servopneu_jax.sim.open_loop import simulate_open_loop


class NumericalFailure(RuntimeError):
    """A simulation went non-finite; the message says when and in which state.

    Example (`main` turns it into exit status 3):

    >>> from servopneu_jax.cli.main import EXIT_NUMERICAL
    >>> issubclass(NumericalFailure, RuntimeError), EXIT_NUMERICAL
    (True, 3)
    """


def _check_finite_number(name, value):
    if value is not None and not math.isfinite(value):
        raise InputError(f"{name} must be a finite number, got {value}")


def _check_position(name, x, params):
    half = 0.5 * float(params.geometry.l)
    if not -half <= x <= half:
        raise InputError(f"{name} = {x:g} m is outside the stroke [{-half:g}, {half:g}] m")


def _check_command(name, u):
    _check_finite_number(name, u)
    if not 0.0 <= u <= 10.0:
        raise InputError(f"{name} = {u:g} V is outside the valve range 0-10 V (refused, not clipped)")


def _params(args):
    mass = getattr(args, "mass", None)
    _check_finite_number("--mass", mass)
    if mass is not None and mass <= 0:
        raise InputError(f"--mass must be > 0 kg, got {mass:g}")
    return load_params(args.params, m=mass)


def plant_from_args(args, samples=1, seed=0, unidentified_range=3.0):
    """The plant of a sweep, evaluation or tuning: --params (and --mass), with the fitted
    parameters of every --plant file on top; with `samples` > 1 a `PlantSamples` of plants
    drawn from the fits (`identify.fitted_plant`). Returns (plant, a record of what it is for
    the output files, or None without --plant).

    Example (no --plant: the --mass on the thesis plant, nothing to record):

    >>> import types
    >>> args = types.SimpleNamespace(params=None, mass=6.0, plant=None)  # parsed options
    >>> plant, record = plant_from_args(args)
    >>> float(plant.m), record
    (6.0, None)
    """
    from servopneu_jax.identify.fitted_plant import read_fit, sample_plants

    base = _params(args)
    if not getattr(args, "plant", None):
        if samples != 1:
            raise InputError("--plant-samples needs --plant (the fit to draw plants from)")
        return base, None
    documents = [read_fit(path) for path in args.plant]
    record = {"fits": list(args.plant), "samples": int(samples), "seed": int(seed),
              "unidentified_range": float(unidentified_range)}
    plants, record["plants"] = sample_plants(documents, base, samples, seed,
                                             unidentified_range)
    return (plants.nominal() if samples == 1 else plants), record


def run_params(args):
    """`servopneu params --out FILE`: every plant parameter with its unit and source, as TOML.

    Example:

    >>> import pathlib, tempfile
    >>> from servopneu_jax.cli.main import build_parser
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> run_params(build_parser().parse_args(["params", "--out", str(folder / "plant.toml")]))
    wrote ...plant.toml
    0
    """
    params = _params(args)
    write_params_toml(args.out, values_from_params(params), params.friction.model)
    print(f"wrote {args.out}")
    return 0


def run_valve(args):
    """`servopneu valve --out FILE`: the valve characteristic on a 10 mV grid, as CSV.

    Example (a coarser grid):

    >>> import pathlib, tempfile
    >>> from servopneu_jax.cli.main import build_parser
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> run_valve(build_parser().parse_args(["valve", "--out", str(folder / "valve.csv"),
    ...                                      "--step", "0.5"]))
    wrote ...valve.csv (21 rows, 0-10 V)
    0
    """
    params = _params(args)
    if not (0.0 < args.step <= 1.0):
        raise InputError(f"--step must lie in (0, 1] V, got {args.step:g}")
    count = int(round(10.0 / args.step)) + 1
    u = jnp.linspace(0.0, 10.0, count)
    valve = params.valve
    C1 = np.asarray(restriction_conductance(u, valve.supply))
    C2 = np.asarray(restriction_conductance(u, valve.exhaust))
    write_trace_csv(args.out, {
        "u_V": np.asarray(u), "C1_m3_per_Pa_s": C1, "b1": np.full(count, float(valve.supply.b)),
        "C2_m3_per_Pa_s": C2, "b2": np.full(count, float(valve.exhaust.b)),
    })
    print(f"wrote {args.out} ({count} rows, 0-10 V)")
    return 0


def run_equilibrium(args):
    """`servopneu equilibrium`: the rest state for held commands (pressures, temperatures, net
    force).

    Example (Table 2.4's commands 100 mm forward of mid-stroke, as JSON):

    >>> from servopneu_jax.cli.main import build_parser
    >>> run_equilibrium(build_parser().parse_args(["equilibrium", "--uA", "4.4", "--uB", "4.428",
    ...                                            "--x", "0.1", "--json"]))  # doctest: +ELLIPSIS
    {
      "pA_Pa": 275486.6...,
      ...
      "holds": true
    }
    0
    """
    params = _params(args)
    _check_command("--uA", args.uA)
    _check_command("--uB", args.uB)
    _check_finite_number("--x", args.x)
    _check_position("--x", args.x, params)
    rest = rest_state(args.uA, args.uB, params, x=args.x)
    s = rest.state
    payload = {
        "pA_Pa": float(s.p_A), "pB_Pa": float(s.p_B), "TA_K": float(s.T_A),
        "TB_K": float(s.T_B), "x_m": float(s.x), "net_force_N": float(rest.net_force),
        "holds": bool(rest.holds),
    }
    if args.json:
        from servopneu_jax.cli.main import print_json

        print_json(payload)
    else:
        verdict = "friction holds the piston" if payload["holds"] else \
            "friction cannot hold the piston: no rest state, it moves"
        print(f"p_A = {payload['pA_Pa'] / 1e5:.4f} bar, p_B = {payload['pB_Pa'] / 1e5:.4f} bar, "
              f"T = {payload['TA_K']:.2f} K, x = {payload['x_m']:g} m; net pneumatic force "
              f"{payload['net_force_N']:.2f} N: {verdict}")
    return 0


def run_linearise(args):
    """`servopneu linearise`: the 4th-order linear model at a rest point (eqs 2.103-2.110),
    optionally its Bode plots.

    Example (the chambers' time constants at mid-stroke, Fig. 2.10):

    >>> from servopneu_jax.cli.main import build_parser
    >>> run_linearise(build_parser().parse_args(["linearise"]))  # doctest: +ELLIPSIS
    forward equilibrium at x = 0 m: u_A0 = 4.4000 V, u_B0 = 4.4280 V, p_A0 = 2.7549 bar, p_B0 = 3.0139 bar
    ...
    tau_A = 1.714 s, tau_B = 1.658 s
    ...
    0
    """
    params = _params(args)
    _check_finite_number("--x", args.x)
    _check_position("--x", args.x, params)
    half = 0.5 * float(params.geometry.l)
    if abs(args.x) >= half:
        raise InputError("--x must lie strictly inside the stroke for a linearisation")
    _check_command("--uA0", args.uA0)
    _check_command("--uB0", args.uB0)
    lin = linearise(params, x=args.x, u0=(args.uA0, args.uB0))
    payload = {
        "A": np.asarray(lin.A).tolist(), "B": np.asarray(lin.B).tolist(),
        "G_uA": float(lin.G_u[0]), "G_uB": float(lin.G_u[1]),
        "G_pA": float(lin.G_p[0]), "G_pB": float(lin.G_p[1]),
        "tau_A_s": float(lin.tau[0]), "tau_B_s": float(lin.tau[1]),
        "uA0_V": float(lin.u0[0]), "uB0_V": float(lin.u0[1]),
        "pA0_Pa": float(lin.p0[0]), "pB0_Pa": float(lin.p0[1]), "x_m": args.x,
        "mass_kg": float(params.m),
    }
    if args.bode:
        from servopneu_jax.plant.equilibrium import transfer_function
        from servopneu_jax.plot.figures import bode_figure

        pairs = {"x / u_A [m/V]": (0, 0), "v / u_B [m/(s V)] (G22, eq 2.114)": (1, 1),
                 "p_A / u_A [Pa/V]": (2, 0), "p_B / u_A [Pa/V] (G41, eq 2.115)": (3, 0)}
        systems = {label: transfer_function(lin.A, lin.B, *pair) for label, pair in pairs.items()}
        bode_figure(args.bode, systems, np.logspace(-2, 3, 400),
                    f"Linearised plant at x = {1e3 * args.x:g} mm, m = {float(params.m):g} kg")
        payload["bode_png"] = args.bode
    if args.json:
        from servopneu_jax.cli.main import print_json

        print_json(payload)
    else:
        print(f"forward equilibrium at x = {args.x:g} m: u_A0 = {payload['uA0_V']:.4f} V, "
              f"u_B0 = {payload['uB0_V']:.4f} V, p_A0 = {payload['pA0_Pa'] / 1e5:.4f} bar, "
              f"p_B0 = {payload['pB0_Pa'] / 1e5:.4f} bar")
        print(f"G_uA = {payload['G_uA']:.4g}, G_uB = {payload['G_uB']:.4g} kg/(V s); "
              f"G_pA = {payload['G_pA']:.4g}, G_pB = {payload['G_pB']:.4g} kg/(Pa s)")
        print(f"tau_A = {payload['tau_A_s']:.4g} s, tau_B = {payload['tau_B_s']:.4g} s")
        print("A =\n" + np.array2string(np.asarray(lin.A), precision=4))
        print("B =\n" + np.array2string(np.asarray(lin.B), precision=4))
    return 0


def held_commands(times, values, n_samples):
    """Per-sample commands: each value is held from its time until the next one.

    Example (5 V from 0 s, 6 V from 2 ms, at 1 kHz):

    >>> held_commands([0.0, 0.002], [5.0, 6.0], 4).tolist()
    [5.0, 5.0, 6.0, 6.0]
    """
    sample_times = np.arange(n_samples) * SAMPLE_TIME
    index = np.searchsorted(np.asarray(times), sample_times + 1e-9, side="right") - 1
    return np.asarray(values)[index]


def describe_state(states, index):
    """One-line description of the state at sample `index` of a trajectory.

    Example:

    >>> from servopneu_jax.plant.equilibrium import rest_state
    >>> from servopneu_jax.plant.params import thesis_params
    >>> describe_state(rest_state(4.4, 4.428, thesis_params()).state, ...)  # doctest: +ELLIPSIS
    'x = 0, v = 0, p_A = 275487, p_B = 301386, T_A = 293.15, T_B = 293.15, z = 5.9...e-08'
    """
    fields = ("x", "v", "p_A", "p_B", "T_A", "T_B", "z")
    return ", ".join(f"{name} = {float(getattr(states, name)[index]):.6g}" for name in fields)


def raise_if_nonfinite(result):
    """Raise `NumericalFailure` (time and last finite state) if a simulation went non-finite.

    Example (a result whose state failed at sample 3):

    >>> import jax, types
    >>> from servopneu_jax.plant.equilibrium import rest_state
    >>> from servopneu_jax.plant.params import thesis_params
    >>> rest = rest_state(4.4, 4.428, thesis_params()).state
    >>> states = jax.tree_util.tree_map(lambda leaf: jnp.stack([leaf] * 5), rest)
    >>> raise_if_nonfinite(types.SimpleNamespace(nonfinite_sample=3, states=states))
    Traceback (most recent call last):
    ...
    servopneu_jax.cli.commands.NumericalFailure: the state went non-finite in sample 3 (t = 0.003 s); last finite state: x = 0, ...
    """
    failed = int(result.nonfinite_sample)
    if failed >= 0:
        raise NumericalFailure(
            f"the state went non-finite in sample {failed} (t = {failed * SAMPLE_TIME:.3f} s); "
            f"last finite state: {describe_state(result.states, failed - 1)}")


def run_open_loop(params, model_name, state0, u_A, u_B, substeps):
    """Simulate; raises `NumericalFailure` if it went non-finite.

    Example (5 samples at the rest state's commands):

    >>> from servopneu_jax.plant.equilibrium import rest_state
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> rest = rest_state(4.4, 4.428, params).state
    >>> states = run_open_loop(params, "full", rest, [4.4] * 5, [4.428] * 5, substeps=10)
    >>> states.x.shape
    (6,)
    """
    result = simulate_open_loop(get_model(model_name), params, state0, jnp.asarray(u_A),
                                jnp.asarray(u_B), integrator=FixedStepIntegrator(substeps=substeps))
    raise_if_nonfinite(result)
    return result.states


def run_simulate(args):
    """`servopneu simulate`: the open loop from a command CSV, or the closed loop with `--route`
    (`closed_loop_commands.run_closed_loop_simulation`).

    Example (open loop: valve A steps from its Table 2.4 rest command 4.4 V to 6 V at 2 ms;
    p_A and T_A start to rise, eqs 2.11-2.12: +656 Pa in 3 ms):

    >>> import pathlib, tempfile
    >>> from servopneu_jax.cli.main import build_parser
    >>> from servopneu_jax.io.trace_csv import write_trace_csv
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> write_trace_csv(folder / "commands.csv", {"t_s": np.array([0.0, 0.002]),
    ...                 "uA_V": np.array([4.4, 6.0]), "uB_V": np.array([4.428, 4.428])})
    >>> run_simulate(build_parser().parse_args([
    ...     "simulate", "--inputs", str(folder / "commands.csv"), "--duration", "0.005",
    ...     "--out", str(folder / "open.csv")]))
    wrote ...open.csv (6 samples, 0.005 s, full model)
    0
    >>> print((folder / "open.csv").read_text())  # doctest: +ELLIPSIS
    # model = full
    # mass_kg = 4.0
    # substeps = 10
    t_s,x_m,v_m_s,pA_Pa,pB_Pa,TA_K,TB_K,z_m,uA_V,uB_V
    0,0,0,275486.6...,301385.6...,293.15,293.15,0,4.4,4.428
    ...
    0.005,...,276142...,301385...,293.348...,293.150...,...,6,4.428
    <BLANKLINE>
    """
    params = _params(args)
    if args.route is not None:
        from servopneu_jax.cli.closed_loop_commands import run_closed_loop_simulation

        return run_closed_loop_simulation(args, params)
    closed_loop_only = [flag for flag, value in (
        ("--controller", args.controller), ("--preset", args.preset), ("--gains", args.gains),
        ("--ideal-sensors", args.ideal_sensors or None)) if value is not None]
    if closed_loop_only:
        raise InputError(f"{', '.join(closed_loop_only)} need a closed loop: give --route")
    for name in ("--x0", "--pA0", "--pB0", "--duration"):
        _check_finite_number(name, getattr(args, name[2:]))
    _check_position("--x0", args.x0, params)
    if not 1 <= args.substeps <= 1000:
        raise InputError(f"--substeps must lie in 1..1000, got {args.substeps}")
    columns, _ = read_trace_csv(args.inputs, required=("t", "uA", "uB"))
    times = columns["t"]
    if abs(times[0]) > 1e-12:
        raise InputError(f"{args.inputs}: the first command must be at t_s = 0 (got {times[0]:g})")
    for signal in ("uA", "uB"):
        for row, u in enumerate(columns[signal]):
            if not 0.0 <= u <= 10.0:
                raise InputError(f"{args.inputs}, data row {row + 1}, column {signal}_V: "
                                 f"{u:g} V is outside 0-10 V (refused, not clipped)")
    duration = args.duration if args.duration is not None else times[-1]
    if duration <= 0 or duration > 3600:
        raise InputError(f"--duration must lie in (0, 3600] s, got {duration:g} "
                         "(a single command needs --duration)")
    n = int(round(duration / SAMPLE_TIME))
    u_A = held_commands(times, columns["uA"], n)
    u_B = held_commands(times, columns["uB"], n)
    p_min, p_max = float(params.air.p_atm) * 0.2, float(params.air.p_s) * 1.5
    for name, value in (("--pA0", args.pA0), ("--pB0", args.pB0)):
        if value is not None and not p_min <= value <= p_max:
            raise InputError(f"{name} = {value:g} Pa is not a plausible absolute pressure "
                             f"({p_min:g}..{p_max:g} Pa)")
    p_A0 = args.pA0 if args.pA0 is not None else float(rest_pressure(u_A[0], params))
    p_B0 = args.pB0 if args.pB0 is not None else float(rest_pressure(u_B[0], params))
    T = params.air.T_amb
    state0 = PlantState(x=jnp.asarray(args.x0), v=jnp.asarray(0.0), p_A=jnp.asarray(p_A0),
                        p_B=jnp.asarray(p_B0), T_A=T, T_B=T, z=jnp.asarray(0.0))
    states = run_open_loop(params, args.model, state0, u_A, u_B, args.substeps)
    t = np.arange(n + 1) * SAMPLE_TIME
    write_trace_csv(args.out, {
        "t_s": t, "x_m": states.x, "v_m_s": states.v, "pA_Pa": states.p_A, "pB_Pa": states.p_B,
        "TA_K": states.T_A, "TB_K": states.T_B, "z_m": states.z,
        "uA_V": np.append(u_A, u_A[-1]), "uB_V": np.append(u_B, u_B[-1]),
    }, metadata={"model": args.model, "mass_kg": float(params.m), "substeps": args.substeps})
    print(f"wrote {args.out} ({n + 1} samples, {duration:g} s, {args.model} model)")
    return 0


def run_demo(args):
    """`servopneu demo` (see `closed_loop_commands.run_demo`)."""
    from servopneu_jax.cli.closed_loop_commands import run_demo as closed_loop_demo

    return closed_loop_demo(args, _params(args))


def run_reproduce(args):
    """`servopneu reproduce` (see `closed_loop_commands.run_reproduce`)."""
    from servopneu_jax.cli.closed_loop_commands import run_reproduce as reproduce

    return reproduce(args, _params(args))


def run_sweep(args):
    """`servopneu sweep` (see `sweep_commands.run_sweep_command`)."""
    from servopneu_jax.cli.sweep_commands import run_sweep_command

    return run_sweep_command(args)


def run_evaluate(args):
    """`servopneu evaluate` (see `sweep_commands.run_evaluate_command`)."""
    from servopneu_jax.cli.sweep_commands import run_evaluate_command

    return run_evaluate_command(args)


def run_tune(args):
    """`servopneu tune` (see `tune_command.run_tune_command`)."""
    from servopneu_jax.cli.tune_command import run_tune_command

    return run_tune_command(args)


def run_bench(args):
    """`servopneu bench` (see `bench_command.run_bench_command`)."""
    from servopneu_jax.cli.bench_command import run_bench_command

    return run_bench_command(args)


def run_identify(args):
    """`servopneu identify friction|valve` (see `identify_command`)."""
    from servopneu_jax.cli.identify_command import run_identify_command

    return run_identify_command(args)

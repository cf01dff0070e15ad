"""`servopneu sweep`: the closed loop over a grid of payloads, start positions and moves."""

import os


from servopneu_jax.io.errors import InputError
from servopneu_jax.io.trace_csv import write_trace_csv
from servopneu_jax.scenarios import ScenarioProfile, parse_values, scenario_grid


def grid_from_args(args):
    """The validated `ScenarioGrid` of --masses/--positions/--amplitudes (numpy only, so it
    runs before any JAX backend starts).

    Example (2 payloads x 3 start positions x one 10-mm move):

    >>> from servopneu_jax.cli.main import build_parser
    >>> args = build_parser().parse_args(["sweep", "--out", "sweep.csv", "--masses", "2,8",
    ...                                   "--amplitudes", "0.01"])
    >>> grid = grid_from_args(args)
    >>> grid.mass.tolist(), grid.x0.tolist()
    ([2.0, 2.0, 2.0, 8.0, 8.0, 8.0], [-0.15, 0.0, 0.15, -0.15, 0.0, 0.15])
    """
    profile = ScenarioProfile(shape=args.shape, period=args.dwell)
    return scenario_grid(parse_values(args.masses, "masses"),
                         parse_values(args.positions, "positions"),
                         parse_values(args.amplitudes, "amplitudes"), profile, args.outside)


def start_distributed(args):
    """`jax.distributed.initialize` from --coordinator/--num-processes/--process-id (all three
    or none); must run before anything touches a JAX device.

    Example (none of the three: a single process, nothing started; one alone is refused):

    >>> from servopneu_jax.cli.main import build_parser
    >>> start_distributed(build_parser().parse_args(["sweep", "--out", "sweep.csv"]))
    >>> start_distributed(build_parser().parse_args(["sweep", "--out", "sweep.csv",
    ...                                              "--process-id", "1"]))
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: --coordinator, --num-processes and --process-id go together
    """
    given = [args.coordinator is not None, args.num_processes is not None,
             args.process_id is not None]
    if not any(given):
        return
    if not all(given):
        raise InputError("--coordinator, --num-processes and --process-id go together")
    if args.num_processes < 1 or not 0 <= args.process_id < args.num_processes:
        raise InputError(f"--process-id must lie in 0..{args.num_processes - 1} and "
                         f"--num-processes be at least 1")
    import jax

    jax.distributed.initialize(args.coordinator, args.num_processes, args.process_id)


def default_figure_path(out):
    """The heatmap PNG next to a sweep's CSV: OUT_ess.png.

    Example:

    >>> default_figure_path("runs/sweep.csv")
    'runs/sweep_ess.png'
    """
    root, _ = os.path.splitext(out)
    return f"{root}_ess.png"


def sweep_from_args(args):
    """Validate, start jax.distributed if asked, and run the sweep; returns (SweepResult,
    controller kind, a description of its gains, the controller settings).

    Example (20 mm out and back at 2 and 8 kg, the sweep of `sweep.run_sweep`'s example):

    >>> import pathlib, tempfile
    >>> from servopneu_jax.cli.main import build_parser
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "sweep.csv"
    >>> args = build_parser().parse_args(["sweep", "--masses", "2,8", "--positions", "0",
    ...                                   "--amplitudes", "0.02", "--dwell", "1", "--json",
    ...                                   "--out", str(out)])
    >>> result, kind, described, settings = sweep_from_args(args)
    >>> result.rows()["mass_kg"].tolist(), kind, described, settings
    ([2.0, 8.0], 'two-valve', 'universal preset', {'strategy': 2})
    """
    from servopneu_jax.cli.closed_loop_commands import controller_from_args

    grid = grid_from_args(args)
    if not 1 <= args.chunk <= 1_000_000:
        raise InputError(f"--chunk must lie in 1..1000000, got {args.chunk}")
    if not 1 <= args.substeps <= 1000:
        raise InputError(f"--substeps must lie in 1..1000, got {args.substeps}")
    start_distributed(args)

    from servopneu_jax.cli.commands import plant_from_args
    from servopneu_jax.sensors.measurement import Sensors
    from servopneu_jax.sim.integrator import FixedStepIntegrator
    from servopneu_jax.sweep import run_sweep

    if not 1 <= args.plant_samples <= 4096:
        raise InputError(f"--plant-samples must lie in 1..4096, got {args.plant_samples}")
    params, _ = plant_from_args(args, args.plant_samples, 0, args.unidentified_range)
    kind, gains, described, settings = controller_from_args(args)
    result = run_sweep(grid, kind, gains, params, seed=args.seed, lanes_per_device=args.chunk,
                       progress=not args.json, checkpoint=checkpoint_path(args), model=args.model,
                       sensors=Sensors(ideal=args.ideal_sensors),
                       integrator=FixedStepIntegrator(substeps=args.substeps), **settings)
    return result, kind, described, settings


def checkpoint_path(args):
    """`sweep`'s checkpoint (--checkpoint, default OUT.checkpoint); `evaluate` keeps none.

    Example:

    >>> from servopneu_jax.cli.main import build_parser
    >>> checkpoint_path(build_parser().parse_args(["sweep", "--out", "runs/sweep.csv"]))
    'runs/sweep.csv.checkpoint'
    >>> checkpoint_path(build_parser().parse_args(["evaluate"])) is None
    True
    """
    if not hasattr(args, "checkpoint"):
        return None
    return args.checkpoint or f"{args.out}.checkpoint"


def write_rows(args, result, kind, described, settings):
    """Write a sweep's rows as CSV with the run's settings as metadata (atomically).

    Example (the sweep of `sweep_from_args`'s example):

    >>> import pathlib, tempfile
    >>> from servopneu_jax.cli.main import build_parser
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "sweep.csv"
    >>> args = build_parser().parse_args(["sweep", "--masses", "2,8", "--positions", "0",
    ...                                   "--amplitudes", "0.02", "--dwell", "1", "--json",
    ...                                   "--out", str(out)])
    >>> write_rows(args, *sweep_from_args(args))
    >>> lines = out.read_text().splitlines()
    >>> lines[0], [",".join(line.split(",")[:4]) for line in lines if line[0] != "#"]
    ('# controller = two-valve', ['mass_kg,x0_m,amplitude_m,mirrored', '2,0,0.02,0', '8,0,0.02,0'])
    """
    from servopneu_jax._precision import current_precision

    write_trace_csv(args.out, result.rows(), metadata={
        "controller": kind, "gains": described, "strategy": args.strategy,
        "volume_scaling": settings.get("volume_scaling", False),
        "seed": args.seed, "shape": args.shape,
        "dwell_s": args.dwell, "model": args.model, "substeps": args.substeps,
        "ideal_sensors": args.ideal_sensors, "dtype": current_precision(),
        "scenario": "rest at x0_m, move amplitude_m at 0.5 s, return after dwell_s",
    })


def print_sweep_summary(summary):
    """Print a sweep summary (`sweep.sweep_summary`): worst and mean e_ss, counts, timings.

    Example (a summary of the keys it prints, lengths in m, times in s):

    >>> print_sweep_summary({
    ...     "max_ess_m": 1.2e-4, "mean_ess_m": 4e-5, "max_overshoot_pct": 0.8,
    ...     "worst": {"mass_kg": 8.0, "x0_m": -0.15, "amplitude_m": 0.01},
    ...     "unstable_count": 0, "hunting_count": 1, "nonfinite_count": 0, "mirrored_count": 2,
    ...     "compile_s": 41.0, "run_s": 12.5, "sim_seconds_per_second": 215.0, "devices": 1,
    ...     "processes": 1})
      max e_ss 0.120 mm (at 8 kg, x0 -150 mm, move +10 mm), mean 0.040 mm; max overshoot 0.8 %; unstable 0, hunting 1, non-finite 0, mirrored moves 2
      compile 41.0 s, run 12.5 s (215 simulated s per s) on 1 device(s), 1 process(es)
    """
    worst = summary["worst"]
    print(f"  max e_ss {1e3 * summary['max_ess_m']:.3f} mm (at {worst['mass_kg']:g} kg, x0 "
          f"{1e3 * worst['x0_m']:+g} mm, move {1e3 * worst['amplitude_m']:+g} mm), mean "
          f"{1e3 * summary['mean_ess_m']:.3f} mm; max overshoot "
          f"{summary['max_overshoot_pct']:.1f} %; unstable {summary['unstable_count']}, "
          f"hunting {summary['hunting_count']}, non-finite {summary['nonfinite_count']}, "
          f"mirrored moves {summary['mirrored_count']}")
    print(f"  compile {summary['compile_s']:.1f} s, run {summary['run_s']:.1f} s "
          f"({summary['sim_seconds_per_second']:.0f} simulated s per s) on "
          f"{summary['devices']} device(s), {summary['processes']} process(es)")


def run_sweep_command(args):
    """`servopneu sweep`: the closed loop over a scenario grid; CSV rows, heatmaps, summary.

    Example (the sweep of `sweep_from_args`'s example; its JSON summary):

    >>> import pathlib, tempfile
    >>> from servopneu_jax.cli.main import build_parser
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "sweep.csv"
    >>> args = build_parser().parse_args(["sweep", "--masses", "2,8", "--positions", "0",
    ...                                   "--amplitudes", "0.02", "--dwell", "1", "--json",
    ...                                   "--out", str(out)])
    >>> run_sweep_command(args)  # doctest: +ELLIPSIS
    {
      "scenarios": 2,
      "max_ess_m": 0.000287...,
      ...
      "unstable_count": 0,
      "hunting_count": 0,
      ...
      "figure": "...sweep_ess.png"
    }
    0
    >>> sorted(path.name for path in out.parent.iterdir())
    ['sweep.csv', 'sweep_ess.png']
    """
    import jax

    from servopneu_jax.cli.main import print_json
    from servopneu_jax.plot.sweep_figures import ess_heatmaps
    from servopneu_jax.sweep import sweep_summary

    figure = args.figure or default_figure_path(args.out)
    result, kind, described, settings = sweep_from_args(args)
    if jax.process_index() != 0:
        return 0
    write_rows(args, result, kind, described, settings)
    if os.path.exists(checkpoint_path(args)):
        os.remove(checkpoint_path(args))  # the rows are written: nothing left to resume
    ess_heatmaps(figure, result.rows(), f"{kind} ({described}), {args.shape} moves, seed "
                                        f"{args.seed}: max steady-state error")
    summary = sweep_summary(result)
    if args.json:
        print_json({**summary, "csv": args.out, "figure": figure})
        return 0
    print(f"wrote {args.out} ({summary['scenarios']} scenarios) and {figure}")
    print_sweep_summary(summary)
    return 0


def run_evaluate_command(args):
    """`servopneu evaluate`: exact metrics of a gains file on a held-out grid, as JSON.

    Example (the thesis's gains on the two scenarios of `sweep_from_args`'s example):

    >>> from servopneu_jax.cli.main import build_parser
    >>> args = build_parser().parse_args(["evaluate", "--masses", "2,8", "--positions", "0",
    ...                                   "--amplitudes", "0.02", "--dwell", "1"])
    >>> run_evaluate_command(args)  # doctest: +ELLIPSIS
    two-valve (universal preset) on 2 scurve scenarios, seed 0:
      max e_ss 0.288 mm (at 2 kg, x0 +0 mm, move +20 mm), mean 0.152 mm; max overshoot 5.9 %; unstable 0, hunting 0, non-finite 0, mirrored moves 0
      compile ... s, run ... s (... simulated s per s) on 1 device(s), 1 process(es)
    0
    """
    import jax

    from servopneu_jax.cli.main import print_json
    from servopneu_jax.sweep import sweep_summary

    result, kind, described, settings = sweep_from_args(args)
    if jax.process_index() != 0:
        return 0
    summary = {**sweep_summary(result), "controller": kind, "gains": described,
               "volume_scaling": settings.get("volume_scaling", False),
               "plant": args.params or "thesis", "fits": args.plant or [],
               "plant_samples": args.plant_samples, "shape": args.shape, "seed": args.seed}
    if args.out:
        write_rows(args, result, kind, described, settings)
        summary["csv"] = args.out
    if args.json:
        print_json(summary)
        return 0
    print(f"{kind} ({described}) on {summary['scenarios']} {args.shape} scenarios, seed "
          f"{args.seed}:")
    print_sweep_summary(summary)
    return 0

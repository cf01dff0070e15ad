"""`servopneu bench`: closed-loop throughput, the SciPy baseline and the gradient's cost."""

from servopneu_jax.io.errors import InputError


def run_bench_command(args):
    """`servopneu bench`: run the benchmark of `bench.py` with the CLI's options; prints or
    returns its JSON."""
    from servopneu_jax import bench
    from servopneu_jax.cli.main import print_json

    if not 1 <= args.batch <= 10_000_000:
        raise InputError(f"--batch must lie in 1..10000000, got {args.batch}")
    if not 1.9 <= args.duration <= 120.0:
        raise InputError(f"--duration must lie in 1.9..120 s, got {args.duration:g}")
    if not 1 <= args.repeats <= 100:
        raise InputError(f"--repeats must lie in 1..100, got {args.repeats}")
    if not 1 <= args.gradient_batch <= 100_000:
        raise InputError(f"--gradient-batch must lie in 1..100000, got {args.gradient_batch}")
    if not 1.9 <= args.gradient_duration <= 120.0:
        raise InputError(f"--gradient-duration must lie in 1.9..120 s, got "
                         f"{args.gradient_duration:g}")
    if not 0.0 <= args.conventional <= 60.0:
        raise InputError(f"--conventional must lie in 0..60 simulated s, got {args.conventional:g}")
    report = {"machine": bench.machine()}
    report.update(bench.throughput(args.batch, args.duration, args.repeats))
    if args.conventional > 0:
        try:
            baseline = bench.conventional_throughput(args.conventional)
        except ImportError:
            raise InputError("--conventional needs SciPy (pip install -e '.[test]'), or give "
                             "--conventional 0") from None
        report["conventional"] = baseline
        report["speedup_vs_conventional"] = (report["sim_seconds_per_second"]
                                             / baseline["sim_seconds_per_second"])
    if args.gradient:
        report["gradient"] = bench.gradient_cost(args.gradient_batch,
                                                 args.gradient_duration)
    if args.json:
        print_json(report)
        return 0
    print(f"closed loop, two-valve, full model, batch {report['batch']}, {report['duration_s']:g} s, "
          f"{report['dtype']}, {report['devices']} device(s): "
          f"{report['sim_seconds_per_second']:.0f} simulated s per s "
          f"(compile {report['compile_s']:.1f} s, run {report['run_s']:.2f} s)")
    if "conventional" in report:
        baseline = report["conventional"]
        print(f"  SciPy Radau per sample: {baseline['sim_seconds_per_second']:.3f} simulated s "
              f"per s; ratio {report['speedup_vs_conventional']:.0f} "
              f"(positions agree to {1e6 * baseline['max_position_difference_m']:.2f} um)")
    if "gradient" in report:
        gradient = report["gradient"]
        print(f"  gradient of a batch-{gradient['batch']}, {gradient['duration_s']:g}-s loss: "
              f"{gradient['time_ratio']:.1f} x the forward time, peak XLA buffers "
              f"{gradient['gradient']['peak_bytes'] / 2**20:.0f} MiB "
              f"(forward {gradient['forward']['peak_bytes'] / 2**20:.0f} MiB)")
    return 0

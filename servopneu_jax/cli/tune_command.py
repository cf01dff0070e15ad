"""`servopneu tune --config FILE --out gains.json`: gain auto-tuning (servopneu_jax/tune)."""

import os

from servopneu_jax.io.errors import InputError


def run_tune_command(args):
    """`servopneu tune --config FILE --out FILE`: run or resume a tuning (`tune.loop.tune`)."""
    from servopneu_jax.cli.commands import plant_from_args
    from servopneu_jax.tune.config import read_config
    from servopneu_jax.tune.loop import tune

    config = read_config(args.config)
    if os.path.isdir(args.out):
        raise InputError(f"--out {args.out} is a directory")
    p = config.plant
    params, plant = plant_from_args(args, p.samples if args.plant else 1, p.seed,
                                    p.unidentified_range)
    checkpoint = args.checkpoint or f"{args.out}.checkpoint"
    if os.path.exists(checkpoint):
        print(f"resuming from {checkpoint}")
    if plant:
        print(f"tuning over {plant['samples']} plant(s) from {', '.join(plant['fits'])}")
    document = tune(config, args.out, checkpoint, params=params, progress=True,
                    record={"plant": plant} if plant else None)
    t = document["tuning"]
    if t["method"] == "random-search":
        explored = t["explored"]["candidates"]
        best = f"{t['selected']} (of {t['steps_done']} generations"
        best += f", after {explored} explored candidates" if explored else ""
    else:
        best = f"step {t['best_step']} (of {t['steps_done']} steps"
    print(f"wrote {args.out}: {document['controller']} gains ({t['method']}), best: {best}; "
          f"{'stopped early' if t['stopped_early'] else 'all done'}; "
          f"{t['rejected_steps']} steps rejected as non-finite)")
    for label, summaries in (("start", t["start_validation"]), ("tuned", t["validation"])):
        for shape, s in summaries.items():
            print(f"  {label:5s} {shape:6s} on {s['scenarios']} validation scenarios: max e_ss "
                  f"{1e3 * s['max_ess_m']:.3f} mm, mean {1e3 * s['mean_ess_m']:.3f} mm, max "
                  f"overshoot {s['max_overshoot_pct']:.1f} %, unstable {s['unstable_count']}, "
                  f"hunting {s['hunting_count']}")
    print(f"  checkpoint {checkpoint} (delete it to start afresh)")
    return 0

"""Screen fine-positioning settings on one_mm_moves.py's development sets before a study runs
them: the counts of each set and shape beside FINE_DEFAULTS', and every outlier, printed
(nothing written).

    python tuning/micro_steps/screen.py --set far_preload=0.9 --set far_from=6.5e-5 \
        --set far_below=2e-3                                             # the one-mm set, 3 min
    python tuning/micro_steps/screen.py --sets all --set ramp_band=5e-5   # nine sets, 13 min

The one-mm set (0.9-1.1-mm moves at 2.05-2.25 kg, 13440 moves) decides most candidates: most
changes this folder tried after the record speed failed there first, with moves above 1 % or
beyond 20 um that their traced cases did not show (README.md, from "Tried after the record
speed"), so it is the default; `--sets all` runs the nine sets the choice rule counts (59232
moves). Printed per
set and shape: moves above 1 % overshoot, beyond 20 um, hunting, unstable, max e_ss; then the
outliers (the studies' `outlier_rows`: seed, shape, mass, start, move, overshoot, e_ss, hunting
moves), which trace.py traces. FINE_DEFAULTS' counts are one_mm_moves.json's (the same code: the
settings added since are off in FINE_DEFAULTS). The choice rule itself (README.md) is the
studies' to apply: a row qualifies with no move beyond 20 um and none hunting over all nine sets.
"""

import argparse

from servopneu_jax.tune.held_out import grid_of

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import one_mm_moves
import trace

COUNTS = ("overshoot_over_1pct", "beyond_20um", "hunting_count", "unstable_count")


def counts_line(label, summaries):
    """'label: above 1 % N / moves, beyond 20 um N, hunting N, unstable N, max e_ss X um'."""
    total = {key: sum(s[key] for s in summaries) for key in COUNTS}
    return (f"{label}: above 1 % {total['overshoot_over_1pct']} / "
            f"{sum(s['scenarios'] for s in summaries)}, beyond 20 um {total['beyond_20um']}, "
            f"hunting {total['hunting_count']}, unstable {total['unstable_count']}, max e_ss "
            f"{1e6 * max(s['max_ess_m'] for s in summaries):.1f} um")


def screen(settings, titles):
    """Print the counts and outliers of `settings` (on top of FINE_DEFAULTS) on the sets
    `titles` of one_mm_moves.GRIDS, FINE_DEFAULTS' beside them."""
    gains = study.with_settings(study.TUNED, **settings)
    stored = one_mm_moves.stored_summaries({one_mm_moves.DEFAULTS: "one_mm_moves.json"})
    print(f"settings on top of FINE_DEFAULTS: {settings or 'none'}", flush=True)
    for title in titles:
        seeds = one_mm_moves.GRID_SEEDS.get(title, study.DEVELOPMENT_SEEDS)
        for shape in ("scurve", "step"):
            grid = grid_of(shape, study.DWELL, one_mm_moves.GRIDS[title])
            summaries, listing = [], []
            for seed in seeds:
                result = study.sweep(gains, grid, seed)
                summaries.append(study.summarise(result, grid))
                listing.extend(study.outlier_rows(result, grid, seed, shape, "screened"))
            defaults = [stored[title][f"{one_mm_moves.DEFAULTS} / {shape} / seed {seed}"]
                        for seed in seeds]
            print(f"{title}, {shape}", counts_line("screened", summaries),
                  counts_line("FINE_DEFAULTS", defaults), *listing, sep="\n  ", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="a fine-positioning setting on top of FINE_DEFAULTS (repeatable)")
    parser.add_argument("--sets", choices=("one-mm", "all"), default="one-mm",
                        help="the one-mm set (default) or all nine development sets")
    args = parser.parse_args()
    titles = list(one_mm_moves.GRIDS)
    settings = trace.parse_settings(args.set, "screen.py")
    try:
        study.with_settings(study.TUNED, **settings)
    except (KeyError, TypeError, ValueError) as error:
        parser.exit(2, f"screen.py: {error}\n")
    screen(settings, titles[:1] if args.sets == "one-mm" else titles)


if __name__ == "__main__":
    main()

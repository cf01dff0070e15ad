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
moves), `--sets ratchet` (or another's first word) one of them, `--sets tail` the one-mm grid
over tail_rate.py's 1800 seeds (201600 moves, 30 min), where FINE_DEFAULTS' misses are many
enough for a remedy's to differ beyond chance, `--sets tail-3mm` the 2.75-3.25-mm moves at
the same masses over tail_rate_3mm.py's 1800 seeds (30 min), `--sets tail-long` the
80-140-mm moves at the same masses over tail_rate_long.py's 900 seeds (17 min), and `--sets
tail-mid` those moves at 2.5-4.1 kg over tail_rate_mid.py's 360 seeds (20 min). Printed per
set and shape: moves above 1 % overshoot, beyond 20 um, hunting, unstable, max e_ss, mean
command TV; how many seeds' summaries (every number in them but the timings, up to rounding:
`study.same_outcome`) equal FINE_DEFAULTS', so that a setting that changes no move there shows
as such; then the outliers (the studies' `outlier_rows`: seed, shape, mass, start, move,
overshoot, e_ss, hunting moves), which trace.py traces; last, the moves outside the bounds over
the sets screened beside FINE_DEFAULTS', and whether they differ beyond chance (`draw_p`: a few
misses in 59232 moves are a Poisson count, and one or two more or fewer are a draw).
FINE_DEFAULTS' summaries are light_slip_decel.json's chosen row on the nine sets
(`nine_set_defaults`) and tail_rate.json's, tail_rate_3mm.json's, tail_rate_long.json's and
tail_rate_mid.json's on the tail sets, all run with the FINE_DEFAULTS of now. The choice rule
itself (README.md) is the studies' to apply: a row qualifies with no move beyond 20 um and none
hunting over all nine sets.
"""

import argparse
import math

from servopneu_jax.io.errors import InputError
from servopneu_jax.io.json_file import read_json_object
from servopneu_jax.tune.held_out import grid_of

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import one_mm_moves
import light_slip_decel
import tail_rate
import tail_rate_3mm
import tail_rate_long
import tail_rate_mid

#: the nine sets by the first word of their titles: one-mm, record, smallest-move, ..., ratchet
SETS = {title.split()[0]: title for title in one_mm_moves.GRIDS}
#: the tail sets by name: the script whose JSON, named as the script, holds FINE_DEFAULTS'
#: summaries there
TAILS = {"tail": tail_rate, "tail-3mm": tail_rate_3mm, "tail-long": tail_rate_long,
         "tail-mid": tail_rate_mid}
COUNTS = ("overshoot_over_1pct", "beyond_20um", "hunting_count", "unstable_count")


def counts_line(label, summaries):
    """'label: above 1 % N / moves, beyond 20 um N, hunting N, unstable N, max e_ss X um, mean
    command TV Y V' (the mean over the seeds of their mean per scenario)."""
    total = {key: sum(s[key] for s in summaries) for key in COUNTS}
    return (f"{label}: above 1 % {total['overshoot_over_1pct']} / "
            f"{sum(s['scenarios'] for s in summaries)}, beyond 20 um {total['beyond_20um']}, "
            f"hunting {total['hunting_count']}, unstable {total['unstable_count']}, max e_ss "
            f"{1e6 * max(s['max_ess_m'] for s in summaries):.1f} um, mean command TV "
            f"{sum(s['mean_command_tv_V'] for s in summaries) / len(summaries):.0f} V")


def draw_p(count, reference):
    """The exact two-sided p-value that `count` and `reference` events, counted on the same
    number of moves, come from one rate: given their sum n, `count` is Binomial(n, 1/2) if they
    do (the conditional test of two Poisson counts; the two rows run the same scenarios, whose
    misses this treats as independent draws, as the trajectories of two settings part within
    a move or two). Below 0.05 the rows differ; above, the difference is a draw.

    Example: FINE_DEFAULTS' 4 moves outside the bounds on the nine sets against 2, and against
    none of 12:

    >>> round(draw_p(2, 4), 3), round(draw_p(0, 12), 4)
    (0.688, 0.0005)
    """
    n = count + reference
    if n == 0:
        return 1.0

    def at_most(k):
        return sum(math.comb(n, i) for i in range(k + 1)) / 2**n

    return min(1.0, 2.0 * min(at_most(count), at_most(n - count)))


def outside_bounds(summaries):
    """The moves outside issue 7's bounds in `summaries`: above 1 %, beyond 20 um, hunting or
    unstable (a move outside two bounds counts twice)."""
    return sum(s[key] for s in summaries for key in COUNTS)


def nine_set_defaults(label):
    """FINE_DEFAULTS' stored summaries on the nine sets, run with the FINE_DEFAULTS of now (the
    chosen row of light_slip_decel.json), their keys under `label` ({title: {"label / shape /
    seed N": summary}}): what a screen and a study compare a candidate with."""
    return light_slip_decel.chosen_summaries(label)


def development_sets(names):
    """[(title, grid values, seeds, FINE_DEFAULTS' stored summaries {"label / shape / seed N":
    summary}, their label)] of the sets `names` (keys of SETS or of TAILS)."""
    sets = []
    if any(name in SETS for name in names):
        stored = nine_set_defaults(light_slip_decel.CHOSEN)
        sets += [(SETS[name], one_mm_moves.GRIDS[SETS[name]],
                  one_mm_moves.GRID_SEEDS.get(SETS[name], study.DEVELOPMENT_SEEDS),
                  stored[SETS[name]], light_slip_decel.CHOSEN)
                 for name in names if name in SETS]
    for name in names:
        if name in TAILS:
            script = TAILS[name]
            stored = read_json_object(study.HERE / f"{script.__name__}.json")[script.TITLE]
            sets.append((script.TITLE, script.GRID, script.SEEDS, stored, script.DEFAULTS))
    return sets


def screen(settings, sets):
    """Print the counts and outliers of `settings` (on top of FINE_DEFAULTS) on the
    `development_sets`, FINE_DEFAULTS' beside them."""
    gains = study.with_settings(study.TUNED, **settings)
    print(f"settings on top of FINE_DEFAULTS: {settings or 'none'}", flush=True)
    screened_all, defaults_all = [], []
    for title, grid_values, seeds, stored, label in sets:
        for shape in ("scurve", "step"):
            grid = grid_of(shape, study.DWELL, grid_values)
            summaries, listing = [], []
            for seed in seeds:
                result = study.sweep(gains, grid, seed)
                summaries.append(study.summarise(result, grid))
                listing.extend(study.outlier_rows(result, grid, seed, shape, "screened"))
            defaults = [stored[f"{label} / {shape} / seed {seed}"] for seed in seeds]
            same = sum(study.same_outcome(s, d) for s, d in zip(summaries, defaults))
            screened_all += summaries
            defaults_all += defaults
            print(f"{title}, {shape}", counts_line("screened", summaries),
                  counts_line("FINE_DEFAULTS", defaults),
                  f"seeds whose summary equals FINE_DEFAULTS': {same} of {len(seeds)}",
                  *listing, sep="\n  ", flush=True)
    screened, defaults = outside_bounds(screened_all), outside_bounds(defaults_all)
    print(f"outside the bounds over these sets: screened {screened}, FINE_DEFAULTS {defaults}; "
          f"exact two-sided p = {draw_p(screened, defaults):.3f} "
          "(below 0.05: they differ; above: a draw)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="a fine-positioning setting on top of FINE_DEFAULTS (repeatable)")
    parser.add_argument("--sets", choices=(*SETS, "all", *TAILS), default="one-mm",
                        help="one set (default: the one-mm set), all nine, or a tail set: "
                             "tail (tail_rate.py's 1800 seeds of the one-mm grid), tail-3mm, "
                             "tail-long or tail-mid (tail_rate_3mm.py's, tail_rate_long.py's, "
                             "tail_rate_mid.py's)")
    args = parser.parse_args()
    settings = study.parse_settings(args.set, "screen.py")
    try:
        study.with_settings(study.TUNED, **settings)
    except (KeyError, TypeError, ValueError) as error:
        parser.exit(2, f"screen.py: {error}\n")
    try:
        sets = development_sets(list(SETS) if args.sets == "all" else [args.sets])
    except InputError as error:  # a tail set's JSON not written yet
        parser.exit(2, f"screen.py: {error} (tail_rate.py / tail_rate_3mm.py / "
                       "tail_rate_long.py / tail_rate_mid.py write it)\n")
    screen(settings, sets)


if __name__ == "__main__":
    main()

"""FINE_DEFAULTS on the one-mm development grid over 1800 noise seeds (3000-4799): a set large
enough to tell a remedy for the 1-mm misses from FINE_DEFAULTS beyond chance.

    python tuning/micro_steps/tail_rate.py                       # tail_rate.md, .json (30 min)
    python tuning/micro_steps/screen.py --sets tail --set NAME=VALUE   # a candidate beside it

Why: FINE_DEFAULTS leave about one held-out move in 46000 above 1 % (README.md, "The residual
on fresh seeds 243-302"), most of them 1-mm moves at 2 kg; the one-mm set (one_mm_moves.py: the
same grid, seeds 7-126, 13440 moves) holds 2 such misses, and a candidate's 0-4 there is a draw
(screen.draw_p). Fifteen times its seeds held 74 with the defaults before the set-point ramp
(28 / 46 S-curves / steps, none beyond 20 um): the rate to within about a quarter, so that a
remedy that halves it shows. The seeds are disjoint from every held-out and development seed
used (0-332). Rerun with the set-point ramp (tail_rate.md): 28 / 0, none beyond 20 um, every
S-curve summary as before, the steps' command activity 1279 V (1183), the counts of
`screen.py`'s run of it before the change (tail_ramp_band_steps.txt). Rerun with the peak
record below 3.5 mm (34 min beside the suite): every one of the 3600 seed summaries as before
(`study.same_outcome`; its moves are below the 2-mm gate of the defaults before), tail_rate.md
unchanged. Its FINE_DEFAULTS' summaries are the ones `screen.py --sets tail` compares a
candidate with.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import one_mm_moves
import study

TITLE = "one-mm tail set (the one-mm grid, seeds 3000-4799)"
GRID = one_mm_moves.ONE_MM_GRID
SEEDS = tuple(range(3000, 4800))
DEFAULTS = "FINE_DEFAULTS"


def run_tail_set(name, title, grid, seeds):
    """FINE_DEFAULTS (row DEFAULTS) on `grid` over `seeds`, outliers listed: HERE / `name`.md
    and .json, the summaries under `title`."""
    results = {title: {}}
    text = study.outlier_section(title, {DEFAULTS: study.TUNED}, grid, seeds, results[title],
                                 "The scenarios above 1 % overshoot, beyond 20 um or hunting")
    study.write_outputs(name, results, text)


def main():
    run_tail_set("tail_rate", TITLE, GRID, SEEDS)


if __name__ == "__main__":
    main()

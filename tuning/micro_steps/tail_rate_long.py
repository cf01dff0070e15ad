"""FINE_DEFAULTS on a long-move grid over 900 noise seeds (6600-7499): the tail set of the
80-140-mm moves at 2 kg, where a remedy for the creeping finish of long S-curves could show.

    python tuning/micro_steps/tail_rate_long.py       # tail_rate_long.md, .json (about 17 min)
    python tuning/micro_steps/screen.py --sets tail-long --set NAME=VALUE   # a candidate beside it

Why: two of FINE_DEFAULTS' four held-out misses over seeds 0-2 and 303-452 are 150-mm
S-curves at 2 kg whose last slip stops 80-100 um short and whose one-count pushes (5 um each
40-55 ms) have not finished when the return starts (seeds 343, 421: 20.2 / 23.7 um); the
development sets with long moves (wider, light: 40-120 mm, seeds 1-6) hold none, so no set
measures the rate. The grid: the one-mm grid's masses and positions (2.05, 2.25 kg; seven
positions) with 80 and 140-mm moves both ways (a move past a stroke end is mirrored; none of
them the held-out grid's values), over seeds disjoint from every seed used (0-452,
3000-6599).

Measured (tail_rate_long.md, 17 min beside a screen and a study): S-curves 0 of 50400 above 1 %,
6 beyond 20 um (20.0-23.3 um, 80 and 140-mm moves at both masses, all short of the target),
steps none outside the bounds (max e_ss 0.013 mm); none hunting or unstable; command activity
1895 / 1572 V. Six misses: a set on which a remedy that ends them could show (`screen.draw_p`(0,
6) = 0.03). Its FINE_DEFAULTS' summaries are the ones `screen.py --sets tail-long` compares a
candidate with.

Rerun with FINE_DEFAULTS since the light slip decel (light_slip_decel.py; 20 min beside
study.py): S-curves 0 of 50400 above 1 % and 0 beyond 20 um (max e_ss 0.013 mm), steps as
before; command activity 1613 / 1572 V. Every one of the 1800 summaries equals the light slip
decel's row of light_slip_decel.json (`study.same_outcome`). The six misses above were the
defaults' before (`study.PEAK_BELOW`); light_slip_decel.json keeps their summaries.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import one_mm_moves
import tail_rate

TITLE = "long-move tail set (80-140-mm moves at 2.05-2.25 kg, seeds 6600-7499)"
GRID = (one_mm_moves.ONE_MM_GRID[0], one_mm_moves.ONE_MM_GRID[1], "0.08,0.14,-0.08,-0.14")
SEEDS = tuple(range(6600, 7500))
DEFAULTS = tail_rate.DEFAULTS


def main():
    tail_rate.run_tail_set("tail_rate_long", TITLE, GRID, SEEDS)


if __name__ == "__main__":
    main()

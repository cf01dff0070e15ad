"""FINE_DEFAULTS on a three-mm grid over 1800 noise seeds (4800-6599): the tail set of the
2.75-3.25-mm moves at 2 kg, where a remedy for the held-out 3-mm misses could show.

    python tuning/micro_steps/tail_rate_3mm.py        # tail_rate_3mm.md, .json (31 min)
    python tuning/micro_steps/screen.py --sets tail-3mm --set NAME=VALUE   # a candidate beside it

Why: of FINE_DEFAULTS' five held-out misses over seeds 0-2 and 303-392, two are 3-mm moves at
2 kg (seed 367, a step, 1.04 %: a slower brake's trailing measurement lowered the slip
acceleration on record, which the peak record prevents below 2 mm only; seed 389, an S-curve,
1.03 %, not traced), and earlier defaults missed on 3-mm moves at 2 kg on seeds 23-52,
153-182, 183-212 and 243-302 too; the record set (2-4-mm moves at 2.05-3.35 kg, seeds 7-66)
holds none of them, so no development set measures the rate. The grid: the one-mm grid's masses and
positions (2.05, 2.25 kg; seven positions) with the record set's 2.75 and 3.25-mm moves both
ways (none of them the held-out grid's values), over seeds disjoint from every seed used
(0-392, 3000-4799).

Measured first with the defaults before the peak record below 3.5 mm (31 min beside a screen;
tail_rate_3mm.md of commit 000b65d): S-curves 28 of 100800 above 1 % (1.00-1.48 %), steps 5
(1.02-1.28 %), none beyond 20 um (max e_ss 0.013 / 0.008 mm), none hunting or unstable; command
activity 1627 / 1368 V. 33 misses: a set on which a remedy that halves the rate shows
(`screen.draw_p`), and the peak record below 3.5 mm left none (tail_3mm_peak_below_3.5mm.txt).
Rerun with it, FINE_DEFAULTS since (tail_rate_3mm.md, 37 min beside study.py): 0 / 0 above 1 %,
none beyond 20 um (max e_ss 0.014 / 0.009 mm), none hunting or unstable, 1711 / 1470 V: the
counts of screen.py's run before the change. Its FINE_DEFAULTS' summaries are the ones
`screen.py --sets tail-3mm` compares a candidate with.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import one_mm_moves
import tail_rate

TITLE = "three-mm tail set (2.75-3.25-mm moves at 2.05-2.25 kg, seeds 4800-6599)"
GRID = (one_mm_moves.ONE_MM_GRID[0], one_mm_moves.ONE_MM_GRID[1],
        "0.00275,0.00325,-0.00275,-0.00325")
SEEDS = tuple(range(4800, 6600))
DEFAULTS = tail_rate.DEFAULTS


def main():
    tail_rate.run_tail_set("tail_rate_3mm", TITLE, GRID, SEEDS)


if __name__ == "__main__":
    main()

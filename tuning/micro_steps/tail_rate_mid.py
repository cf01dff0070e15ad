"""FINE_DEFAULTS and the defaults before the light slip decel on a long-move grid at the middle
payloads, 2.5-4.1 kg, over 360 noise seeds (7500-7859): where the light slip decel's gate, a
slip acceleration on record of 5 m/s^2, lies.

    python tuning/micro_steps/tail_rate_mid.py       # tail_rate_mid.md, .json (about 40 min)
    python tuning/micro_steps/screen.py --sets tail-mid --set NAME=VALUE   # a candidate beside it

Why: the light slip decel (`slip_decel` 4 m/s^2 from `slip_decel_from` 5 m/s^2 on S-curves)
was chosen on sets whose long moves are at 2.05-2.25 kg (slips on record 6-9 m/s^2) or at
4.25 kg and heavier (3.2 at 5.75 kg), and was held out on the held-out grid's 2, 3.5, 5, 6.5
and 8 kg over 30 seeds. Traced on that grid (seed 1, from +46 mm by -150 mm), the slip on
record is 4.7 m/s^2 at 3.5 kg and 3.4 at 5 kg: the gate stays shut there, the last slip stops
80-100 um short and the move creeps in by one-count pushes for 0.5 s, the creeping finish that
the light slip decel ends at 2 kg. So between 2.25 and 4.25 kg some moves are braked with the
4-m/s^2 prediction and some not, by a threshold no set measured. The grid: five masses across
it, the one-mm grid's seven positions and the long-move tail set's 80 and 140-mm moves both
ways (a move past a stroke end is mirrored; no mass one of the held-out grid's), over seeds
disjoint from every seed used (0-542, 3000-7499); both rows, so that the gate's effect is
measured here and not only its outcome.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import tail_rate
import tail_rate_long

TITLE = "mid-payload tail set (80-140-mm moves at 2.5-4.1 kg, seeds 7500-7859)"
GRID = ("2.5,2.9,3.3,3.7,4.1", *tail_rate_long.GRID[1:])
SEEDS = tuple(range(7500, 7860))
DEFAULTS = tail_rate.DEFAULTS
BEFORE = "the defaults before the light slip decel"


def main():
    rows = {DEFAULTS: study.TUNED, BEFORE: study.with_settings(study.TUNED, **study.PEAK_BELOW)}
    results = {TITLE: {}}
    text = study.outlier_section(TITLE, rows, GRID, SEEDS, results[TITLE],
                                 "The scenarios above 1 % overshoot, beyond 20 um or hunting")
    study.write_outputs("tail_rate_mid", results, text)


if __name__ == "__main__":
    main()

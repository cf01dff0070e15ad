"""FINE_DEFAULTS and the defaults before the light slip decel on a long-move grid at the middle
payloads, 2.5-4.1 kg, over 360 noise seeds (7500-7859): where the light slip decel's gate, a
slip acceleration on record of 5 m/s^2, lies.

    python tuning/micro_steps/tail_rate_mid.py       # tail_rate_mid.md, .json (about 40 min)
    python tuning/micro_steps/screen.py --sets tail-mid --set NAME=VALUE   # a candidate beside it

Why: the light slip decel (`slip_decel` 4 m/s^2 from `slip_decel_from` 5 m/s^2 on S-curves)
was chosen on sets whose long moves are at 2.05-2.25 kg (slips on record 6-9 m/s^2) or at
4.25 kg and heavier (3.2 at 5.75 kg), and was held out on the held-out grid's 2, 3.5, 5, 6.5
and 8 kg over 60 seeds (483-542). Traced on that grid (seed 1, from +46 mm by -150 mm), the slip on
record is 4.7 m/s^2 at 3.5 kg and 3.4 at 5 kg: the gate stays shut there, the last slip stops
80-100 um short and the move creeps in by one-count pushes for 0.5 s, the creeping finish that
the light slip decel ends at 2 kg. So between 2.25 and 4.25 kg some moves are braked with the
4-m/s^2 prediction and some not, by a threshold no set measured. The grid: five masses across
it, the one-mm grid's seven positions and the long-move tail set's 80 and 140-mm moves both
ways (a move past a stroke end is mirrored; no mass one of the held-out grid's), over seeds
disjoint from every seed used (0-542, 3000-7499); both rows, so that the gate's effect is
measured here and not only its outcome.

Measured (tail_rate_mid.md, 40 min alone): S-curves, FINE_DEFAULTS 0 of 50400 outside the
bounds (max e_ss 0.011 mm, 1193 V), the defaults before 7 beyond 20 um (20.5-25.9 um, all
short; 2.5 and 2.9 kg, -140-mm moves from +20 / +60 mm; 1391 V): the light slip decel ends them
(`screen.draw_p`(0, 7) = 0.016) at 14 % less command activity, and no S-curve of the 3.3-4.1-kg
half, where its gate stays shut, ends beyond 20 um with either. Traced (seed 7706, 2.9 kg, from
+20 by -140 mm): slips on record 6.1-6.3 m/s^2; with the defaults before the last slip stops
102 um short and pushes of 5-15 um every 35-50 ms leave it 25.9 um off when the dwell ends; with
FINE_DEFAULTS it stops 17 um short and ends 7.5 um off. Steps: 2 beyond 20 um for both rows,
the same two (every one of the 360 step summaries the same: `study.same_outcome`), 2.5 kg from
+110 mm by +80 mm (seeds 7629, 7663), 21.1 um short: the first push after the hand-over starts
with the move controller's force still at 33 N and records F_s = 30 N, below the breakaway of
the later pushes (37-38 N), so the near ramp (from 40 um on set-points) caps each push's force
target at 1.05 F_s and lets it rise beyond only at 50 N/s: one push of 5-10 um every 235 ms
from 48 um short, 21 um left when the dwell ends. None above 1 % or hunting; steps 1301 V.
FINE_DEFAULTS' summaries are the ones `screen.py --sets tail-mid` compares a candidate with.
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

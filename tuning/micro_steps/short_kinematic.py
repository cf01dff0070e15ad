"""The kinematic factor 1.1 on short moves (`short_kinematic_speed`, below `peak_below` = 2 mm
of the reference's travel): on one_mm_moves.py's nine development sets against FINE_DEFAULTS,
the chosen row held out on fresh seeds 333-362.

    python tuning/micro_steps/short_kinematic.py    # short_kinematic.md, .json (27 min)

Why: FINE_DEFAULTS' S-curve misses (28 of the tail set's 100800 S-curves, the held-out S-curves
of seeds 161 and 325) are a tracking push braked late on a slip that accelerates faster than
the slip acceleration on record: braked after 30 um at 20 mm/s true on a record of 4.4 m/s^2,
the slip ran at 6.7 m/s^2 and stopped 15 um past (seed 325, traced). A kinematic factor k > 1
raises the speed the brake test assumes, sqrt(2 k a s), so the push is braked sooner. On every
move 1.3 left 54 S-curves of the nine sets 20-39 um off; on short moves only, 1.3 and 1.15 each
left a short S-curve beyond 20 um (a push braked so early that it stops 76 um short and the
creeping finish, one count a push, does not end within the dwell: README.md, "Screened after
the set-point ramp"). With 1.05 and 1.1 the held-out S-curves of seeds 161 and 325 and the
short-slip S-curve of seed 13 end within the bounds when traced; 1.1 is the larger of them.
FINE_DEFAULTS' summaries on the nine sets are ramp_band_steps.json's (its chosen row was
FINE_DEFAULTS then: `ramp_band_steps.chosen_summaries`), not run again. Since the peak record
below 3.5 mm joined FINE_DEFAULTS both rows are pinned to the defaults of this study's time
(`study.SET_POINT_RAMP`; the factor's gate, `peak_below`, stays at 2 mm). The choice rule of
README.md picks a row; unless it is the first, both are held out on the fresh seeds.

Measured (short_kinematic.md, 27 min beside screen.py): on the nine sets the counts of the
screen (nine_sets_short_kinematic_1.1.txt): 2 against 3 moves above 1 % (the one-mm set's
S-curve 0 against 1), none beyond 20 um or hunting, so the rule takes the row, by one move. On
fresh seeds 333-362 (32400 moves) the two rows tie: 0 / 0 above 1 % each, and each the same
S-curve 20.2 um off (seed 343, 2 kg from +46.25 mm by -150 mm: a long move's creeping finish
that runs out of dwell, which the factor on the first 2 mm does not reach); steps' command
activity 1189 V (1183). On the tail set (screen.py --sets tail, printout
tail_short_kinematic_1.1.txt) the S-curves 17 of 100800 above 1 % against 28, p = 0.14: not
beyond chance. Not adopted (README.md, "Studied after the set-point ramp").
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import one_mm_moves
import ramp_band_steps

DEFAULTS = "FINE_DEFAULTS (kinematic factor 1 on every move)"
CHOSEN = "kinematic factor 1.1 below 2 mm"
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time)
ROWS = {DEFAULTS: study.SET_POINT_RAMP,
        CHOSEN: {"short_kinematic_speed": 1.1, **study.SET_POINT_RAMP}}
HELD_OUT_SEEDS = tuple(range(333, 363))


def main():
    one_mm_moves.choose_on_these_sets("short_kinematic", ROWS,
                                      ramp_band_steps.chosen_summaries(DEFAULTS), HELD_OUT_SEEDS)


if __name__ == "__main__":
    main()

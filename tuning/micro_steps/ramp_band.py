"""The near ramp from further out (`ramp_band`) with the counts' speed at 2 mm/s (`slip_speed`):
pushes that start within 40 or 50 um of the target ramp slowly through the breakaway, as those
within the 30-um near band do, while the pushes from further out brake a slip's onset a count
later; on one_mm_moves.py's development sets, the chosen row held out on fresh seeds.

    python tuning/micro_steps/ramp_band.py    # ramp_band.md, .json (not run to the end: below)

The held-out steps of seeds 100 and 186 (1-mm moves at 2 kg) end 10 um past from a push 32-37 um
short, just outside the 30-um near band: it ramps at `ramp` (400 N/s) all the way, so when it
breaks away (seed 100: at 39.8 N measured) its force target leads by 16 N, the force loop's lag,
and the slip is at 6.7 mm/s true by its second count and runs 32 um on, 9 um past. The 40-um
near band (one_mm_moves.py, short_moves.py) ended them, but it also detects those pushes at one
count. `ramp_band` widens only the ramp's band: a push from within it ramps at `ramp` up to
`near_ceiling` F_s and at `near_ramp` beyond; the one-count detection stays within `near_band`.

A first run of the ramp band alone was stopped after the one-mm set, where no row could
qualify (its printout; S-curves / steps above 1 %, S-curves beyond 20 um): 40 um 0 / 0,
1 (22 um); 50 um 1 / 0, 1 (20 um); 65 um 3 / 0, 51 (28 um); FINE_DEFAULTS 1 / 1, 0. Traced
(`trace.py one-mm scurve 2.25 0.11 0.0011 --seed 122 --set ramp_band=4e-5`, 21.7 um; 7.5 with
FINE_DEFAULTS): the pushes that track the return part from the defaults' at its start, its last
slip stops 0.12 mm short (0.08 mm), and micro-steps of 5 um every 58 ms leave 22 um at the
dwell's end: the creeping finish of creeping_finish.py, whose 2-mm/s counts' speed ends it but
leaves the pushes 30-46 um short where a slip runs 30-40 um past (traced there, `trace.py
one-mm step 2.05 -0.11 -0.0009 --seed 10 --set slip_speed=2e-3`, 1.41 %). Together each covers the other's
failure: traced with both (`--set slip_speed=2e-3 --set ramp_band=5e-5`), that step and the
two other 2-mm/s misses of seeds 10 and 11 end 0.00 %, as do the held-out seeds 100 and 161
(1.01, 1.21 % with FINE_DEFAULTS); with 40 um seed 161 stays 1.21 %.

FINE_DEFAULTS' summaries on the development sets are one_mm_moves.json's (the same code and
settings: `ramp_band` 0 is the code before), not run again. The choice rule of README.md picks a
row, which is held out on fresh seeds 213-242. The rows below were stopped after the one-mm set
too, where neither could qualify, so ramp_band.md and .json are not written (rerun to write
them, about 35 min); their printout, S-curves / steps above 1 % of 6720 + 6720: 40 um 18 / 13,
none beyond 20 um; 50 um 28 S-curves (its steps not run). Traced (`trace.py one-mm scurve 2.25
-0.06 0.0011 --seed 12 --set slip_speed=2e-3 --set ramp_band=5e-5`, 2.12 %): a push from 88 um
short, outside the ramp band, is braked a count later at 14 mm/s true and runs 20 um past; a
slip's onset braked early is what keeps the 1-mm moves within 1 % from 60-110 um too.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import one_mm_moves


DEFAULTS = one_mm_moves.DEFAULTS
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time)
ROWS = {DEFAULTS: one_mm_moves.ROWS[DEFAULTS],
        "counts' speed 2 mm/s, near ramp from 40 um": {**study.RECORD_SPEED, "slip_speed": 2e-3,
                                                       "ramp_band": 4e-5},
        "counts' speed 2 mm/s, near ramp from 50 um": {**study.RECORD_SPEED, "slip_speed": 2e-3,
                                                       "ramp_band": 5e-5}}


def main():
    one_mm_moves.choose_on_these_sets(
        "ramp_band", ROWS, one_mm_moves.stored_summaries({DEFAULTS: "one_mm_moves.json"}))


if __name__ == "__main__":
    main()

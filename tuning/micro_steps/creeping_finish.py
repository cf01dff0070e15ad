"""The creeping finish: the counts' speed (`slip_speed`) raised from 1 to 2 mm/s, alone and
with the 40-um near band (and the kinematic factor 1.3) on short moves of a standing
reference, on one_mm_moves.py's development sets; the chosen row held out on fresh seeds.

    python tuning/micro_steps/creeping_finish.py    # creeping_finish.md, .json (36 min)

short_moves.py found why every remedy for the 1-mm misses left some S-curves 20-24 um off:
once the last slip of a move stops about 0.1 mm short, the pushes finish it by micro-steps of
5 um, about 58 ms each. Traced (`trace.py one-mm scurve 2.05 0.11 0.0011 --seed 60 --set
short_near_band=4e-5 --set short_standing=1`, 22.0 um off): a push from 0.11 mm short (the
S-curve's reference creeping to its end) creeps into its breakaway, its third count 3 ms after
the second (1.7 mm/s between counts, above `slip_speed` = 1 mm/s), so the kinematic speed
sqrt(2 a s) takes the creep's 15 um for a slip's (a = 6.4 m/s^2: 14 mm/s, a stop predicted
within 0.12 mm, the 65-um brake offset included) and the push is braked at 3.6 mm/s true
after 15 um and stops 0.11 mm short; within 75 um, the encoder's lead alone (one count
in one sample reads 5 mm/s) brakes every push at two counts, as `brake_offset` means it to,
and the micro-steps from 0.1 mm take the rest of the dwell. A slip's counts come faster once
it runs: from rest at 2-10 m/s^2 its second count (5 -> 10 um) follows the first within 0.4-0.9
ms, 5 mm/s or more between counts (2.7 mm/s at 0.5 m/s^2). At 2 mm/s that push is braked a count
later, at 7.1 mm/s true, and stops 73 um short; the trace ends 7.6 um off, and the wider
grid's 1.5-mm S-curve (`trace.py wider scurve 4.25 0.11 0.0015 --seed 2`, the same settings)
8.7 um (20.2). The three held-out misses are braked slips: 2 mm/s alone leaves them as
they are (1.01, 1.01, 1.21 %); with the 40-um short band the two steps end 0.00 % and seed 161
stays 1.21 % (the kinematic factor 1.3 too).

FINE_DEFAULTS' summaries on the development sets are one_mm_moves.json's (the same code and
settings), not run again. The choice rule of README.md picks a row, which is held out on fresh
seeds 213-242. It kept FINE_DEFAULTS: no move beyond 20 um in any row,
but 52-68 moves above 1 % against 4, the later brakes overshooting 1-mm moves (README.md, "Tried
after the 1-mm pushes, not kept: the counts' speed raised").
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import one_mm_moves


DEFAULTS = one_mm_moves.DEFAULTS
COUNTS_2 = {"slip_speed": 2e-3, **study.RECORD_SPEED}
SHORT_BAND = {"short_near_band": 4e-5, "short_standing": 1.0, **study.RECORD_SPEED}
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time)
ROWS = {DEFAULTS: one_mm_moves.ROWS[DEFAULTS],
        "counts' speed 2 mm/s": COUNTS_2,
        "counts' speed 2 mm/s, near band 40 um below 2 mm on a standing reference":
            {**COUNTS_2, **SHORT_BAND},
        "counts' speed 2 mm/s, near band 40 um and kinematic factor 1.3 below 2 mm on a "
        "standing reference": {**COUNTS_2, **SHORT_BAND, "short_kinematic_speed": 1.3}}


def main():
    one_mm_moves.choose_on_these_sets(
        "creeping_finish", ROWS, one_mm_moves.stored_summaries({DEFAULTS: "one_mm_moves.json"}))


if __name__ == "__main__":
    main()

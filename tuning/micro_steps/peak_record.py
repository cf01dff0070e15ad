"""The peak record on short moves (`peak_record_speed`, `peak_below`): chosen on the
development grids, held out on fresh seeds.

    python tuning/micro_steps/peak_record.py    # peak_record.md, .json (about 30 min)

On the unseen held-out seeds 23-82 every move FINE_DEFAULTS leave above 1 % is a 1-3-mm move at
2-3.5 kg: a short slip braked late because it accelerates faster than the last slip recorded,
the acceleration the stopping prediction uses (README.md, the end of "The decaying hand-over
offset"). Traced on the development set that shows it (short_slips.py: smallest.py's grid over
seeds 7-36), the record held 2.5 m/s^2 against about 4.8. The peak record records from
`peak_record_speed` and keeps the fastest. Everywhere (branch peak-scratch), keeping the
fastest alone left that set's misses as they were (9 / 0 of 3780 + 3780 above 1 %); recording
slower brakes too (from 10 mm/s) took them 9 / 2 -> 0 / 0, but left eleven 15-120-mm S-curves
of the other grids beyond 20 um: the pushes that finish long moves braked too early. Here it
acts only on moves shorter than `peak_below`: 2 mm (`cap_below`: every move whose 1 % lies
inside the 20-um band) or 5 mm (also the held-out grid's 3-mm moves, four of the thirteen
misses). Rows on FINE_DEFAULTS over the five development grids (noise seeds 1-6) and the
short-slip set (seeds 7-36); the choice rule of README.md picks a row, then it and
FINE_DEFAULTS are held out on noise seeds 93-122, which no study had run.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import first_record
import short_slips
import smallest


#: label: settings on top of FINE_DEFAULTS (the first row pinned to the defaults before the
#: peak record, those of the time)
ROWS = {"FINE_DEFAULTS (no peak record)": study.HANDOVER_OFFSET,
        **{f"peak record from 10 mm/s below {1e3 * below:g} mm": {
            **study.PEAK_RECORD, "peak_record_speed": 1e-2, "peak_below": below}
           for below in (2e-3, 5e-3)}}
SHORT_SLIPS = "short-slip development set (short_slips.py: smallest.py's grid, seeds 7-36)"
#: grid label: grid values
GRIDS = {**first_record.GRIDS, "wider development grid (study.py)": study.WIDE_DEVELOPMENT_GRID,
         SHORT_SLIPS: smallest.SMALLEST_DEVELOPMENT_GRID}
#: grid label: its noise seeds where they are not study.DEVELOPMENT_SEEDS
GRID_SEEDS = {SHORT_SLIPS: short_slips.SEEDS}
HELD_OUT = "held-out grid, fresh noise seeds (the first check of the chosen row)"
HELD_OUT_SEEDS = tuple(range(93, 123))


def main():
    study.choose_and_hold_out("peak_record", ROWS, GRIDS, HELD_OUT, HELD_OUT_SEEDS,
                              grid_seeds=GRID_SEEDS)


if __name__ == "__main__":
    main()

"""The record speed raised (`record_speed`, 25 mm/s in FINE_DEFAULTS since): rows on a record
set, the development grids, the short-slip and the ratchet sets, the chosen row held out on
fresh seeds.

    python tuning/micro_steps/record_speed.py    # record_speed.md, .json (44 min, half of it
                                                 # beside study.py)

Four of the five held-out moves the defaults before left above 1 % (seeds 52, 161, 165, 169;
README.md, the end of "The near ramp") are a push from 0.10-0.36 mm short braked late on a slip
acceleration recorded low. Traced (`trace.py held-out scurve 3.5 -0.0925 0.003 --seed 169`):
the slips of that 3-mm move at 3.5 kg record 4.9-5.7 m/s^2 from brakes at 33-51 mm/s true after
120-215 um; then one braked after 75 um at 27 mm/s true, the Kalman speed at 17 mm/s and the
encoder's backward difference at 20 mm/s (one count per 5 mm/s, and half a sample behind the
slip), records 2.7 m/s^2 (its measured speed 20.1 mm/s, just above the 20-mm/s record speed),
and the next push, predicted on it, brakes at 27 mm/s true 0.13 mm short and stops 44-47 um
past (1.57 %). A slip's mean acceleration from rest v^2 / (2 s) also grows with its travel (the
Stribeck drop: the friction falls as it speeds up), so a record from a short, slow brake is
low twice over. Raised to 25 or 30 mm/s, the record speed leaves the three 3-mm misses (seeds
52, 165, 169) within 1 % (0.00 %); the two 1-mm misses (seeds 100, 161) are on moves shorter
than `peak_below`, where the peak record decides from `peak_record_speed`, and stay as they
were. A first run on the five development grids (noise seeds 1-6), the short-slip set (seeds
7-36) and the ratchet set (seeds 7-66) found 25 and 30 mm/s tied with the defaults (one
smallest-grid S-curve and the ratchet set's 11-mm step above 1 % in each row, nothing else
outside the bounds; command activity within +1.2 %): those sets hold none of these 3-mm misses,
so the rule kept the defaults. Here a development set for them comes first, the record set:
2-4-mm moves (+-2.75 / 3.25 / 4 mm) at 2.05-3.35 kg over the wider grid's positions, no mass,
position or move of the held-out grid, development noise seeds 7-66. Rows the defaults and
25 mm/s (30 mm/s did the same as 25 everywhere in the first run, at a little more command
activity) on it and on the sets above; the choice rule of README.md picks a row, which is
held out on fresh seeds 183-212 (no study has run them).
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import cap_range


#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time, pinned)
ROWS = {"FINE_DEFAULTS (record from 20 mm/s)": study.NEAR_RAMP,
        **{f"record from {1e3 * speed:g} mm/s": {"record_speed": speed, **study.RECORD_SPEED}
           for speed in (2.5e-2,)}}
RECORD_SET = "record development set (2-4-mm moves at 2.05-3.35 kg, seeds 7-66)"
RECORD_GRID = ("2.05,2.45,2.9,3.35", study.WIDE_DEVELOPMENT_GRID[1],
               "0.00275,0.00325,0.004,-0.00275,-0.00325,-0.004")
#: the record set first, then the development sets of the studies before
GRIDS = {RECORD_SET: RECORD_GRID, **cap_range.GRIDS}
GRID_SEEDS = {RECORD_SET: tuple(range(7, 67)), **cap_range.GRID_SEEDS}
HELD_OUT_SEEDS = tuple(range(183, 213))


def main():
    study.choose_and_hold_out("record_speed", ROWS, GRIDS, cap_range.HELD_OUT, HELD_OUT_SEEDS,
                              grid_seeds=GRID_SEEDS)


if __name__ == "__main__":
    main()

"""Near the target, pushes that start from the last slip's measured force (`near_start`):
chosen on the development grids and the ratchet set, held out on fresh seeds.

    python tuning/micro_steps/near_start.py    # near_start.md, .json (21 min)

A push starts at F_0 + d `preload` B, B the force target at the last slip's brake, and B is
the fixed point of that start and the 400-N/s ramp, 75-86 N at 2 kg against a breakaway
measured at 40-46 N (README.md, "What B is"). So the force loop drives a push near the target
from far above the breakaway, the measured force passes it fast, and a slip braked at its
second count runs 20-40 um on: the hunting of the held-out seeds (35, 83, 90, 119) and of the
ratchet set (cap_range.py). Lowering B (the cap range) or detecting earlier (`near_force`
0.95) ended it but stalled creeping pushes elsewhere. With `near_start` s a push that starts
within `near_band` (30 um) of the target starts at F_0 + d s F_s instead, F_s the measured
force at the brake of the last slip recorded: the force then rises at the ramp's pace through
the breakaway. Traced first (s = 0.9 and 1.0): the seed-13 ratchet-set and the seed-119
held-out hunting moves end within 7.5 um without hunting, the ratchet set's 21.4-um seed-46
S-curve within 7.5 um, and the two light-grid S-curves `near_force` 0.95 left 21.8 / 23.0 um
off end within 7.5 / 12.9 um (0.9) and 7.5 / 18.2 um (1.0). Rows on FINE_DEFAULTS over the
five development grids (noise seeds 1-6), the short-slip set (seeds 7-36) and the ratchet set
(seeds 7-66); the choice rule of README.md picks a row, then it and FINE_DEFAULTS are held out
on noise seeds 123-152, which no held-out run had used.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import cap_range


#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time, pinned)
ROWS = {"FINE_DEFAULTS (pushes start at preload B)": {"near_start": 0.0, **study.PEAK_RECORD},
        **{f"near the target from {s:g} F_s": {"near_start": s, **study.PEAK_RECORD}
           for s in (0.9, 1.0)}}


def main():
    study.choose_and_hold_out("near_start", ROWS, cap_range.GRIDS, cap_range.HELD_OUT,
                              cap_range.HELD_OUT_SEEDS, grid_seeds=cap_range.GRID_SEEDS)


if __name__ == "__main__":
    main()

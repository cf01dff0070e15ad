"""One count from 0.95 B near the target (`near_force` 0.95): chosen on the development grids
and the ratchet set, held out on fresh seeds.

    python tuning/micro_steps/near_force.py    # near_force.md, .json (13 min)

A push that starts within `near_band` (30 um) of the target detects its slip at one count once
its force target has reached `near_force` times the breakaway force B, the force target at the
last slip. At 2 kg near the end of the stroke B ratchets from push to push far above the force
the piston breaks away at, so with `near_force` 1 the finishing pushes never reach it: they are
braked on their second count, run 20-40 um past and the move hunts (held-out seeds 35, 83, 90,
119; the ratchet set of cap_range.py, seeds 13, 51, 56, 61). Capping B instead left the
creeping pushes too weak (cap_range.py). A push starts at `preload` 0.8 B and ramps at 400 N/s,
so 0.95 B lets the one count act some 30 ms into a push at B = 80 N. On the ratchet set alone
(ratchet_scan.py) 0.95 left no move outside the bounds (FINE_DEFAULTS 6 of 4320 S-curves), 0.9
one step unstable and two S-curves beyond 20 um; 0.95 (and 0.9) had left 20-25-um S-curves on
the light grid before the breakaway cap and the peak record (README.md,
"The first record"). Rows on FINE_DEFAULTS over the five development grids (noise seeds 1-6),
the short-slip set (seeds 7-36) and the ratchet set (seeds 7-66); the choice rule of README.md
picks a row, then it and FINE_DEFAULTS are held out on noise seeds 123-152, which no held-out
run had used.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import cap_range


#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time, pinned)
ROWS = {"FINE_DEFAULTS (one count from B)": {"near_force": 1.0, "cap_from": 0.0, "cap_to": 0.0,
                                             **study.PEAK_RECORD},
        "one count from 0.95 B": {"near_force": 0.95, "cap_from": 0.0, "cap_to": 0.0,
                                  **study.PEAK_RECORD}}


def main():
    study.choose_and_hold_out("near_force", ROWS, cap_range.GRIDS, cap_range.HELD_OUT,
                              cap_range.HELD_OUT_SEEDS, grid_seeds=cap_range.GRID_SEEDS)


if __name__ == "__main__":
    main()

"""The breakaway cap on moves up to the track band (`cap_below` 12 mm): chosen on the
development grids, held out on fresh seeds.

    python tuning/micro_steps/cap_below.py    # cap_below.md, .json (16 min)

At 2 kg near +185 mm the 10-mm moves are pushed all the way (shorter than `track_band`), and
the breakaway force B, the force target at each slip, ratchets from push to push (traced,
held-out seed 119: 68 -> 78 N while every push is braked at a measured 38-46 N; README.md,
"The peak record on short moves"). Near the target the near band's one-count detection waits
for the target to reach B, so the pushes that finish the move are braked on their second
count, run 22-30 um past and cross the target back: the move is flagged hunting (seeds 35,
83, 90 and 119, the one pattern of hunting left). The breakaway cap keeps B within 1.4 times
the measured force, but only on moves shorter than `cap_below` (2 mm; on every move it left
15-25-mm S-curves beyond 20 um, amplitude_cap.md). Traced first with 12 mm (every move the
pushes make all the way, and the 8-mm moves of the development grids): the four hunting moves
end within 7.5 um, none hunting; the seed-2 1-mm S-curve is unchanged (1.42 %). Rows on
FINE_DEFAULTS over the five development grids (noise seeds 1-6) and the short-slip set
(seeds 7-36); the choice rule of README.md picks a row, then it and FINE_DEFAULTS are held
out on noise seeds 123-152, which no held-out run had used (near_slip_force.py on branch
near-measured was not held out).
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import peak_record


#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time; a
#: later default that changes it is to be pinned here, as peak_record.py pins its own)
ROWS = {"FINE_DEFAULTS (breakaway cap below 2 mm)": {"cap_below": 2e-3, **study.PEAK_RECORD},
        "breakaway cap below 12 mm": {"cap_below": 1.2e-2, **study.PEAK_RECORD}}
HELD_OUT = "held-out grid, fresh noise seeds (the first check of the chosen row)"
HELD_OUT_SEEDS = tuple(range(123, 153))


def main():
    study.choose_and_hold_out("cap_below", ROWS, peak_record.GRIDS, HELD_OUT, HELD_OUT_SEEDS,
                              grid_seeds=peak_record.GRID_SEEDS)


if __name__ == "__main__":
    main()

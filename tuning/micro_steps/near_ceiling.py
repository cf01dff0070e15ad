"""Near the target, pushes that ramp no higher than a fraction of the last slip's measured force
(`near_ceiling`; branch near-ceiling): rows on the development grids and the ratchet set.

    python tuning/micro_steps/near_ceiling.py    # near_ceiling.md, .json

A slip at 2 kg runs 20-40 um on after its second count whatever the detection (README.md,
"What B is"), so a push that starts within `near_band` (30 um) of the target should not slip:
with `near_ceiling` c its force target ramps no higher than F_0 + d c F_s, F_s the measured
force at the brake of the last slip recorded, and the push creeps on the bristles. Traced
first (the seed-13 and seed-46 ratchet-set S-curves, the seed-119 held-out one, the light
grid's seed-4 S-curve that `near_start` left 20.5 um short): c = 0.9 / 0.95 end none hunting
but 14.9-24.2 / 12.3-18.4 um off (creep at the ceiling is slow), 1.0 / 1.05 within 13.4 /
10.4 um, none hunting, so the rows are 1.0 and 1.05. Rows on
FINE_DEFAULTS over the five development grids (noise seeds 1-6), the short-slip set (seeds
7-36) and the ratchet set (seeds 7-66); the choice rule of README.md picks a row; a chosen row
is to be held out on fresh seeds 153-182.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import cap_range
import peak_record


#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time, pinned)
ROWS = {"FINE_DEFAULTS (no ceiling)": {"near_ceiling": 0.0},
        **{f"near the target at most {c:g} F_s": {"near_ceiling": c} for c in (1.0, 1.05)}}
HELD_OUT = "held-out grid, fresh noise seeds (the first check of the chosen row)"
HELD_OUT_SEEDS = tuple(range(153, 183))


def main():
    study.choose_and_hold_out(
        "near_ceiling", ROWS, {**peak_record.GRIDS, cap_range.RATCHET_SET: cap_range.RATCHET_GRID},
        HELD_OUT, HELD_OUT_SEEDS,
        grid_seeds={**peak_record.GRID_SEEDS, cap_range.RATCHET_SET: cap_range.RATCHET_SEEDS})


if __name__ == "__main__":
    main()

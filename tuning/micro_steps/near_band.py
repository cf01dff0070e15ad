"""One-count detection near the target (`near_band`, `near_force`): a prototype measured.

    python tuning/micro_steps/near_band.py    # about 50 min on 2 cores: near_band.md,
                                              # near_band.json

What the first record left above 1 % is one mechanism (README.md, "The first record"): at 2-2.6
kg a micro-step from 20-30 um short breaks away, is braked at its two-count detection (10 um),
already at 5-7 mm/s, and coasts 15-30 um more. Two counts keep the bristles' creep on a count's
edge from being taken for a slip; once a push's force has reached the last breakaway force B, a
count is the slip's start. With `near_band` > 0, a push that starts within it of the target
detects at one count once |F_t - F_0| >= `near_force` B. Rows, on top of FINE_DEFAULTS of the
time (near_band 0: off; the first row pins it, study.FIRST_RECORD): bands of 20, 30 and 40 um at
`near_force` 1, over noise seeds 1-6 on the five development grids of first_record.py and
study.py (smallest, light, wider, corner, 20-35 mm). The choice rule of README.md picks a row
(every move within 20 um and no hunting, then the fewest above 1 % summed over the grids); that
row and FINE_DEFAULTS are then held out on noise seeds 7 and 8, seen by nothing before.
study.py, rerun with the choice, made it FINE_DEFAULTS (near_band 30 um). Every row pins the
breakaway cap off (study.NEAR_BAND: it came after), so a rerun gives near_band.md again.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import first_record


#: label: settings on top of FINE_DEFAULTS
ROWS = {"FINE_DEFAULTS (two-count detection)": study.FIRST_RECORD,
        **{f"one count within {round(band * 1e6)} um at B": {"near_band": band,
                                                             "near_force": 1.0,
                                                             **study.NEAR_BAND}
           for band in (2e-5, 3e-5, 4e-5)}}
#: grid label: grid values
GRIDS = {**first_record.GRIDS,
         "wider development grid (study.py)": study.WIDE_DEVELOPMENT_GRID}
HELD_OUT = "held-out grid (the first check of the chosen row)"
HELD_OUT_SEEDS = (7, 8)


def main():
    study.choose_and_hold_out("near_band", ROWS, GRIDS, HELD_OUT, HELD_OUT_SEEDS)


if __name__ == "__main__":
    main()

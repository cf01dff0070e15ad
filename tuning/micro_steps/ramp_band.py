"""The near ramp from further out (`ramp_band`): pushes that start within 40, 50 or 65 um of the
target ramp slowly through the breakaway, as those within the 30-um near band do, on
one_mm_moves.py's development sets; the chosen row held out on fresh seeds.

    python tuning/micro_steps/ramp_band.py    # ramp_band.md, .json

The held-out steps of seeds 100 and 186 (1-mm moves at 2 kg) end 10 um past from a push 32-37 um
short, just outside the 30-um near band: it ramps at `ramp` (400 N/s) all the way, so when it
breaks away (seed 100: at 39.8 N measured) its force target leads by 16 N, the force loop's lag,
and the slip is at 6.7 mm/s true by its second count and runs 32 um on, 9 um past. The 40-um near band (one_mm_moves.py, short_moves.py) ended
them, but it also detects those pushes at one count, and it moved some S-curves' last slips
further short (one 22 um off on the one-mm set). `ramp_band` widens only the ramp's band: a push
from within it ramps at `ramp` up to `near_ceiling` F_s and at `near_ramp` beyond; the one-count
detection stays within `near_band`. Traced with 50 um (`--set ramp_band=5e-5`): seeds 100 and
186 end 0.00 % (1.01 %), the S-curve of seed 161 0.00 % (1.21 %), and the one-mm S-curve that
the 40-um band left 22 um off (`trace.py one-mm scurve 2.05 0.11 0.0011 --seed 60`) 7.6 um
(7.5 with FINE_DEFAULTS); 40 um: 0.00 / 0.00 / 1.21 %, 13.0 um.

FINE_DEFAULTS' summaries on the development sets are one_mm_moves.json's (the same code and
settings: `ramp_band` 0 is the code before), not run again. The choice rule of README.md picks a
row, which is held out on fresh seeds 213-242.
"""

from servopneu_jax.io.json_file import read_json_object

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import cap_range
import one_mm_moves


DEFAULTS = next(iter(one_mm_moves.ROWS))
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time)
ROWS = {DEFAULTS: one_mm_moves.ROWS[DEFAULTS],
        "near ramp from 40 um": {"ramp_band": 4e-5},
        "near ramp from 50 um": {"ramp_band": 5e-5},
        "near ramp from 65 um (the brake offset)": {"ramp_band": 6.5e-5}}


def main():
    earlier = read_json_object(study.HERE / "one_mm_moves.json")
    stored = {title: {key: summary for key, summary in earlier[title].items()
                      if key.startswith(f"{DEFAULTS} / ")} for title in one_mm_moves.GRIDS}
    study.choose_and_hold_out("ramp_band", ROWS, one_mm_moves.GRIDS, cap_range.HELD_OUT,
                              one_mm_moves.HELD_OUT_SEEDS, grid_seeds=one_mm_moves.GRID_SEEDS,
                              stored=stored)


if __name__ == "__main__":
    main()

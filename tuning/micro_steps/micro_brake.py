"""The micro-step brake (`micro_brake`): a push braked within two counts brakes back to a
fraction of its measured force, not to F_0, on one_mm_moves.py's development sets; the chosen
row held out on fresh seeds.

    python tuning/micro_steps/micro_brake.py    # micro_brake.md, .json

Every remedy for the held-out 1-mm misses so far left some S-curves beyond 20 um: the creeping
finish (creeping_finish.py, ramp_band.py), where the last slip of a move stops 0.1 mm short and
micro-steps of 5 um every 58 ms run out of dwell. A micro-step creeps on the bristles below the
breakaway (37-39 N measured against 40-42 at a slip, 2 kg) and is braked at two counts; the
brake (0.25 V/N back to F_0) drives the pressures 6-11 N past F_0, and the next push spends
10 ms getting back and 40 more rebuilding the force through the force loop's lag. Braked back
to half its force (`micro_brake` 0.5) it is held by static friction, the brake takes about 25 ms
instead of 6, and the piston creeps 10-15 um a step instead of 5 (traced: `trace.py one-mm
scurve 2.05 0.11 0.0011 --seed 60 --set micro_brake=0.5 --set short_near_band=4e-5 --set
short_standing=1`, 7.3 um against 22.0 without the micro brake). Alone it also ends the held-out
1-mm steps of seeds 100 and 186 (1.01 % -> 0.00 %; seed 161, a slip faster than its record,
stays 1.21 %), and the ramp band's 21.7-um S-curve (`trace.py one-mm scurve 2.25 0.11 0.0011
--seed 122 --set ramp_band=4e-5 --set micro_brake=0.5`) ends 7.5 um off.

FINE_DEFAULTS' summaries on the development sets are one_mm_moves.json's (the same code and
settings: `micro_brake` 0 is the code before), not run again. The choice rule of README.md picks
a row, which is held out on fresh seeds 213-242.
"""

from servopneu_jax.io.json_file import read_json_object

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import cap_range
import one_mm_moves


DEFAULTS = next(iter(one_mm_moves.ROWS))
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time)
ROWS = {DEFAULTS: one_mm_moves.ROWS[DEFAULTS],
        "micro-steps braked to half their force": {"micro_brake": 0.5},
        "micro-steps braked to a quarter of their force": {"micro_brake": 0.25}}


def main():
    earlier = read_json_object(study.HERE / "one_mm_moves.json")
    stored = {title: {key: summary for key, summary in earlier[title].items()
                      if key.startswith(f"{DEFAULTS} / ")} for title in one_mm_moves.GRIDS}
    study.choose_and_hold_out("micro_brake", ROWS, one_mm_moves.GRIDS, cap_range.HELD_OUT,
                              one_mm_moves.HELD_OUT_SEEDS, grid_seeds=one_mm_moves.GRID_SEEDS,
                              stored=stored)


if __name__ == "__main__":
    main()

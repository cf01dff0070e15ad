"""tuning/best/gains.json (FINE_DEFAULTS) on noise seeds no study had run before it.

    python tuning/micro_steps/fresh_seeds.py    # fresh_seeds.md, .json (about 9 min)

Every choice of FINE_DEFAULTS was made, or checked, on seeds 0-22 of the held-out grid, and
some of those seeds' misses motivated a setting (README.md). Above 1 % overshoot is rarer than
one move in a thousand there, so here seeds 23-52 (never run before: 30 x 1080 moves), with
the gains file a user gets, measure how often the issue-7 bounds are missed on unseen noise.
One compiled program per shape serves every seed (the seed is an argument of the sweep).
First run before the hand-over offset (its counts are in README.md, "Fresh seeds 23-52"); the
committed output is the rerun with the peak record, before the near ramp. With the near ramp
these seeds were run by near_ramp_seeds.py on the settings FINE_DEFAULTS now hold (the same
gains and seeds as a rerun here, which was not made).
"""

import pathlib

from servopneu_jax.cli.main import HELD_OUT_GRID
from servopneu_jax.control.presets import gains_to_dict
from servopneu_jax.io.gains_json import read_gains_json

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study

HERE = pathlib.Path(__file__).resolve().parent
BEST = HERE.parent / "best" / "gains.json"


SEEDS = tuple(range(23, 53))
LABEL = "tuning/best/gains.json"


def main():
    kind, gains, document = read_gains_json(BEST)
    # the study's sweeps run the fine kind with volume scaling: the file must say the same
    assert kind == "fine" and document["settings"] == {"volume_scaling": True}, document
    assert gains_to_dict(gains) == gains_to_dict(study.TUNED), "tuning/best is not FINE_DEFAULTS"
    results = {}
    text = study.outlier_section("Held-out grid, fresh noise seeds", {LABEL: gains},
                                 HELD_OUT_GRID, SEEDS, results,
                                 "The scenarios above 1 % overshoot, beyond 20 um or hunting",
                                 first_column="gains")
    study.write_outputs("fresh_seeds", results, text)


if __name__ == "__main__":
    main()

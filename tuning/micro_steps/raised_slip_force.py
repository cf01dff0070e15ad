"""The slip force raised (`slip_force_raise` 1), chosen or not by the choice rule: on
one_mm_moves.py's nine development sets, the long-move and the mid-payload tail sets against
FINE_DEFAULTS, the chosen row held out on fresh seeds 573-602.

    python tuning/micro_steps/raised_slip_force.py   # raised_slip_force.md, .json (about 60 min)

Why: the mid-payload tail set (tail_rate_mid.py) showed two long steps at 2.5 kg ending 21.1 um
short because the near ramp's ceiling rests on a force record made while the move
controller's force decayed; `slip_force_raise` 1 ends both, and screened on every set
(`screen.py`, printouts *_slip_force_raise.txt) and held out on seeds 543-572
(slip_force_raise.py) it changed no other count. This is the study: the choice rule of
README.md over the eleven sets (`GRIDS`, `GRID_SEEDS`; FINE_DEFAULTS' summaries stored:
light_slip_decel.json's chosen row on the nine sets, tail_rate_long.json's and
tail_rate_mid.json's on the tail sets, not run again), then, unless it keeps the first row,
both rows held out on fresh seeds.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import cap_range
import light_slip_decel
import one_mm_moves
import tail_rate_long
import tail_rate_mid
from servopneu_jax.io.json_file import read_json_object

DEFAULTS = "FINE_DEFAULTS"
CHOSEN = "the slip force raised"
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time)
ROWS = {DEFAULTS: {"slip_force_raise": 0.0}, CHOSEN: {"slip_force_raise": 1.0}}
HELD_OUT_SEEDS = tuple(range(573, 603))
#: the eleven sets: light_slip_decel.py's ten and the mid-payload tail set
GRIDS = {**light_slip_decel.GRIDS, tail_rate_mid.TITLE: tail_rate_mid.GRID}
GRID_SEEDS = {**light_slip_decel.GRID_SEEDS, tail_rate_mid.TITLE: tail_rate_mid.SEEDS}


def defaults_stored(label):
    """FINE_DEFAULTS' stored summaries on the eleven sets, their keys under `label`."""
    stored = light_slip_decel.chosen_summaries(label)
    for script in (tail_rate_long, tail_rate_mid):
        summaries = read_json_object(study.HERE / f"{script.__name__}.json")[script.TITLE]
        stored[script.TITLE] = one_mm_moves.row_as(summaries, script.DEFAULTS, label)
    return stored


def main():
    study.choose_and_hold_out("raised_slip_force", ROWS, GRIDS, cap_range.HELD_OUT,
                              HELD_OUT_SEEDS, grid_seeds=GRID_SEEDS,
                              stored=defaults_stored(DEFAULTS))


if __name__ == "__main__":
    main()

"""The slip offset kept through a move's ending with its stop predicted at 4 m/s^2
(`ending_after_move` 1, `slip_decel` 4 m/s^2; FINE_DEFAULTS 0, 0): on one_mm_moves.py's nine
development sets and the long-move tail set against FINE_DEFAULTS, the chosen row held out on
fresh seeds 453-482.

    python tuning/micro_steps/slip_decel.py    # slip_decel.md, .json (40 min)

Why: the long-move tail set (tail_rate_long.py: 80 / 140-mm moves at 2.05-2.25 kg, seeds
6600-7499) holds 6 S-curves beyond 20 um with FINE_DEFAULTS, each a creeping finish: the last
slip stops 0.1 mm short and one-count pushes of 5 um each 40-55 ms have not ended when the
return starts. Two mechanisms leave the last slip short. (1) The slip offset's gate closes on
an S-curve's creeping end (ending_after_move.py): `ending_after_move` ends 4 of the 6 and ties
on the nine sets (2 against 2, the same moves), so the rule kept FINE_DEFAULTS. (2) After a
move a slip is braked on a stop predicted at `decel`, 2 m/s^2, and stops far sooner: traced
(the long-move S-curve of seed 7154, 2.25 kg from +20 mm by -140 mm, and the held-out ones of
seeds 343 and 421), brakes at 13, 27, 38, 41 mm/s true stop within 35, 80, 130, 175 um, about v
x 3-4 ms, where v^2 / (2 x 2 m/s^2) + v x 0.75 ms predicts 52, 200, 390, 450 um; each slip
then lands at half the distance and the last one 0.1 mm short. At 4 m/s^2 (3 and 6 do the
same there) the three traced moves end 7.5 um off. `slip_decel` acts on the pushes that
predict with the slip offset only: after a move of the two-valve controller (one beyond the
10-mm track band, where 1 % is 0.1 mm or more), from beyond `brake_offset`. FINE_DEFAULTS'
summaries are peak_below.json's chosen row on the nine sets (`screen.nine_set_defaults`) and
tail_rate_long.json's, not run again. The choice rule of README.md, here over the ten sets,
picks a row; unless it is the first, both are held out on the fresh seeds.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import cap_range
import one_mm_moves
import screen
import tail_rate_long
from servopneu_jax.io.json_file import read_json_object

DEFAULTS = "FINE_DEFAULTS"
CHOSEN = "the slip offset kept through a move's ending, its stop at 4 m/s^2"
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time)
ROWS = {DEFAULTS: {}, CHOSEN: {"ending_after_move": 1.0, "slip_decel": 4.0}}
HELD_OUT_SEEDS = tuple(range(453, 483))
GRIDS = {**one_mm_moves.GRIDS, tail_rate_long.TITLE: tail_rate_long.GRID}
GRID_SEEDS = {**one_mm_moves.GRID_SEEDS, tail_rate_long.TITLE: tail_rate_long.SEEDS}


def main():
    stored = screen.nine_set_defaults(DEFAULTS)
    stored[tail_rate_long.TITLE] = read_json_object(
        study.HERE / "tail_rate_long.json")[tail_rate_long.TITLE]
    study.choose_and_hold_out("slip_decel", ROWS, GRIDS, cap_range.HELD_OUT,
                              HELD_OUT_SEEDS, grid_seeds=GRID_SEEDS, stored=stored)


if __name__ == "__main__":
    main()

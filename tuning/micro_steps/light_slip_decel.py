"""The slip decel gated to light payloads and S-curves, chosen or not by the choice rule:
`ending_after_move` 1, `slip_decel` 4 m/s^2 from a slip acceleration on record of 5 m/s^2
(`slip_decel_from`), after a velocity reference only (`slip_decel_curves` 1); all 0 in
FINE_DEFAULTS before, these values since. On one_mm_moves.py's nine development sets and the
long-move tail set against FINE_DEFAULTS, the chosen row held out on fresh seeds 513-542.

    python tuning/micro_steps/light_slip_decel.py   # light_slip_decel.md, .json (40 min)

Why: slip_decel_gated.py screened this row (nine sets: 2 against 2 outside the bounds, the
same moves, every step summary as FINE_DEFAULTS'; long-move tail set: 0 against 6 S-curves
beyond 20 um) and held it out on seeds 483-512 (a tie, 1 against 1), as a measurement. This is
the study: the choice rule of README.md over the ten sets (`GRIDS`, `GRID_SEEDS`; FINE_DEFAULTS'
summaries from peak_below.json's chosen row and tail_rate_long.json of the time, not run again,
since kept as this study's first row: `defaults_before`), then, unless it keeps the first row,
both rows held out on fresh seeds.

Measured (light_slip_decel.md, 42 min, beside study.py): on the nine sets as screened, 2
against 2 above 1 % (the same one-mm S-curve and ratchet step), none beyond 20 um or
hunting, every step summary and every S-curve summary of the sets without moves beyond the
track band the same (one-mm, record, smallest-move, short-slip, ratchet), the S-curves of the
light, corner, 20-35-mm and wider grids at -2.5 to -5 % command activity; on the long-move tail
set 0 against 6 S-curves beyond 20 um (max e_ss 0.013 against 0.023 mm, 1613 against 1895 V),
every one of its 900 step summaries the same. FINE_DEFAULTS fail the rule's veto there, the row
passes it: the rule takes the row, with no more moves above 1 % anywhere. Held out on fresh
seeds 513-542: 0 of 32400 outside the bounds each, none hunting, the S-curves' max e_ss 0.015
against 0.020 mm and command activity 1392 against 1436 V (-3 %), every step summary the same
(max e_ss 0.011 mm, 1196 V). Adopted as FINE_DEFAULTS (the light slip decel; README.md, "Long
moves"); the seeds 513-542 are spent, the next free one is 543.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import cap_range
import one_mm_moves
import peak_below
import tail_rate_long
from servopneu_jax.io.json_file import read_json_object

DEFAULTS = "FINE_DEFAULTS"
CHOSEN = "the slip decel 4 m/s^2 from 5 m/s^2 on S-curves, the slip offset through the ending"
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time,
#: `study.PEAK_BELOW`; the chosen one FINE_DEFAULTS since)
ROWS = {DEFAULTS: study.PEAK_BELOW,
        CHOSEN: {"ending_after_move": 1.0, "slip_decel": 4.0, "slip_decel_from": 5.0,
                 "slip_decel_curves": 1.0}}
HELD_OUT_SEEDS = tuple(range(513, 543))
#: the ten sets: one_mm_moves.py's nine and the long-move tail set
GRIDS = {**one_mm_moves.GRIDS, tail_rate_long.TITLE: tail_rate_long.GRID}
GRID_SEEDS = {**one_mm_moves.GRID_SEEDS, tail_rate_long.TITLE: tail_rate_long.SEEDS}


def defaults_before(label):
    """FINE_DEFAULTS' stored summaries on the ten sets before the light slip decel
    (`study.PEAK_BELOW`: peak_below.json's chosen row on the nine sets, tail_rate_long.json's
    of the time on the long-move set, kept here as light_slip_decel.json's first row), their
    keys under `label`: what slip_decel.py and this study compared a candidate with."""
    stored = peak_below.chosen_summaries(label)
    long_moves = read_json_object(study.HERE / "light_slip_decel.json")[tail_rate_long.TITLE]
    stored[tail_rate_long.TITLE] = one_mm_moves.row_as(long_moves, DEFAULTS, label)
    return stored


def chosen_summaries(label):
    """The chosen row's stored summaries on the nine sets (light_slip_decel.json), their keys
    under `label`: FINE_DEFAULTS since the light slip decel, what a screen and a study compare
    a candidate with (its long-move summaries are tail_rate_long.json's)."""
    return one_mm_moves.stored_as(CHOSEN, "light_slip_decel.json", label)


def main():
    study.choose_and_hold_out("light_slip_decel", ROWS, GRIDS, cap_range.HELD_OUT,
                              HELD_OUT_SEEDS, grid_seeds=GRID_SEEDS,
                              stored=defaults_before(DEFAULTS))


if __name__ == "__main__":
    main()

"""The decaying hand-over offset (`handover_decay`): chosen on the development grids, held out.

    python tuning/micro_steps/handover_offset.py    # handover_offset.md, .json (about 26 min)

When the pushes that track a moving reference fall `track_band` (10 mm) behind, they hand the
move to the two-valve controller, which then saw a 10-mm error step on a reference still moving
at about 80 mm/s. Traced (README.md, the misses after "The breakaway cap on short moves"):
every hand-over miss found on the held-out grid is the return of a 30-mm S-curve to +185 mm
(seed 14 at 3.5 kg; seeds 27 and 49 at 8 kg: 1.39-3.23 % past the target; the speed gate of
branch `handover`, its handover.py, was not kept). With `handover_decay` tau the move
controller follows x_ref - d and v_ref + d / tau from the hand-over on, d the error at the
hand-over decaying as exp(-t / tau): it starts from where the piston is. Rows, on top of
FINE_DEFAULTS of the time (the first row: the defaults before, no offset), over noise seeds 1-6
on the development grids whose moves are longer than the track band (the smallest-move
grid's, at most 2.5 mm, are pushed all the way and never handed over); the choice rule of
README.md picks a row, then that row and the first are held out on noise seeds 53-82, which
no study had run (the traced misses came from seeds 14, 27 and 49: they are not a check of
this choice). study.py, rerun with the choice, made it FINE_DEFAULTS (50 ms).
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import first_record


#: label: settings on top of FINE_DEFAULTS (pinned to the defaults before the peak record,
#: those of the time)
ROWS = {"the defaults before the hand-over offset (none)": study.BREAKAWAY_CAP,
        **{f"hand-over offset decaying in {1e3 * tau:g} ms": {"handover_decay": tau,
                                                              **study.HANDOVER_OFFSET}
           for tau in (0.05, 0.1, 0.2)}}
#: grid label: grid values
GRIDS = {name: grid for name, grid in first_record.GRIDS.items() if "smallest" not in name} | {
    "wider development grid (study.py)": study.WIDE_DEVELOPMENT_GRID}
HELD_OUT = "held-out grid, fresh noise seeds (the first check of the chosen row)"
HELD_OUT_SEEDS = tuple(range(53, 83))


def main():
    study.choose_and_hold_out("handover_offset", ROWS, GRIDS, HELD_OUT, HELD_OUT_SEEDS)


if __name__ == "__main__":
    main()

"""The decaying hand-over offset (`handover_decay`): chosen on the development grids, held out.

    python tuning/micro_steps/handover_offset.py    # handover_offset.md, .json (about 30 min)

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

import importlib.util
import pathlib

from servopneu_jax.cli.main import HELD_OUT_GRID
from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.json_file import write_json

HERE = pathlib.Path(__file__).resolve().parent


def _load(name):
    spec = importlib.util.spec_from_file_location(f"micro_steps_{name}", HERE / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


study, first_record = _load("study"), _load("first_record")

#: label: settings on top of FINE_DEFAULTS
ROWS = {"the defaults before the hand-over offset (none)": {"handover_decay": 0.0},
        **{f"hand-over offset decaying in {1e3 * tau:g} ms": {"handover_decay": tau}
           for tau in (0.05, 0.1, 0.2)}}
#: grid label: grid values
GRIDS = {name: grid for name, grid in first_record.GRIDS.items() if "smallest" not in name} | {
    "wider development grid (study.py)": study.WIDE_DEVELOPMENT_GRID}
HELD_OUT = "held-out grid, fresh noise seeds (the first check of the chosen row)"
HELD_OUT_SEEDS = tuple(range(53, 83))


def main():
    results, text = {}, []
    rows = {label: study.with_settings(study.TUNED, **settings)
            for label, settings in ROWS.items()}
    for name, grid_values in GRIDS.items():
        results[name] = {}
        section = study.seed_section(f"{name[0].upper()}{name[1:]}", rows, grid_values,
                                     study.DEVELOPMENT_SEEDS, results[name])
        text += section
        print("\n".join(section), flush=True)
    chosen = study.choose(ROWS, results)
    text += [f"The choice rule takes: {chosen}", ""]
    if chosen is not None and chosen != next(iter(ROWS)):
        listing = study.outlier_header("settings")

        def list_held_out(label, shape, seed, result, grid):
            listing.extend(study.outlier_rows(result, grid, seed, shape, label))

        held_out = {label: rows[label] for label in (next(iter(ROWS)), chosen)}
        results[HELD_OUT] = {}
        text += study.seed_section(f"{HELD_OUT[0].upper()}{HELD_OUT[1:]}", held_out,
                                   HELD_OUT_GRID, HELD_OUT_SEEDS, results[HELD_OUT],
                                   list_held_out)
        text += ["The held-out scenarios above 1 % overshoot, beyond 20 um or hunting", "",
                 *listing, ""]
    write_json(HERE / "handover_offset.json", {"chosen": chosen, **results})
    atomic_write_text(HERE / "handover_offset.md", "\n".join(text))
    print("\n".join(text))


if __name__ == "__main__":
    main()

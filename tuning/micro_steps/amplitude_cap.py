"""The breakaway cap confined to short moves (`cap_below`): a prototype measured.

    python tuning/micro_steps/amplitude_cap.py    # amplitude_cap.md, amplitude_cap.json

The cap c (`breakaway_cap`: B rises above max(B, c |F - F_0|) no further), measured on every
move (branch breakaway-cap, breakaway_cap.py and .md there; README.md, "After the near band"),
cut the five development grids' overshoots 9 -> 0-5 of 9432 but left 5-177 moves beyond 20
um, all those listed 15-25-mm moves, where 1 % is 150-250 um and a slip's 10-20 um overshoot
counts for nothing. Every overshoot above 1 % left on held-out seeds 0-8 was a 1-mm move. With
`cap_below` = 2 mm the cap acts only on moves shorter than 2 mm, where 1 % of the move lies
inside the 20-um error band (the move: |x_ref - the reference where it last started to move|,
the travel so far, so the pushes that track a longer move's first 2 mm are capped too).
Rows, on top of FINE_DEFAULTS of the time (the first row: no cap, as FINE_DEFAULTS were
before this choice), over noise seeds 1-6 on the development grids that hold moves shorter
than 2 mm (smallest, light, wider; the corner and 20-35-mm grids, whose moves are all 20 mm
or more, in amplitude_cap_corners.py, run after); the choice rule of README.md picks a row, then
that row and the first are held out on noise seeds 9 and 10. study.py, rerun with the choice,
made it FINE_DEFAULTS (cap 1.4 below 2 mm); amplitude_cap_held_out.py holds it out on more
seeds.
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
CAP_BELOW = 2e-3  # [m]
ROWS = {"the defaults before the cap (no cap)": {"breakaway_cap": 0.0},
        **{f"breakaway cap {cap:g} below 2 mm": {"breakaway_cap": cap, "cap_below": CAP_BELOW}
           for cap in (1.4, 1.25, 1.1)}}
#: grid label: grid values
GRIDS = {name: grid for name, grid in first_record.GRIDS.items() if "corner" not in name
         and "20-35" not in name} | {"wider development grid (study.py)":
                                    study.WIDE_DEVELOPMENT_GRID}
HELD_OUT = "held-out grid (the first check of the chosen row)"
HELD_OUT_SEEDS = (9, 10)


def main():
    results, text = {}, []
    rows = {label: study.with_settings(study.TUNED, **settings) for label, settings in ROWS.items()}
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
    write_json(HERE / "amplitude_cap.json", {"chosen": chosen, **results})
    atomic_write_text(HERE / "amplitude_cap.md", "\n".join(text))
    print("\n".join(text))


if __name__ == "__main__":
    main()

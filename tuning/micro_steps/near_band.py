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
    write_json(HERE / "near_band.json", {"chosen": chosen, **results})
    atomic_write_text(HERE / "near_band.md", "\n".join(text))
    print("\n".join(text))


if __name__ == "__main__":
    main()

"""The ending reference (`ending_speed`): its choice over noise seeds, and what it gives held out.

    python tuning/micro_steps/ending.py       # about 10 min on 2 cores: ending.md, ending.json

The measurement the ending reference was chosen on and held out with (study.py, rerun since,
repeats parts 1-2 among its own rows; part 3 is only here):
1. The wider development grid over noise seeds 1-6 (study.py's seed table): the ending
   reference at 5, 10 (FINE_DEFAULTS) and 20 mm/s; the defaults before it are that table's
   "approach stop 0.1 mm" row in results.md (the same code path: `ending_speed` acts only
   through the approach stop).
2. The held-out grid (`servopneu evaluate`'s, dwell 1.5 s) on noise seed 0, then seeds 1-2:
   FINE_DEFAULTS and the defaults before the ending reference on the volume-scaled loop with the
   random-search two-valve gains, and FINE_DEFAULTS with the thesis's gains (seed 0).
3. The held-out grid on noise seeds 3 and 4, which no study had run before this choice:
   FINE_DEFAULTS and the defaults before the ending reference.
Then every FINE_DEFAULTS held-out scenario that overshoots by more than 1 %, ends beyond 20 um
or hunts. FINE_DEFAULTS here are those of the time, before the counts' speed
(study.ENDING_REFERENCE): ending.md was measured then, and a rerun gives it again.
"""

import pathlib

from servopneu_jax.control.presets import preset_gains
from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.json_file import write_json
from servopneu_jax.tune.held_out import HELD_OUT_GRID

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study

HERE = pathlib.Path(__file__).resolve().parent

BEFORE = "approach stop on a standing reference only (the defaults before the ending reference)"
#: FINE_DEFAULTS and the defaults before the ending reference, side by side
THEN = study.with_settings(study.TUNED, **study.ENDING_REFERENCE)
BEFORE_AND_AFTER = {study.ENDING_REFERENCE_LABEL: THEN,
                    BEFORE: study.with_settings(study.TUNED, **study.APPROACH_STOP)}
#: section: (grid values, noise seeds, {row label: gains})
SECTIONS = {
    "wider development grid": (study.WIDE_DEVELOPMENT_GRID, study.DEVELOPMENT_SEEDS, {
        label: study.with_settings(study.TUNED, **settings)
        for label, settings in study.ENDING_ROWS.items()}),
    "held-out grid, seed 0": (HELD_OUT_GRID, (0,), {
        **BEFORE_AND_AFTER, f"{study.ENDING_REFERENCE_LABEL}, thesis universal gains":
            study.with_settings(preset_gains("fine"), **study.ENDING_REFERENCE)}),
    "held-out grid, seeds 1-2": (HELD_OUT_GRID, study.HELD_OUT_OTHER_SEEDS, BEFORE_AND_AFTER),
    "held-out grid, seeds 3-4 (new)": (HELD_OUT_GRID, (3, 4), BEFORE_AND_AFTER),
}


def main():
    results, text = {}, []
    listing = study.outlier_header("held-out grid")
    for name, (grid_values, seeds, rows) in SECTIONS.items():
        def list_outliers(label, shape, seed, result, grid):
            if name.startswith("held-out") and label == study.ENDING_REFERENCE_LABEL:
                listing.extend(study.outlier_rows(result, grid, seed, shape,
                                                  study.ENDING_REFERENCE_LABEL))

        results[name] = {}
        table = study.seed_table(rows, grid_values, seeds, results[name], list_outliers)
        text += [study.seed_table_caption(f"{name[0].upper()}{name[1:]}", grid_values, seeds)
                 + " unless named", "", *table, ""]
    write_json(HERE / "ending.json", results)
    text += [f"{study.ENDING_REFERENCE_LABEL} on the held-out grid: the scenarios above 1 % "
             "overshoot, beyond 20 um or hunting", "", *listing, ""]
    atomic_write_text(HERE / "ending.md", "\n".join(text))
    print("\n".join(text))


if __name__ == "__main__":
    main()

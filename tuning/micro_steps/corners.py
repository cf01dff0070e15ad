"""20-35-mm moves, and the corners of the payload range and the stroke: the approach stop and
the ending reference.

    python tuning/micro_steps/corners.py      # about 25 min on 2 cores: corners.md,
                                              # corners.json

The held-out grid's 30-mm moves and its 8-kg, +-185-mm scenarios lie outside the development
grids of study.py and light_end.py (moves of 1.5-15 and 40-120 mm, 2.1-7.25 kg, +-175 mm).
Two more development grids, still sharing no mass, position, move or noise seed with the
held-out grid: the corner grid (3.4 and 7.9 kg, +-90 / 130 / 182 mm) and the wider grid's
masses and positions (2.25-7.25 kg, -175 to +175 mm), both with moves of +-20, 25 and 35 mm,
over noise seeds 1-6. Rows: the defaults before the approach stop, `approach_stop` (a move
creeping onto a standing reference braked where a brake stops it short; README.md) at several
offsets, and `ending_speed` (the approach stop also on a reference that ends, slower than this
speed) at three speeds; then every scenario of both grids that overshoots by more than 1 %,
ends beyond 20 um or hunts with the ending reference at 10 mm/s (FINE_DEFAULTS until the
counts' speed, study.ENDING_REFERENCE: corners.md was measured then, and a rerun gives it
again).
"""

import pathlib

from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.json_file import write_json

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study

HERE = pathlib.Path(__file__).resolve().parent

MOVES = "0.02,0.025,0.035,-0.02,-0.025,-0.035"
#: label: (masses, positions, moves)
GRIDS = {"corner": ("3.4,7.9", "-0.182,-0.13,-0.09,0.09,0.13,0.182", MOVES),
         "20-35 mm": (*study.WIDE_DEVELOPMENT_GRID[:2], MOVES)}
#: grid label: {row label: settings on top of FINE_DEFAULTS (the two-valve part: the tuned
#: gains)}
BEFORE_APPROACH_STOP = {"kinematic speed 1, brake offset 65 um (the defaults before the "
                        "approach stop)": study.KINEMATIC_SPEED}
ROWS = {"corner": {**BEFORE_APPROACH_STOP, **study.APPROACH_STOP_ROWS, **study.ENDING_ROWS},
        "20-35 mm": {**BEFORE_APPROACH_STOP,
                     "approach stop 0.1 mm (the defaults before the ending reference)":
                         study.APPROACH_STOP,
                     **study.ENDING_ROWS}}


def main():
    results, text = {}, []
    listing = study.outlier_header()
    for name, grid_values in GRIDS.items():
        def list_outliers(label, shape, seed, result, grid):
            if label.endswith("(the defaults before the counts' speed)"):
                listing.extend(study.outlier_rows(result, grid, seed, shape, name))

        rows = {label: study.with_settings(study.TUNED, **settings)
                for label, settings in ROWS[name].items()}
        results[name] = {}
        text += study.seed_section(f"{name.capitalize()} development grid", rows, grid_values,
                                   study.DEVELOPMENT_SEEDS, results[name], list_outliers)
    write_json(HERE / "corners.json", results)
    text = "\n".join([*text, f"{study.ENDING_REFERENCE_LABEL}: the scenarios above 1 % "
                      "overshoot, beyond 20 um or hunting, both grids", "", *listing, ""])
    atomic_write_text(HERE / "corners.md", text)
    print(text)


if __name__ == "__main__":
    main()

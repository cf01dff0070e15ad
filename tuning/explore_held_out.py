"""The same tuning machinery for the three loops: exploration, random search, held out.

    python tuning/explore_held_out.py     # about 2 min; writes tuning/explore_held_out.md

Each loop was tuned with one configuration but for its controller (`[tune] explore = 250`
candidates within a factor e^1.2 of the thesis gains, the hard switch included, scored on one
validation grid, then 48 generations of the random search; `servopneu tune --config`
tuning/classical/explore.toml, tuning/universal/explore.toml, tuning/volume_scaled/config.toml).
This evaluates the thesis gains and each tuning on the held-out grid of `servopneu evaluate`
(540 S-curves and 540 steps, 2-8 kg, the usable stroke, 1-150 mm both ways, dwell 1.5 s,
noise seed 0) and writes the table, with what each search selected.
"""

import pathlib

from servopneu_jax.control.presets import preset_gains
from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.gains_json import read_gains_json
from servopneu_jax.io.json_file import write_json
from servopneu_jax.tune.held_out import evaluate_rows, grid_line, table

HERE = pathlib.Path(__file__).resolve().parent
TUNINGS = {"classical PI-D": HERE / "classical" / "explored.json",
           "two-valve": HERE / "universal" / "explored.json",
           "volume-scaled two-valve": HERE / "volume_scaled" / "gains.json"}
DWELL = 1.5


def main():
    rows, notes = {}, []
    for label, path in TUNINGS.items():
        kind, gains, document = read_gains_json(path)
        t = document["tuning"]
        rows[f"{label}, thesis gains"] = (kind, preset_gains(kind))
        rows[f"{label}, explored + random search"] = (kind, gains)
        notes.append(f"- {label} (`{path.relative_to(HERE)}`): selected {t['selected']}, "
                     f"validation score {t['start_score']:.1f} -> {t['best_score']:.1f}, "
                     f"{t['explore_simulations'] + t['simulations']} simulations")
    evaluation = evaluate_rows(rows, DWELL)
    text = "\n".join([grid_line(DWELL), "", table(evaluation), "", *notes, ""])
    atomic_write_text(HERE / "explore_held_out.md", text)
    write_json(HERE / "explore_held_out.json", evaluation)
    print(text)


if __name__ == "__main__":
    main()

"""A tuning study's comparison: thesis gains, gradient-tuned gains and the random-search
baseline at the same simulation budget, on the same held-out scenarios.

    python tuning/compare.py tuning/universal [--masses L --positions L --amplitudes L
                                               --shapes scurve,step]

Reads DIR/config.toml and DIR/gains.json (from `servopneu tune`), runs the random search with
the gradient run's simulation count (DIR/baseline.json), evaluates all three on a held-out
grid (default: `servopneu evaluate`'s, S-curves and steps, noise seed 0: neither the
training draws nor the validation grid) and writes DIR/results.md and DIR/evaluation.json.
"""

import argparse
import pathlib

from servopneu_jax.control.presets import preset_gains
from servopneu_jax.io.gains_json import read_gains_json, write_gains_json
from servopneu_jax.tune.config import read_config
from servopneu_jax.tune.held_out import HELD_OUT_GRID, write_results
from servopneu_jax.tune.random_search import random_search


def start_label(kind, preset):
    """The starting gains' row label: the thesis's presets, or a design beyond it."""
    if kind == "state-feedback":
        return f"LQR design ({preset})"
    return f"thesis ({preset})" if kind in ("classical", "two-valve") else f"{kind} ({preset})"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("folder")
    parser.add_argument("--masses", default=HELD_OUT_GRID[0])
    parser.add_argument("--positions", default=HELD_OUT_GRID[1])
    parser.add_argument("--amplitudes", default=HELD_OUT_GRID[2])
    parser.add_argument("--shapes", default="scurve,step")
    options = parser.parse_args()
    grid_lists = (options.masses, options.positions, options.amplitudes)
    folder = pathlib.Path(options.folder)
    config = read_config(folder / "config.toml")
    kind, tuned, document = read_gains_json(folder / "gains.json")
    t = document["tuning"]
    simulations = t["steps_done"] * config.tune.batch
    baseline_gains, report = random_search(config, simulations)
    write_gains_json(folder / "baseline.json", kind, baseline_gains, {"search": report})
    rows = {
        start_label(kind, config.tune.preset): (kind, preset_gains(kind, config.tune.preset)),
        f"random search ({report['simulations']} simulations, {report['wall_s']:.0f} s)":
            (kind, baseline_gains),
        f"gradient, Adam ({simulations} simulations, {t['wall_s_this_run']:.0f} s)":
            (kind, tuned),
    }
    print(write_results(folder, rows, config.scenarios.dwell, options.shapes.split(","),
                        grid_lists))


if __name__ == "__main__":
    main()

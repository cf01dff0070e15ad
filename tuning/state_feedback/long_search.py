"""The random search of the state-feedback study at ten times the gradient run's budget.

    python tuning/state_feedback/long_search.py      # about 8 min; writes long_search.json/.md

Same configuration (`config.toml`), objective and held-out evaluation as `tuning/compare.py`;
only the simulation budget differs (28 800 simulations, 150 generations of 1 + 7).
"""

import json
import pathlib

from servopneu_jax.cli.main import HELD_OUT_GRID
from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.gains_json import write_gains_json
from servopneu_jax.plant.params import thesis_params
from servopneu_jax.sweep import evaluate_gains
from servopneu_jax.tune.config import read_config
from servopneu_jax.tune.random_search import random_search

HERE = pathlib.Path(__file__).resolve().parent
SIMULATIONS = 28_800


def main():
    config = read_config(HERE / "config.toml")
    gains, report = random_search(config, SIMULATIONS)
    write_gains_json(HERE / "long_search.json", config.tune.controller, gains,
                     {"search": report})
    evaluation = evaluate_gains(config.tune.controller, gains, thesis_params(), *HELD_OUT_GRID,
                                ["scurve", "step"], config.scenarios.dwell, seed=0)
    lines = [f"Random search, {report['simulations']} simulations, {report['wall_s']:.0f} s; "
             "held-out grid as in results.md.", "",
             "| shape | scenarios | max e_ss mm | mean e_ss mm | max overshoot % | unstable | "
             "hunting |", "|---|---|---|---|---|---|---|"]
    for shape, s in evaluation.items():
        lines.append(f"| {shape} | {s['scenarios']} | {1e3 * s['max_ess_m']:.3f} | "
                     f"{1e3 * s['mean_ess_m']:.3f} | {s['max_overshoot_pct']:.1f} | "
                     f"{s['unstable_count']} | {s['hunting_count']} |")
    atomic_write_text(HERE / "long_search.md", "\n".join(lines) + "\n")
    atomic_write_text(HERE / "long_search_evaluation.json", json.dumps(evaluation, indent=2))
    print("\n".join(lines))


if __name__ == "__main__":
    main()

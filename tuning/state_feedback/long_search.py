"""The random search of the state-feedback study at ten times the gradient run's budget.

    python tuning/state_feedback/long_search.py      # about 8 min; writes long_search.json/.md

Same configuration (`config.toml`), objective and held-out evaluation as `tuning/compare.py`;
only the simulation budget differs (28 800 simulations, 150 generations of 1 + 7).
"""

import json
import pathlib

from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.gains_json import write_gains_json
from servopneu_jax.tune.config import read_config
from servopneu_jax.tune.held_out import evaluate_rows, grid_line, table
from servopneu_jax.tune.random_search import random_search

HERE = pathlib.Path(__file__).resolve().parent
SIMULATIONS = 28_800


def main():
    config = read_config(HERE / "config.toml")
    gains, report = random_search(config, SIMULATIONS)
    write_gains_json(HERE / "long_search.json", config.tune.controller, gains,
                     {"search": report})
    label = f"random search ({report['simulations']} simulations, {report['wall_s']:.0f} s)"
    evaluation = evaluate_rows({label: (config.tune.controller, gains)}, config.scenarios.dwell)
    text = f"{grid_line(config.scenarios.dwell)}\n\n{table(evaluation)}\n"
    atomic_write_text(HERE / "long_search.md", text)
    atomic_write_text(HERE / "long_search_evaluation.json",
                      json.dumps(evaluation[label], indent=2))
    print(text)

if __name__ == "__main__":
    main()

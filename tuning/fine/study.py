"""The fine-positioning study (issue 7): the two-valve controller's moves finished by planned
slips (`control/fine_positioning.py`), its settings searched, on the held-out grid.

    python tuning/fine/study.py [--simulations N]      # writes start.json, search.json,
                                                       # evaluation.json, results.md

start.json: the universal study's random-search two-valve gains (the best unscheduled tuning,
tuning/universal/baseline.json) with `FIRST_FINE_SETTINGS` (preset `first`; the defaults have
changed since, tuning/micro_steps/). The random search (1 + 7,
`tune/random_search.py`, best incumbent on the validation grid every 5 generations, the start
included) moves only the fine-positioning settings (config.toml's `tuned`). Rows: the
two-valve gains alone, the start, the search; `servopneu evaluate`'s held-out grid.
"""

import argparse
import pathlib

from servopneu_jax.control.extended_gains import extend_two_valve
from servopneu_jax.io.gains_json import read_gains_json, write_gains_json
from servopneu_jax.tune.config import read_config
from servopneu_jax.tune.held_out import write_results
from servopneu_jax.tune.random_search import random_search

HERE = pathlib.Path(__file__).resolve().parent
TWO_VALVE = HERE.parent / "universal" / "baseline.json"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--simulations", type=int, default=8640)
    options = parser.parse_args()
    kind, two_valve, _ = read_gains_json(TWO_VALVE)
    start = extend_two_valve("fine", two_valve, "first")
    write_gains_json(HERE / "start.json", "fine", start,
                     {"source": f"tuning/universal/baseline.json ({kind}), FIRST_FINE_SETTINGS"})
    config = read_config(HERE / "config.toml")
    searched, report = random_search(config, options.simulations, validate_every=5)
    write_gains_json(HERE / "search.json", "fine", searched, {"search": report})
    rows = {"two-valve (universal random search), no fine positioning": (kind, two_valve),
            "fine positioning, FIRST_FINE_SETTINGS": ("fine", start),
            f"fine positioning, random search ({report['simulations']} simulations, "
            f"{report['wall_s']:.0f} s, selected at generation {report['selected_generation']})":
                ("fine", searched)}
    print(write_results(HERE, rows, config.scenarios.dwell))


if __name__ == "__main__":
    main()

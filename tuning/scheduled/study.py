"""The gain-scheduling study (issue 7): does scheduling the two-valve gains over position and
payload beat the best unscheduled tuning on the held-out grid?

    python tuning/scheduled/study.py [--simulations N]     # writes start.json,
                                  # search_{position,mass,both}.json, evaluation.json, results.md
    servopneu tune --config tuning/scheduled/config.toml --out tuning/scheduled/gains.json
                                                            # the Adam run (optional; study.py
                                                            # adds its row when gains.json exists)

start.json: the universal study's random-search gains (tuning/universal/baseline.json) with
every schedule multiplier 1, i.e. the unscheduled controller. The random search (1 + 7, the
tuning machinery's baseline, `tune/random_search.py`) moves only multipliers, on the universal
study's scenarios and objective, three times: the position multipliers (10), the payload ones
(10), all 20 (config.toml's `tuned`); each keeps the best incumbent on the validation grid,
checked every 5 generations (`validate_every`; the start included). Every row is then
evaluated on `servopneu evaluate`'s held-out grid (S-curves and steps, noise seed 0).
"""

import argparse
import dataclasses
import pathlib

from servopneu_jax.control.extended_gains import extend_two_valve
from servopneu_jax.io.gains_json import read_gains_json, write_gains_json
from servopneu_jax.tune.config import read_config
from servopneu_jax.tune.held_out import write_results
from servopneu_jax.tune.random_search import random_search

HERE = pathlib.Path(__file__).resolve().parent
UNSCHEDULED = HERE.parent / "universal" / "baseline.json"
VARIANTS = {"position": ("xneg", "xpos"), "payload": ("mlight", "mheavy"),
            "both": ("xneg", "xpos", "mlight", "mheavy")}


def write_start():
    """start.json: the unscheduled random-search gains, multipliers 1."""
    kind, gains, _ = read_gains_json(UNSCHEDULED)
    write_gains_json(HERE / "start.json", "scheduled", extend_two_valve("scheduled", gains),
                     {"source": f"tuning/universal/baseline.json ({kind}), multipliers 1"})


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--simulations", type=int, default=8640)
    options = parser.parse_args()
    write_start()
    config = read_config(HERE / "config.toml")
    _, start, _ = read_gains_json(HERE / "start.json")
    rows = {"unscheduled (universal random search, multipliers 1)": ("scheduled", start)}
    for variant, knots in VARIANTS.items():
        tuned = tuple(name for name in config.tune.tuned if name.rsplit("_", 1)[1] in knots)
        variant_config = dataclasses.replace(
            config, tune=dataclasses.replace(config.tune, tuned=tuned))
        searched, report = random_search(variant_config, options.simulations, validate_every=5)
        write_gains_json(HERE / f"search_{variant}.json", "scheduled", searched,
                         {"search": report})
        rows[f"scheduled over {variant} ({len(tuned)} multipliers; random search, "
             f"{report['simulations']} simulations, {report['wall_s']:.0f} s, selected at "
             f"generation {report['selected_generation']})"] = ("scheduled", searched)
    if (HERE / "gains.json").exists():
        _, adam, document = read_gains_json(HERE / "gains.json")
        steps = document["tuning"]["steps_done"]
        rows[f"scheduled, Adam ({steps * config.tune.batch} simulations)"] = ("scheduled", adam)
    print(write_results(HERE, rows, config.scenarios.dwell))


if __name__ == "__main__":
    main()

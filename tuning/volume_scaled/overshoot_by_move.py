"""Where the volume-scaled two-valve loop overshoots: the worst overshoot per move length.

    python tuning/volume_scaled/overshoot_by_move.py > tuning/volume_scaled/overshoot_by_move.md  # 1 min

On the tuning's validation grid (config.toml: 2, 4, 6, 8 kg, -180 / -60 / +60 / +180 mm,
moves of 1, 2, 10, 20, 60, 120 mm, S-curves and steps, noise seed 1000, its dwell), for the
thesis gains and the universal tuning (gains.json): the largest overshoot over the scenarios
of each move length, in % of the move and in mm. The small moves' overshoot is one slip's travel past the
target, about the same in mm whatever the move.
"""

import pathlib

import numpy as np

from servopneu_jax.control.presets import preset_gains
from servopneu_jax.io.gains_json import read_gains_json
from servopneu_jax.scenarios import parse_values
from servopneu_jax.sweep import run_sweep
from servopneu_jax.tune.config import read_config
from servopneu_jax.tune.held_out import grid_of

HERE = pathlib.Path(__file__).resolve().parent


def main():
    config = read_config(HERE / "config.toml")
    v, dwell = config.validation, config.scenarios.dwell
    rows = {"thesis gains": preset_gains("volume-scaled"),
            "gains.json": read_gains_json(HERE / "gains.json")[1]}
    lengths = sorted({abs(a) for a in parse_values(v.amplitudes, "amplitudes")})
    print(f"validation grid: masses {v.masses}, positions {v.positions}, amplitudes "
          f"{v.amplitudes}, noise seed {v.seed}, dwell {dwell} s; volume-scaled two-valve loop\n")
    print("| gains | shape | " + " | ".join(f"{1e3 * a:g} mm" for a in lengths) + " |")
    print("|---|---|" + "---|" * len(lengths))
    for label, gains in rows.items():
        for shape in v.shapes:
            grid = grid_of(shape, dwell, (v.masses, v.positions, v.amplitudes))
            r = run_sweep(grid, "volume-scaled", gains, seed=v.seed, progress=False).rows()
            cells = []
            for a in lengths:
                worst = float(np.max(r["max_overshoot_pct"][np.abs(r["amplitude_m"]) == a]))
                cells.append(f"{worst:.1f} % ({10 * a * worst:.2f} mm)")
            print(f"| {label} | {shape} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()

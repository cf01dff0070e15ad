"""Held-out evaluation of tuned gains, as the studies under tuning/ report it.

`evaluate_rows` runs `sweep.evaluate_gains` on `servopneu evaluate`'s default held-out grid
(`HELD_OUT_GRID`: 2-8 kg, the usable stroke, 1-150 mm moves both ways; noise seed 0, which
neither the training batches nor the validation grid use) for several gain sets; `table`
writes the Markdown table of the studies' results.md files, the command activity (mean total
variation of both commands per scenario) beside the errors.
"""

import pathlib

import numpy as np

from servopneu_jax.cli.main import HELD_OUT_GRID  # (masses, positions, amplitudes) lists
from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.json_file import write_json
from servopneu_jax.plant.params import thesis_params
from servopneu_jax.scenarios import ScenarioProfile, parse_values, scenario_grid
from servopneu_jax.sweep import evaluate_gains, sweep_summary


def evaluate_rows(rows, dwell, shapes=("scurve", "step"), grid=HELD_OUT_GRID, params=None):
    """{row label: (kind, gains)} -> {row label: {shape: summary}} on the held-out grid.

    Example (on a small grid instead of the held-out one):

    >>> from servopneu_jax.control.presets import preset_gains
    >>> rows = {"thesis": ("two-valve", preset_gains("two-valve"))}
    >>> small = ("2,8", "0", "0.02")  # a grid of two scenarios
    >>> evaluation = evaluate_rows(rows, 1.0, ("scurve",), small)
    >>> evaluation["thesis"]["scurve"]["scenarios"], evaluation["thesis"]["scurve"]["unstable_count"]
    (2, 0)
    """
    params = thesis_params() if params is None else params
    return {label: evaluate_gains(kind, gains, params, *grid, list(shapes), dwell, seed=0)
            for label, (kind, gains) in rows.items()}


def table(evaluation):
    """Markdown table of `evaluate_rows`' result (lengths in mm).

    Example (a hand-made summary: 0.12 mm worst, 0.05 mm mean):

    >>> summary = {"scenarios": 540, "max_ess_m": 1.2e-4, "mean_ess_m": 5e-5,
    ...            "max_overshoot_pct": 0.8, "unstable_count": 0, "hunting_count": 0,
    ...            "mean_command_tv_V": 425.0}
    >>> table({"tuned": {"scurve": summary}}).splitlines()[-1]
    '| tuned | scurve | 540 | 0.120 | 0.050 | 0.8 | 0 | 0 | 425 |'
    """
    lines = ["| gains | shape | scenarios | max e_ss mm | mean e_ss mm | max overshoot % | "
             "unstable | hunting | mean command TV V |", "|---|---|---|---|---|---|---|---|---|"]
    for name, shapes in evaluation.items():
        for shape, s in shapes.items():
            lines.append(f"| {name} | {shape} | {s['scenarios']} | {1e3 * s['max_ess_m']:.3f} | "
                         f"{1e3 * s['mean_ess_m']:.3f} | {s['max_overshoot_pct']:.1f} | "
                         f"{s['unstable_count']} | {s['hunting_count']} | "
                         f"{s['mean_command_tv_V']:.0f} |")
    return "\n".join(lines)


def grid_line(dwell, grid=HELD_OUT_GRID, shapes=("scurve", "step")):
    """The one-line description of the held-out grid that heads a results table.

    Example:

    >>> grid_line(1.5, ("2,8", "0", "0.02"), ("scurve",))
    'held-out grid: masses 2,8, positions 0, amplitudes 0.02, shapes scurve, dwell 1.5 s, noise seed 0'
    """
    return (f"held-out grid: masses {grid[0]}, positions {grid[1]}, amplitudes {grid[2]}, "
            f"shapes {','.join(shapes)}, dwell {dwell} s, noise seed 0")


def write_results(folder, rows, dwell, shapes=("scurve", "step"), grid=HELD_OUT_GRID):
    """Evaluate `rows` (as `evaluate_rows`) and write FOLDER/evaluation.json and
    FOLDER/results.md (the grid line and `table`); returns the Markdown.

    Example:

    >>> import pathlib, tempfile
    >>> from servopneu_jax.control.presets import preset_gains
    >>> rows = {"thesis": ("two-valve", preset_gains("two-valve"))}
    >>> small = ("2,8", "0", "0.02")  # a grid of two scenarios
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> text = write_results(folder, rows, 1.0, ("scurve",), small)
    >>> sorted(p.name for p in folder.iterdir()), text.splitlines()[2].startswith("| gains")
    (['evaluation.json', 'results.md'], True)
    """
    folder = pathlib.Path(folder)
    evaluation = evaluate_rows(rows, dwell, shapes, grid)
    write_json(folder / "evaluation.json", evaluation)
    text = f"{grid_line(dwell, grid, shapes)}\n\n{table(evaluation)}\n"
    atomic_write_text(folder / "results.md", text)
    return text


def grid_of(shape, dwell, grid=HELD_OUT_GRID):
    """The `ScenarioGrid` of (masses, positions, amplitudes) lists `grid` (default the held-out
    one), moves of `shape` and `dwell` [s].

    Example (the held-out grid: 5 masses x 9 positions x 12 moves):

    >>> grid = grid_of("step", 1.5)
    >>> len(grid), grid.profile.shape, grid.profile.period
    (540, 'step', 1.5)
    """
    return scenario_grid(*(parse_values(values, name) for values, name in
                           zip(grid, ("masses", "positions", "amplitudes"))),
                         ScenarioProfile(shape=shape, period=dwell))


def distribution_summary(result):
    """`sweep_summary` of a `SweepResult` with the spread of the scenarios' max e_ss:
    `ess_percentiles_m` (50th, 90th, 99th [m]) and `within_20um` (the share at most 20 um).

    Example (two scenarios of the thesis's two-valve controller):

    >>> from servopneu_jax.sweep import run_sweep
    >>> result = run_sweep(grid_of("scurve", 1.0, ("2,8", "0", "0.02")), progress=False)
    >>> summary = distribution_summary(result)
    >>> sorted(summary["ess_percentiles_m"]), 0.0 <= summary["within_20um"] <= 1.0
    (['50', '90', '99'], True)
    """
    ess = result.columns["max_ess_m"]
    return {**sweep_summary(result),
            "ess_percentiles_m": {str(q): float(np.percentile(ess, q)) for q in (50, 90, 99)},
            "within_20um": float(np.mean(ess <= 2e-5))}

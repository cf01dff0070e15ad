"""The two-valve loop with its gains held at their mid-stroke values along the stroke.

    python tuning/volume_scaled/study.py      # about 10 min on 2 cores; writes results.md

Both loops of the two-valve controller act through a chamber pressure whose response to the
valve scales as 1/V (`control/two_valve.py`, `volume_scaling`); near the stroke ends the small
chamber makes the mid-stroke tuning 3-4 times too aggressive. This study evaluates, on the
held-out grid of `servopneu evaluate` (540 S-curves and 540 steps, 2-8 kg, the usable
stroke, 1-150 mm moves both ways, dwell 1.5 s, noise seed 0, thesis plant), the same gains
with and without the scaling: the thesis's universal gains, the random-search tuning
(`two-valve tuned`), and the fine-positioning controller (its first settings, preset `first`:
`FIRST_FINE_SETTINGS`; the defaults have changed since, tuning/micro_steps/) on top of each;
and the universal tuning of the volume-scaled loop itself (gains.json: `servopneu tune
--config tuning/volume_scaled/config.toml`, an exploration of 250 candidates and a random
search, selected on its validation grid) and its second stage (refined.json: `refine.toml`, 150
candidates within a factor e^0.4 of gains.json) and that stage again on a validation grid
twice the size (refined_wide.json: `refine_wide.toml`).
"""

import pathlib

from servopneu_jax.control.extended_gains import extend_two_valve
from servopneu_jax.control.presets import preset_gains
from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.gains_json import read_gains_json
from servopneu_jax.io.json_file import write_json
from servopneu_jax.sweep import run_sweep
from servopneu_jax.tune.held_out import distribution_summary, grid_of

HERE = pathlib.Path(__file__).resolve().parent
DWELL = 1.5
#: the fine-positioning study's start (tuning/fine/): its first settings on the tuned two-valve gains
FINE_ON_TUNED = extend_two_valve("fine", preset_gains("two-valve", "tuned"), "first")
ROWS = {  # label: (kind, gains, volume_scaling)
    "two-valve, thesis universal gains": ("two-valve", preset_gains("two-valve"), False),
    "volume-scaled, thesis universal gains": ("two-valve", preset_gains("two-valve"), True),
    "two-valve, random-search tuned gains": ("two-valve", preset_gains("two-valve", "tuned"),
                                             False),
    "volume-scaled, random-search tuned gains": ("two-valve",
                                                 preset_gains("two-valve", "tuned"), True),
    "volume-scaled, its own tuning (gains.json)": ("two-valve",
                                                   read_gains_json(HERE / "gains.json")[1], True),
    "volume-scaled, its own tuning refined (refined.json)": (
        "two-valve", read_gains_json(HERE / "refined.json")[1], True),
    "volume-scaled, refined on a larger grid (refined_wide.json)": (
        "two-valve", read_gains_json(HERE / "refined_wide.json")[1], True),
    "fine positioning, thesis universal gains": ("fine", preset_gains("fine", "first"), False),
    "fine positioning on the volume-scaled loop, thesis universal gains": (
        "fine", preset_gains("fine", "first"), True),
    "fine positioning, random-search tuned gains": ("fine", FINE_ON_TUNED, False),
    "fine positioning on the volume-scaled loop, random-search tuned gains": (
        "fine", FINE_ON_TUNED, True),
}


def evaluate(kind, gains, volume_scaling, shape):
    """Sweep summary and e_ss percentiles [m] of one row on the held-out grid."""
    return distribution_summary(run_sweep(grid_of(shape, DWELL), kind, gains, seed=0,
                                          progress=False, volume_scaling=volume_scaling))


def main():
    results, lines = {}, [
        "| controller, gains | shape | max e_ss mm | e_ss p50 / p90 / p99 mm | share <= 20 um | "
        "mean e_ss mm | max overshoot % | unstable | hunting | mean command TV V | worst |",
        "|---|---|---|---|---|---|---|---|---|---|---|"]
    for label, (kind, gains, scaling) in ROWS.items():
        for shape in ("scurve", "step"):
            s = evaluate(kind, gains, scaling, shape)
            results[f"{label} / {shape}"] = s
            p, w = s["ess_percentiles_m"], s["worst"]
            lines.append(
                f"| {label} | {shape} | {1e3 * s['max_ess_m']:.3f} | {1e3 * p['50']:.3f} / "
                f"{1e3 * p['90']:.3f} / {1e3 * p['99']:.3f} | {100 * s['within_20um']:.0f} % | "
                f"{1e3 * s['mean_ess_m']:.3f} | {s['max_overshoot_pct']:.1f} | "
                f"{s['unstable_count']} | {s['hunting_count']} | {s['mean_command_tv_V']:.0f} | "
                f"{w['mass_kg']:g} kg, {1e3 * w['x0_m']:+g} mm, {1e3 * w['amplitude_m']:+g} mm |")
            print(lines[-1], flush=True)
    write_json(HERE / "evaluation.json", results)
    text = "\n".join([
        "held-out grid: masses 2:8:5, positions -0.185:0.185:9, amplitudes "
        "+-(1, 3, 10, 30, 100, 150) mm, dwell 1.5 s, noise seed 0, thesis plant", "",
        *lines, ""])
    atomic_write_text(HERE / "results.md", text)
    print(text)


if __name__ == "__main__":
    main()

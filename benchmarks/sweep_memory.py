"""Does a summary-only sweep's memory grow with the simulated duration? (issue 9)

    python benchmarks/sweep_memory.py          # about 1 min; prints a Markdown table

Compiles the sweep's vmapped lane (`sweep.scenario_lane`: the closed loop of one scenario and
its summary, 11 numbers) for a block of 8 scenarios at three dwell periods and reads XLA's
own accounting of the compiled program (`memory_analysis()`): the temporary buffers, which
hold whatever the program keeps while it runs, and the outputs (the summaries). The rows a
sweep returns do not grow with the duration; the question is what the device holds meanwhile.
"""

import jax
import jax.numpy as jnp

import servopneu_jax  # noqa: F401  (float64)
from servopneu_jax.control.presets import preset_gains
from servopneu_jax.plant.params import thesis_params
from servopneu_jax.scenarios import ScenarioProfile
from servopneu_jax.sweep import scenario_lane

BLOCK = 8


def compiled_memory(dwell):
    """(samples per scenario, temporary bytes, output bytes) of the compiled block."""
    profile = ScenarioProfile(period=dwell)
    lane = scenario_lane("two-valve", preset_gains("two-valve"), thesis_params(), profile)
    columns = (jnp.full(BLOCK, 4.0), jnp.zeros(BLOCK), jnp.full(BLOCK, 0.01),
               jnp.arange(BLOCK, dtype=jnp.int32))
    analysis = jax.jit(jax.vmap(lane)).lower(*columns).compile().memory_analysis()
    samples = len(profile.unit()[0])
    return samples, analysis.temp_size_in_bytes, analysis.output_size_in_bytes


def main():
    print(f"| dwell s | samples per scenario | temporary MiB (block of {BLOCK}) | "
          "bytes per sample per scenario | output bytes |")
    print("|---|---|---|---|---|")
    for dwell in (2.0, 8.0, 32.0):
        samples, temporary, output = compiled_memory(dwell)
        print(f"| {dwell:g} | {samples} | {temporary / 2**20:.2f} | "
              f"{temporary / (samples * BLOCK):.0f} | {output} |")


if __name__ == "__main__":
    main()

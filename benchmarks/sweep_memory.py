"""Does a summary-only sweep's memory grow with the simulated duration? (issue 9)

    python benchmarks/sweep_memory.py          # about 2 min; prints a Markdown table

Compiles a block of 8 scenarios (two-valve controller, out-and-back move) at three dwell
periods, two ways, and reads XLA's own accounting of each compiled program
(`memory_analysis()`: the temporary buffers, which hold whatever the program keeps while it
runs, and the outputs):
- running: the sweep's lane (`sweep.scenario_lane`: `closed_loop_summary` reduces each
  sample into the move metrics inside the scan, `running_metrics.py`);
- stored: the trajectory is simulated first (`simulate_closed_loop`) and reduced afterwards
  with `metrics.window_metrics`, which is what the sweep did before.
Both return the same summaries (checked here: e_ss equal); the ratio is measured in one run.
"""

import jax
import jax.numpy as jnp
import numpy as np

import servopneu_jax  # noqa: F401  (float64)
from servopneu_jax.control.presets import build_controller, preset_gains
from servopneu_jax.metrics import window_metrics
from servopneu_jax.plant.models import FullModel
from servopneu_jax.plant.params import thesis_params
from servopneu_jax.scenarios import ScenarioProfile
from servopneu_jax.sweep import scenario_lane, simulate_scenario

BLOCK = 8
COLUMNS = (jnp.linspace(2.0, 8.0, BLOCK), jnp.zeros(BLOCK), jnp.full(BLOCK, 0.01),
           jnp.arange(BLOCK, dtype=jnp.int32))


def stored_lane(profile):
    """The per-scenario max e_ss, reduced after the scan from the stored trajectory."""
    unit, rate = (jnp.asarray(a) for a in profile.unit())
    controller, gains = build_controller("two-valve"), preset_gains("two-valve")

    def lane(mass, x0, amplitude, index):
        result = simulate_scenario(FullModel(), thesis_params(), controller, gains, mass, x0,
                                   amplitude, unit, rate, jax.random.fold_in(jax.random.key(0),
                                                                            index))
        x = result.states.x[1:]
        return jnp.max(jnp.stack([window_metrics(x, result.x_ref, result.u_A, result.u_B,
                                                 window)["ess_m"]
                                  for window in profile.windows()]))

    return lane


def compiled(lane):
    """(compiled program, temporary bytes, output bytes) of the vmapped lane on the block."""
    program = jax.jit(jax.vmap(lane)).lower(*COLUMNS).compile()
    analysis = program.memory_analysis()
    return program, analysis.temp_size_in_bytes, analysis.output_size_in_bytes


def main():
    print(f"| dwell s | samples per scenario | running: temporary MiB (block of {BLOCK}) | "
          "running: output bytes | stored: temporary MiB | stored / running |")
    print("|---|---|---|---|---|---|")
    for dwell in (2.0, 8.0, 32.0):
        profile = ScenarioProfile(period=dwell)
        running, running_temp, running_out = compiled(
            scenario_lane("two-valve", preset_gains("two-valve"), thesis_params(), profile))
        stored, stored_temp, _ = compiled(stored_lane(profile))
        np.testing.assert_array_equal(running(*COLUMNS)["max_ess_m"], stored(*COLUMNS))
        samples = len(profile.unit()[0])
        print(f"| {dwell:g} | {samples} | {running_temp / 2**20:.3f} | {running_out} | "
              f"{stored_temp / 2**20:.2f} | {stored_temp / running_temp:.0f} |")


if __name__ == "__main__":
    main()

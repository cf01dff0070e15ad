"""Where the closed loop's time goes: the same batch with one part changed at a time.

    python benchmarks/profile_closed_loop.py [--batch 256] [--duration 4]

Each row is the batch's run time (fastest of 3, compile apart) relative to the full loop
(full model, 10 substeps, noisy sensors, Kalman, two-valve controller), measured in this run.
The open-loop row simulates the plant alone with the commands held: the plant's share.
"""

import argparse
import time

import jax
import jax.numpy as jnp

from servopneu_jax.bench import bench_grid
from servopneu_jax.control.presets import build_controller, preset_gains
from servopneu_jax.plant.equilibrium import rest_state
from servopneu_jax.plant.models import get_model
from servopneu_jax.plant.params import thesis_params, with_mass
from servopneu_jax.sensors.measurement import Sensors
from servopneu_jax.sim.closed_loop import simulate_closed_loop
from servopneu_jax.sim.integrator import FixedStepIntegrator
from servopneu_jax.sim.open_loop import simulate_open_loop


def timed(function, *args):
    compiled = jax.jit(function).lower(*args).compile()
    times = []
    for _ in range(3):
        start = time.perf_counter()
        jax.block_until_ready(compiled(*args))
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--duration", type=float, default=4.0)
    options = parser.parse_args()
    grid = bench_grid(options.batch, options.duration)
    unit, rate = (jnp.asarray(a) for a in grid.profile.unit())
    masses, x0, amplitude = (jnp.asarray(a) for a in (grid.mass, grid.x0, grid.amplitude))
    params = thesis_params()

    def closed(kind="two-valve", model="full", substeps=10, ideal=False):
        controller, gains = build_controller(kind), preset_gains(kind)

        def lane(mass, start, move, index):
            result = simulate_closed_loop(
                get_model(model), with_mass(params, mass), controller, gains,
                start + move * unit, move * rate, jax.random.fold_in(jax.random.key(0), index),
                sensors=Sensors(ideal=ideal), integrator=FixedStepIntegrator(substeps=substeps))
            return result.states.x[-1]

        return lambda: jax.vmap(lane)(masses, x0, amplitude, jnp.arange(options.batch))

    def open_loop(substeps=10):
        n = len(unit)
        u_A, u_B = jnp.full(n, 4.6), jnp.full(n, 4.2)

        def lane(mass, start):
            p = with_mass(params, mass)
            state = rest_state(4.4, 4.428, p, x=start).state
            return simulate_open_loop(get_model("full"), p, state, u_A, u_B,
                                      integrator=FixedStepIntegrator(substeps=substeps)).states.x[-1]

        return lambda: jax.vmap(lane)(masses, x0)

    variants = {
        "full loop (default)": closed(),
        "ideal sensors (no noise, no filter)": closed(ideal=True),
        "classical PI-D instead of two-valve": closed("classical"),
        "reduced (polytropic) model": closed(model="reduced"),
        "5 substeps": closed(substeps=5),
        "1 substep": closed(substeps=1),
        "plant alone, open loop, 10 substeps": open_loop(),
    }
    base = None
    simulated = options.batch * options.duration
    print(f"batch {options.batch}, {options.duration:g} s per scenario, "
          f"{jax.devices()[0].device_kind}, {jnp.asarray(0.0).dtype}")
    print("| variant | run s | time / full loop | simulated s per s |")
    print("|---|---|---|---|")
    for name, function in variants.items():
        seconds = timed(function)
        base = base or seconds
        print(f"| {name} | {seconds:.3f} | {seconds / base:.2f} | {simulated / seconds:.0f} |")


if __name__ == "__main__":
    main()

"""Performance measures of the closed loop (`servopneu bench`; `benchmarks/` runs the grid).

Measured, never asserted (this machine is shared and noisy):
- `throughput`: the full model + sensors + Kalman + two-valve controller at 1 kHz, a batch of
  scenarios (the sweep's on-device path), in simulated seconds per wall-clock second; compile
  time apart (`.lower().compile()`), the run the fastest of `repeats`, `block_until_ready`;
- `conventional_throughput`: the same loop the conventional way, one scenario at a time: the
  same sensors, estimator and controller, then SciPy's stiff `solve_ivp` (Radau, rtol 1e-6)
  over each 1 ms sample with the commands held. Its right-hand side and Jacobian are the same
  equations, compiled by `jax.jit` and called from SciPy (a few us a call, faster than the
  same equations written in NumPy), so the ratio is a lower bound;
- `gradient_cost`: reverse mode of a batch-mean tracking loss with respect to every gain,
  against the forward pass: time and XLA's buffer sizes (`memory_analysis`), at two horizons
  to show how memory grows with duration under the checkpointed scan.
"""

import math
import os
import platform
import time

import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax._precision import current_precision
from servopneu_jax.control.presets import build_controller, preset_gains
from servopneu_jax.plant.models import FullModel, plant_rates
from servopneu_jax.plant.params import thesis_params, with_mass
from servopneu_jax.routes import step_route
from servopneu_jax.scenarios import ScenarioGrid, ScenarioProfile
from servopneu_jax.sensors.kalman import KalmanEstimator
from servopneu_jax.sensors.measurement import Sensors
from servopneu_jax.sim.closed_loop import (
    initial_loop_state,
    initial_rest_state,
    sample_commands,
    simulate_closed_loop,
)
from servopneu_jax.sim.reference import REFERENCE_ATOL, state_from_vector, state_vector
from servopneu_jax.sweep import run_sweep, simulate_scenario


def machine():
    """What the numbers were measured on.

    Example:

    >>> sorted(machine())
    ['cpu_count', 'device_kind', 'devices', 'dtype', 'jax', 'machine', 'platform']
    """
    device = jax.devices()[0]
    return {"platform": device.platform, "device_kind": device.device_kind,
            "devices": jax.device_count(), "cpu_count": os.cpu_count(),
            "machine": platform.machine(), "jax": jax.__version__,
            "dtype": current_precision()}


def bench_profile(duration):
    """A scenario profile of `duration` [s]: a move at 0.5 s, a return half-way.

    Example:

    >>> profile = bench_profile(10.0)
    >>> profile.lead, profile.period, profile.duration
    (0.5, 4.75, 10.0)
    """
    if not 1.9 <= duration <= 120.0:
        raise ValueError(f"the benchmark duration must lie in 1.9..120 s, got {duration:g}")
    return ScenarioProfile(period=(duration - 0.5) / 2)


def bench_grid(batch, duration):
    """`batch` scenarios spread over 2-8 kg, +-150 mm and moves of +-1..50 mm.

    Example (a deterministic low-discrepancy spread, alternating directions):

    >>> grid = bench_grid(4, 10.0)
    >>> len(grid), grid.mass.round(3).tolist(), (grid.amplitude > 0).tolist()
    (4, [2.0, 5.708, 3.416, 7.125], [True, False, True, False])
    """
    i = np.arange(batch)
    mass = 2.0 + 6.0 * ((i * 0.618034) % 1.0)
    x0 = -0.15 + 0.3 * ((i * 0.414214) % 1.0)
    amplitude = np.where(i % 2 == 0, 1.0, -1.0) * 10 ** (-3 + 1.7 * ((i * 0.732051) % 1.0))
    return ScenarioGrid(mass=mass, x0=x0, amplitude=amplitude,
                        mirrored=np.zeros(batch, dtype=bool), profile=bench_profile(duration))


def throughput(batch, duration=10.0, repeats=2):
    """Closed-loop throughput of one compiled batch over every local device."""
    grid = bench_grid(batch, duration)
    lanes = math.ceil(batch / jax.device_count())
    result = run_sweep(grid, "two-valve", lanes_per_device=lanes, progress=False,
                       repeats=repeats)
    return {"batch": batch, "duration_s": duration, "dtype": current_precision(),
            "devices": result.devices, "compile_s": result.compile_s, "run_s": result.run_s,
            "sim_seconds_per_second": batch * duration / result.run_s}


def scipy_closed_loop(params, kind, gains, x_ref, v_ref, seed=0, rtol=1e-6):
    """The closed loop with SciPy Radau per sample (the conventional implementation).

    Returns the true positions after each sample (N,), numpy.
    """
    from scipy.integrate import solve_ivp

    controller, sensors, estimator = build_controller(kind), Sensors(), KalmanEstimator()
    model = FullModel()
    state = initial_rest_state(params, controller, x_ref[0])
    filtered, estimate, control_state = initial_loop_state(sensors, estimator, controller, state)
    keys = jax.random.split(jax.random.key(seed), len(x_ref))
    x_ref_prev = np.concatenate([x_ref[:1], x_ref[:-1]])
    commands = jax.jit(lambda y, *rest: sample_commands(
        sensors, estimator, controller, gains, state_from_vector(y), *rest, 1e-3))

    def rates(y, u_A, u_B):
        return state_vector(plant_rates(model, state_from_vector(y), u_A, u_B, 0.0, params))

    rates_jit, jacobian_jit = jax.jit(rates), jax.jit(jax.jacfwd(rates))
    y = np.asarray(state_vector(state), float)
    positions = []
    for k in range(len(x_ref)):
        (u_A, u_B), (filtered, estimate, control_state), _ = commands(
            y, filtered, estimate, control_state, (x_ref[k], v_ref[k], x_ref_prev[k]), keys[k])
        u = (float(u_A), float(u_B))
        solution = solve_ivp(lambda _t, yy: np.asarray(rates_jit(yy, *u)), (0.0, 1e-3), y,
                             method="Radau", rtol=rtol, atol=REFERENCE_ATOL * 1e3,
                             jac=lambda _t, yy: np.asarray(jacobian_jit(yy, *u)))
        if solution.status < 0:
            raise RuntimeError(f"solve_ivp failed at sample {k}: {solution.message}")
        y = solution.y[:, -1]
        positions.append(y[0])
    return np.asarray(positions)


def conventional_throughput(duration=0.5, seed=0):
    """Simulated seconds per second of `scipy_closed_loop` on one scenario of the bench grid
    (4 kg, a 50 mm move at 0.1 s), and its largest position difference to the JAX loop."""
    x_ref, v_ref = step_route(0.05, duration=duration, start=0.1, shape="scurve").sample()
    params, gains = with_mass(thesis_params(), 4.0), preset_gains("two-valve")
    scipy_closed_loop(params, "two-valve", gains, x_ref[:5], v_ref[:5], seed)  # compile
    started = time.perf_counter()
    x_scipy = scipy_closed_loop(params, "two-valve", gains, x_ref, v_ref, seed)
    elapsed = time.perf_counter() - started
    controller = build_controller("two-valve")
    fast = jax.jit(lambda: simulate_closed_loop(FullModel(), params, controller, gains,
                                                jnp.asarray(x_ref), jnp.asarray(v_ref),
                                                jax.random.key(seed)))()
    difference = float(np.max(np.abs(np.asarray(fast.states.x)[1:] - x_scipy)))
    return {"duration_s": duration, "run_s": elapsed,
            "sim_seconds_per_second": duration / elapsed,
            "max_position_difference_m": difference}


def gradient_cost(batch=64, duration=10.0, repeats=1):
    """Forward and reverse-mode cost of a batch-mean tracking loss over the gains."""
    grid = bench_grid(batch, duration)
    unit, rate = (jnp.asarray(a) for a in grid.profile.unit())
    controller, params = build_controller("two-valve"), thesis_params()
    masses, x0, amplitude = (jnp.asarray(a) for a in (grid.mass, grid.x0, grid.amplitude))

    def loss(gains):
        def lane(mass, start, move, index):
            result = simulate_scenario(FullModel(), params, controller, gains, mass, start, move,
                                       unit, rate, jax.random.fold_in(jax.random.key(0), index))
            return jnp.mean((result.states.x[1:] - result.x_ref) ** 2)

        return jnp.mean(jax.vmap(lane)(masses, x0, amplitude, jnp.arange(batch)))

    gains = preset_gains("two-valve")
    measured = {}
    for name, function in (("forward", loss), ("gradient", jax.grad(loss))):
        started = time.perf_counter()
        compiled = jax.jit(function).lower(gains).compile()
        compile_s = time.perf_counter() - started
        times = []
        for _ in range(repeats):
            started = time.perf_counter()
            jax.block_until_ready(compiled(gains))
            times.append(time.perf_counter() - started)
        memory = compiled.memory_analysis()
        measured[name] = {
            "compile_s": compile_s, "run_s": min(times),
            "temp_bytes": int(memory.temp_size_in_bytes) if memory else None,
            "peak_bytes": int(memory.temp_size_in_bytes + memory.argument_size_in_bytes
                              + memory.output_size_in_bytes) if memory else None,
        }
    forward, gradient = measured["forward"], measured["gradient"]
    return {"batch": batch, "duration_s": duration, "forward": forward, "gradient": gradient,
            "time_ratio": gradient["run_s"] / forward["run_s"]}

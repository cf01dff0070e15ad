"""Identification experiments on the simulated rig: an exciting reference and the recorded trace.

`excitation_reference` makes a closed-loop reference that sweeps the friction map: minimum-
jerk moves in both directions whose durations (0.25-6 s) and amplitudes (5-150 mm) give peak
speeds from about 2 mm/s (below the Stribeck velocity, 7.7 mm/s) to about 0.8 m/s, each
followed by a short rest (stick, breakaway). `record_trace` runs the thesis's two-valve loop
along it with the realistic sensors (5 um encoder, noisy pressures through the 100 Hz
low-pass) and returns what a DAQ would have logged: t, the encoder position, the filtered
pressures and the valve commands, with the true parameters in the metadata.
"""

import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax.control.presets import build_controller, preset_gains
from servopneu_jax.plant.models import get_model
from servopneu_jax.plant.params import values_from_params
from servopneu_jax.routes import SAMPLE_TIME, ROUTE_LIMIT
from servopneu_jax.sensors.measurement import ENCODER_RESOLUTION, PRESSURE_CUTOFF_HZ, Sensors
from servopneu_jax.sim.closed_loop import simulate_closed_loop


def excitation_reference(duration=20.0, seed=0, x0=0.0, rest=0.3):
    """(x_ref [m], v_ref [m/s]) at 1 kHz: random moves (log-uniform duration 0.25-6 s and
    amplitude 5-150 mm, alternating direction, kept inside the usable stroke) each followed by
    `rest` [s]."""
    rng = np.random.default_rng(seed)
    n = int(round(duration / SAMPLE_TIME))
    x_ref, v_ref = np.full(n, x0), np.zeros(n)
    k, position, direction = int(round(rest / SAMPLE_TIME)), x0, 1.0
    while k < n:
        move = float(np.exp(rng.uniform(np.log(0.25), np.log(6.0))))
        amplitude = float(np.exp(rng.uniform(np.log(0.005), np.log(0.15))))
        target = position + direction * amplitude
        if abs(target) > ROUTE_LIMIT - 0.01:
            target = position - direction * amplitude
        samples = int(round(move / SAMPLE_TIME))
        r = np.arange(1, samples + 1) / samples
        segment = slice(k, min(k + samples, n))
        count = segment.stop - segment.start
        shape = r**3 * (10.0 - 15.0 * r + 6.0 * r * r)
        speed = 30.0 * r**2 * (1.0 - r) ** 2 / move
        x_ref[segment] = position + (target - position) * shape[:count]
        v_ref[segment] = (target - position) * speed[:count]
        x_ref[segment.stop:] = target
        k += samples + int(round(rest / SAMPLE_TIME))
        direction = -np.sign(target - position)
        position = target
    return x_ref, v_ref


def record_trace(params, x_ref, v_ref, seed=0, model="full", preset="universal"):
    """Columns (names with unit suffixes, numpy arrays) and metadata of a simulated recording."""
    controller = build_controller("two-valve")
    run = jax.jit(lambda p, xr, vr, key: simulate_closed_loop(
        get_model(model), p, controller, preset_gains("two-valve", preset), xr, vr, key,
        sensors=Sensors()))
    result = run(params, jnp.asarray(x_ref), jnp.asarray(v_ref), jax.random.key(seed))
    n = len(x_ref)
    columns = {
        "t_s": np.arange(n) * SAMPLE_TIME,
        "x_m": np.asarray(result.x_measured),
        "pA_Pa": np.asarray(result.p_A_measured),
        "pB_Pa": np.asarray(result.p_B_measured),
        "uA_V": np.asarray(result.u_A),
        "uB_V": np.asarray(result.u_B),
    }
    truth = values_from_params(params)
    metadata = {"source": "servopneu_jax simulator (identify.excitation.record_trace)",
                "model": model, "seed": seed, "encoder_resolution_m": ENCODER_RESOLUTION,
                "pressure_lowpass_hz": PRESSURE_CUTOFF_HZ, "true_mass_kg": float(params.m)}
    for name in ("alpha0", "alpha1", "v_s", "sigma0", "sigma1", "v_c", "sigma2"):
        metadata[f"true_{name}"] = truth[name]
    return columns, metadata, result

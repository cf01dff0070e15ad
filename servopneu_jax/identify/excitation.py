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
    `rest` [s].

    Example (the first move starts after the rest; the reference stays in the stroke):

    >>> x_ref, v_ref = excitation_reference(duration=2.0)
    >>> len(x_ref), float(x_ref[:300].max()), bool(abs(x_ref).max() <= ROUTE_LIMIT)
    (2000, 0.0, True)
    """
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
    """Columns (names with unit suffixes, numpy arrays), metadata and the `ClosedLoopResult`
    of a simulated recording (the thesis's two-valve controller following x_ref, v_ref).

    Example (0.5 s; the true friction goes into the metadata):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> x_ref, v_ref = excitation_reference(duration=0.5)
    >>> columns, metadata, _ = record_trace(thesis_params(), x_ref, v_ref)
    >>> list(columns), metadata["true_alpha0"]
    (['t_s', 'x_m', 'pA_Pa', 'pB_Pa', 'uA_V', 'uB_V'], 19.985)
    """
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


def force_driven_trace(values, mass, offset=0.0, duration=20.0, seed=0, resolution=1e-6,
                       force_noise=0.2, model="lugre", sample_time=SAMPLE_TIME, substeps=10):
    """Columns and metadata of a force-driven 1-DOF actuator (no pneumatics): the driving
    force is a sum of slow sines (0.1-2 Hz) whose amplitude crosses the breakaway level, the
    motion is `identify.mechanics` with friction `values` (names as in the fit JSON), the
    position is quantised to `resolution` [m] and the recorded force carries white noise of
    `force_noise` [N] r.m.s.; the true values go into the metadata.

    Example (1 s of a LuGre actuator at 4 kg):

    >>> values = {"alpha0": 20.0, "alpha1": 18.0, "v_s": 0.01, "sigma0": 3e7, "sigma1": 500.0,
    ...           "v_c": 1e-3, "sigma2": 60.0}
    >>> columns, metadata = force_driven_trace(values, 4.0, duration=1.0)
    >>> list(columns), len(columns["t_s"]), metadata["true_sigma0"]
    (['t_s', 'x_m', 'F_N'], 1000, 30000000.0)
    """
    from servopneu_jax.identify.friction_fit import friction_from_values
    from servopneu_jax.identify.mechanics import simulate_window

    rng = np.random.default_rng(seed)
    n = int(round(duration / sample_time))
    t = np.arange(n) * sample_time
    breakaway = values["alpha0"] + values.get("alpha1", 0.0)
    frequencies = np.array([0.13, 0.31, 0.77, 1.9])
    amplitudes = breakaway * np.array([1.2, 0.6, 0.4, 0.2])
    phases = rng.uniform(0, 2 * np.pi, size=4)
    force = offset + np.sum(amplitudes[:, None] * np.sin(
        2 * np.pi * frequencies[:, None] * t[None, :] + phases[:, None]), axis=0)
    friction = friction_from_values(values, model)
    x = np.asarray(simulate_window(jnp.asarray(0.0), jnp.asarray(0.0), jnp.asarray(0.0),
                                   jnp.asarray(force), friction, mass, offset, sample_time,
                                   substeps))
    columns = {"t_s": t, "x_m": resolution * np.round(x / resolution),
               "F_N": force + force_noise * rng.standard_normal(n)}
    metadata = {"source": "servopneu_jax (identify.excitation.force_driven_trace)",
                "encoder_resolution_m": resolution, "force_noise_N": force_noise,
                "true_mass_kg": mass, "true_offset_N": offset, "friction_model": model}
    metadata.update({f"true_{k}": v for k, v in values.items()})
    return columns, metadata

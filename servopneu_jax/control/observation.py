"""What a controller sees at one sample: sensor readings, estimates and the reference.

Never the true plant state: the closed loop (`sim/closed_loop.py`) builds this from the
encoder, the filtered pressure channels and the Kalman filter.
"""

import equinox as eqx
import jax.numpy as jnp


class Observation(eqx.Module):
    """**Fields (SI):** `x` encoder reading [m]; `p_A`, `p_B` filtered pressure readings
    [Pa abs]; `v_hat`, `a_hat` Kalman estimates [m/s], [m/s^2]; `x_ref`, `v_ref` the reference
    position [m] and velocity [m/s] at this sample; `x_ref_prev` the reference position one
    sample earlier [m]."""

    x: jnp.ndarray
    p_A: jnp.ndarray
    p_B: jnp.ndarray
    v_hat: jnp.ndarray
    a_hat: jnp.ndarray
    x_ref: jnp.ndarray
    v_ref: jnp.ndarray
    x_ref_prev: jnp.ndarray


def saturate(u):
    """Valve command limits, 0-10 V (Table 2.1)."""
    return jnp.clip(u, 0.0, 10.0)

"""What a controller sees at one sample: sensor readings, estimates and the reference.

Never the true plant state: the closed loop (`sim/closed_loop.py`) builds this from the
encoder, the filtered pressure channels and the Kalman filter.
"""

import equinox as eqx
import jax.numpy as jnp

from servopneu_jax.plant.params import THESIS_VALUES

#: What a controller knows of the cylinder (Tables 2.2, 2.7): areas A_A, A_B, A_h [m^2] and
#: the atmospheric pressure [Pa].
CYLINDER = (THESIS_VALUES["A_A"], THESIS_VALUES["A_B"], THESIS_VALUES["A_h"],
            THESIS_VALUES["p_atm"])
#: (A_A [m^2], A_B [m^2], stroke l [m], dead volume V_d [m^3]) of the thesis's cylinder: the
#: chamber volumes V_A = V_d + A_A (l/2 + x), V_B = V_d + A_B (l/2 - x) a controller knows
CHAMBER_GEOMETRY = (THESIS_VALUES["A_A"], THESIS_VALUES["A_B"], THESIS_VALUES["l"],
                    THESIS_VALUES["V_d"])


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


def measured_pneumatic_force(p_A, p_B, cylinder=CYLINDER):
    """p_A A_A - p_B A_B - p_atm A_h [N] from pressure readings [Pa abs] (eq 2.5; the plant's
    own `plant.models.pneumatic_force`, with the areas a controller knows)."""
    A_A, A_B, A_h, p_atm = cylinder
    return p_A * A_A - p_B * A_B - p_atm * A_h

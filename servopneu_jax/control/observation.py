"""What a controller sees at one sample: sensor readings, estimates and the reference.

Never the true plant state: the closed loop (`sim/closed_loop.py`) builds this from the
encoder, the filtered pressure channels and the Kalman filter.
"""

from typing import NamedTuple

import equinox as eqx
import jax.numpy as jnp

from servopneu_jax.plant.params import THESIS_VALUES

#: What a controller knows of the cylinder (Tables 2.2, 2.7): areas A_A, A_B, A_h [m^2] and
#: the atmospheric pressure [Pa].
CYLINDER = (THESIS_VALUES["A_A"], THESIS_VALUES["A_B"], THESIS_VALUES["A_h"],
            THESIS_VALUES["p_atm"])
class ChamberGeometry(NamedTuple):
    """What a controller knows of the chambers (Table 2.2, section 2.1): areas `A_A`, `A_B`
    [m^2], stroke `l` [m], dead volume `V_d` [m^3]; `plant.geometry.chamber_volumes` takes
    it as it takes the plant's `Geometry`.

    Example (the thesis geometry, `CHAMBER_GEOMETRY`: the chambers at mid-stroke, in cm^3):

    >>> from servopneu_jax.plant.geometry import chamber_volumes
    >>> [round(1e6 * float(v), 1) for v in chamber_volumes(0.0, CHAMBER_GEOMETRY)]
    [212.4, 189.7]
    """

    A_A: float
    A_B: float
    l: float
    V_d: float


#: the thesis's cylinder
CHAMBER_GEOMETRY = ChamberGeometry(THESIS_VALUES["A_A"], THESIS_VALUES["A_B"],
                                   THESIS_VALUES["l"], THESIS_VALUES["V_d"])


class Observation(eqx.Module):
    """**Fields (SI):** `x` encoder reading [m]; `p_A`, `p_B` filtered pressure readings
    [Pa abs]; `v_hat`, `a_hat` Kalman estimates [m/s], [m/s^2]; `x_ref`, `v_ref` the reference
    position [m] and velocity [m/s] at this sample; `x_ref_prev` the reference position one
    sample earlier [m].

    Example (at rest 10 mm short of a standing reference, both chambers at 3 bar):

    >>> obs = Observation(x=0.0, p_A=3e5, p_B=3e5, v_hat=0.0, a_hat=0.0, x_ref=0.01,
    ...                   v_ref=0.0, x_ref_prev=0.01)
    >>> obs.x_ref - obs.x
    0.01
    """

    x: jnp.ndarray
    p_A: jnp.ndarray
    p_B: jnp.ndarray
    v_hat: jnp.ndarray
    a_hat: jnp.ndarray
    x_ref: jnp.ndarray
    v_ref: jnp.ndarray
    x_ref_prev: jnp.ndarray


def saturate(u):
    """Valve command limits, 0-10 V (Table 2.1).

    Example:

    >>> [float(u) for u in saturate(jnp.array([-1.0, 4.4, 12.0]))]
    [0.0, 4.4, 10.0]
    """
    return jnp.clip(u, 0.0, 10.0)


def measured_pneumatic_force(p_A, p_B, cylinder=CYLINDER):
    """p_A A_A - p_B A_B - p_atm A_h [N] from pressure readings [Pa abs] (eq 2.5; the plant's
    own `plant.models.pneumatic_force`, with the areas a controller knows).

    Example (both chambers at 3 bar: the larger piston face wins by 22.6 N; the forward
    equilibrium pressures of Table 2.4, 2.8 and 3.36 bar, pull back):

    >>> round(float(measured_pneumatic_force(3e5, 3e5)), 2)
    22.62
    >>> round(float(measured_pneumatic_force(2.8e5, 3.36e5)), 2)
    -18.35
    """
    A_A, A_B, A_h, p_atm = cylinder
    return p_A * A_A - p_B * A_B - p_atm * A_h

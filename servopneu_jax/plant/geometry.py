"""Cylinder geometry: chamber volumes, their rates and heat-transfer areas (thesis 2.1, 2.70-2.71).

Position convention (thesis 2.6.2): x = 0 at mid-stroke, x in [-l/2, l/2], positive x extends
the rod (chamber A grows). V_A = V_d + A_A (l/2 + x), V_B = V_d + A_B (l/2 - x), so
dV_A/dt = A_A v and dV_B/dt = -A_B v (the physical sign; thesis eqs 2.31/2.51 disagree, see
FACTS.md errata).
"""

import jax.numpy as jnp


def chamber_volumes(x, geometry):
    """Chamber volumes (V_A, V_B) in m^3 at piston position x [m] (eqs 2.70-2.71 for any x).

    Example (mid-stroke, and 5 mm from the A-side end: chamber A is mostly dead volume):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> [round(1e6 * float(v), 1) for v in chamber_volumes(0.0, thesis_params().geometry)]
    [212.4, 189.7]
    >>> [round(1e6 * float(v), 1) for v in chamber_volumes(-0.195, thesis_params().geometry)]
    [55.5, 324.5]
    """
    half = 0.5 * geometry.l
    return (
        geometry.V_d + geometry.A_A * (half + x),
        geometry.V_d + geometry.A_B * (half - x),
    )


def chamber_volume_rates(v, geometry):
    """Volume rates (dV_A/dt, dV_B/dt) in m^3/s for piston velocity v [m/s].

    Example (extending at 0.1 m/s: A grows by A_A v, B shrinks by A_B v; in cm^3/s):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> [round(1e6 * float(r), 1) for r in chamber_volume_rates(0.1, thesis_params().geometry)]
    [80.4, -69.1]
    """
    return geometry.A_A * v, -geometry.A_B * v


def heat_transfer_areas(x, geometry):
    """Heat-transfer areas (A_qA, A_qB) in m^2 of eq 2.13: the wetted wall of each chamber.

    The thesis leaves A_q(x) open. Our choice (documented in docs and FACTS.md's open list):
    chamber A is the bore barrel of length (l/2 + x) plus the piston face and the end cap,
    A_qA = pi D_p (l/2 + x) + 2 A_A; chamber B is the annulus between bore and rod,
    A_qB = pi (D_p + D_h) (l/2 - x) + 2 A_B. The dead volume (ports, tubing) adds no area.
    D_p and D_h follow from the areas: D = sqrt(4 A / pi).

    Example (mid-stroke, in cm^2):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> [round(1e4 * float(a), 1) for a in heat_transfer_areas(0.0, thesis_params().geometry)]
    [217.1, 290.3]
    """
    half = 0.5 * geometry.l
    bore_perimeter = jnp.sqrt(4.0 * jnp.pi * geometry.A_A)
    rod_perimeter = jnp.sqrt(4.0 * jnp.pi * geometry.A_h)
    area_A = bore_perimeter * (half + x) + 2.0 * geometry.A_A
    area_B = (bore_perimeter + rod_perimeter) * (half - x) + 2.0 * geometry.A_B
    return area_A, area_B


def clamp_to_stroke(x, v, geometry):
    """Hard, perfectly inelastic end stops: keep x in [-l/2, l/2] and stop motion into a stop.

    Returns (x, v). At a stop the velocity component pointing out of the stroke is set to zero,
    so a piston pushed against a stop rests there and leaves it as soon as the net force
    points back into the stroke.

    Example (the 400-mm stroke ends at +-0.2 m; moving out of it stops, back into it does not):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> geometry = thesis_params().geometry
    >>> [float(a) for a in clamp_to_stroke(0.25, 0.3, geometry)]
    [0.2, 0.0]
    >>> [float(a) for a in clamp_to_stroke(0.25, -0.3, geometry)]
    [0.2, -0.3]
    """
    half = 0.5 * geometry.l
    above = x >= half
    below = x <= -half
    x = jnp.clip(x, -half, half)
    v = jnp.where(above, jnp.minimum(v, 0.0), jnp.where(below, jnp.maximum(v, 0.0), v))
    return x, v

"""The one-degree-of-freedom mechanics that friction identification fits (thesis eq 2.5).

    m dv/dt = F(t) - F_friction(v, z) - offset,     dx/dt = v,     dz/dt of eq 2.7 (LuGre)

with the driving force F(t) [N] known from the trace (measured pressures through the plant
geometry, or an `F_N` column) and linear between its samples. No chambers, no end stops: the
identification model is the mechanics alone, so it serves any actuator whose driving force is
known, and a trace that touches an end stop is refused upstream.

The stepping is the plant integrator's (`servopneu_jax.sim.integrator`): velocity Verlet with
the shared `velocity_kick` (Karnopp's stick rule for the static models) and the exact
exponential bristle update, `substeps` steps per sample. The same numerics, so a fit to
simulator traces is not biased by a second discretisation.
"""

import jax
import jax.numpy as jnp

from servopneu_jax.plant.friction import exact_bristle_update
from servopneu_jax.sim.integrator import velocity_kick


def mechanics_step(x, v, z, F_start, F_end, h, friction, m, offset):
    """(x, v, z) after one step of h [s]; the driving force goes linearly F_start -> F_end [N].

    Example (100 N on 4 kg for 0.1 ms from rest: the LuGre bristles take up the first
    0.12 um):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> friction = thesis_params().friction
    >>> x, v, z = mechanics_step(0.0, 0.0, 0.0, 100.0, 100.0, 1e-4, friction, 4.0, 0.0)
    >>> round(float(x) * 1e6, 3), round(float(v) * 1e3, 3), round(float(z) * 1e6, 3)
    (0.125, 2.449, 0.118)
    """
    v_half = velocity_kick(v, v, z, F_start - offset, 0.5 * h, friction, m)
    x1 = x + h * v_half
    if friction.model == "lugre":
        z1 = exact_bristle_update(z, v_half, h, friction)
    else:
        z1 = z
    v_pred = 2.0 * v_half - v
    v1 = velocity_kick(v_half, v_pred, z1, F_end - offset, 0.5 * h, friction, m)
    return x1, v1, z1


def simulate_window(x0, v0, z0, force, friction, m, offset, sample_time, substeps):
    """Positions [m] at the samples of one shooting window.

    **Arguments:** the initial state `x0` [m], `v0` [m/s], `z0` [m]; `force` [N], shape
    (n + 1,), the driving force at the window's n + 1 samples; `friction` (`Friction`), `m`
    [kg], `offset` [N]; `sample_time` [s]; `substeps` per sample.

    **Returns:** x, shape (n + 1,), x[0] = x0.

    Example (10 ms from rest under 10 N, below the 38.5 N breakaway: pre-sliding only, about
    1 um; under 100 N the piston slides, about 1 mm):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> friction = thesis_params().friction
    >>> [round(float(simulate_window(0.0, 0.0, 0.0, jnp.full(11, F), friction, 4.0, 0.0,
    ...                              1e-3, 10)[-1]) * 1e6, 1) for F in (10.0, 100.0)]
    [1.3, 943.8]
    """
    h = sample_time / substeps
    fractions = jnp.arange(substeps + 1) / substeps

    def sample(carry, ends):
        F_a, F_b = ends
        ramp = F_a + (F_b - F_a) * fractions

        def substep(i, state):
            return mechanics_step(*state, ramp[i], ramp[i + 1], h, friction, m, offset)

        carry = jax.lax.fori_loop(0, substeps, substep, carry)
        return carry, carry[0]

    _, x = jax.lax.scan(sample, (x0, v0, z0), (force[:-1], force[1:]))
    return jnp.concatenate([jnp.reshape(x0, (1,)), x])

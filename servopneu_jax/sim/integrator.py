"""The fast fixed-step integrator: one 1 ms control sample with the valve commands held.

Each sample is split into `substeps` steps of h = sample_time / substeps. One step is a
second-order splitting (velocity Verlet for the mechanics, Heun for the chambers):
1. half kick: v_half = v + h/2 a(x, v, z, p);
2. drift: x1 = x + h v_half, then the hard end stops; the bristle deflection z takes the exact
   exponential update of eq 2.7 over h with v_half frozen;
3. chambers: Heun's method (explicit trapezoid) on the model's pressure and temperature rates;
4. half kick: v1 = v_half + h/2 a(x1, v_pred, z1, p1), v_pred = v_half + h/2 a(x, v, z, p).
The stuck bristle mode (320-650 Hz, almost undamped, NUMERICS.md) is then a symplectic pair
(v, z), stable for h omega < 2, and the sliding relaxation (~1e5 1/s) is integrated exactly,
so nothing is smoothed away. First-order symplectic Euler, as measured in NUMERICS.md, was
not enough here: through a 1 m/s move its error is one substep's travel (~110 um at 10
substeps); this scheme converges at second order (see `benchmarks/integrator_accuracy.py`).
The static friction models (Stribeck, Coulomb-viscous) use Karnopp's stick rule in each half
kick: a velocity that would change sign stops, and a resting piston breaks away only when
the driving force exceeds the breakaway level.
"""

import equinox as eqx
import jax
import jax.numpy as jnp

from servopneu_jax.plant.friction import (
    breakaway_force,
    exact_bristle_update,
    friction_force,
    static_friction_force,
)
from servopneu_jax.plant.geometry import clamp_to_stroke
from servopneu_jax.plant.models import PlantState, pneumatic_force


def _karnopp_velocity(v, driving_force, h, friction, m):
    """Velocity after one step for a static friction model, with Karnopp's stick rule."""
    sliding = v + h * (driving_force - static_friction_force(v, friction, friction.model)) / m
    limit = breakaway_force(friction, friction.model)
    excess = jnp.abs(driving_force) - limit
    from_rest = jnp.where(excess > 0.0, h * jnp.sign(driving_force) * excess / m, 0.0)
    crossed = v * sliding < 0.0
    return jnp.where(v == 0.0, from_rest, jnp.where(crossed, 0.0, sliding))


def velocity_kick(v, v_eval, z, driving_force, tau, friction, m):
    """Velocity [m/s] after a kick of tau [s]: m dv/dt = driving_force [N] - friction.

    LuGre and viscous friction are evaluated at (v_eval, z); the static models apply
    Karnopp's stick rule to the kicked velocity v. Shared by the plant integrator and the
    identification's mechanics (`servopneu_jax.identify.mechanics`).

    Example (100 N on 4 kg for 1 ms, LuGre bristles undeflected: 100 / 4 x 1e-3 m/s):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> float(velocity_kick(0.0, 0.0, 0.0, 100.0, 1e-3, params.friction, params.m))
    0.025
    """
    if friction.model in ("lugre", "viscous"):
        return v + tau * (driving_force - friction_force(v_eval, z, friction)) / m
    return _karnopp_velocity(v, driving_force, tau, friction, m)


class FixedStepIntegrator(eqx.Module):
    """Advance the plant one control sample with the commands held (zero-order hold).

    **Arguments:** `substeps` steps per sample (10 by default: see `benchmarks/` for the
    error-versus-cost curve); `sample_time` [s], 1 ms (the thesis's 1 kHz).

    Example (one sample at the rest state's commands: the piston stays put):

    >>> from servopneu_jax.plant.equilibrium import rest_state
    >>> from servopneu_jax.plant.models import FullModel
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> rest = rest_state(4.4, 4.428, params).state
    >>> moved = FixedStepIntegrator().step(FullModel(), rest, 4.4, 4.428, 0.0, params)
    >>> abs(float(moved.x)) < 1e-12, abs(float(moved.v)) < 1e-12
    (True, True)
    """

    substeps: int = eqx.field(static=True, default=10)
    sample_time: float = eqx.field(static=True, default=1e-3)

    def _kick(self, state, v, tau, F_ext, params):
        """Velocity v [m/s] after a kick of tau [s] with the forces evaluated at `state`."""
        driving_force = pneumatic_force(state.p_A, state.p_B, params) - F_ext
        return velocity_kick(v, state.v, state.z, driving_force, tau, params.friction, params.m)

    def substep(self, model, state, u_A, u_B, F_ext, params):
        """One step of h = sample_time / substeps (see the module docstring).

        Example (valve A opened to 8 V: chamber A gains 547 Pa in 0.1 ms):

        >>> from servopneu_jax.plant.equilibrium import rest_state
        >>> from servopneu_jax.plant.models import FullModel
        >>> from servopneu_jax.plant.params import thesis_params
        >>> params = thesis_params()
        >>> rest = rest_state(4.4, 4.428, params).state
        >>> after = FixedStepIntegrator().substep(FullModel(), rest, 8.0, 2.0, 0.0, params)
        >>> round(float(after.p_A - rest.p_A))
        547
        """
        h = self.sample_time / self.substeps
        geometry = params.geometry
        rates = model.chamber_rates(state, u_A, u_B, params)
        v_half = self._kick(state, state.v, 0.5 * h, F_ext, params)
        x, v_half = clamp_to_stroke(state.x + h * v_half, v_half, geometry)
        if params.friction.model == "lugre":
            z = exact_bristle_update(state.z, v_half, h, params.friction)
        else:
            z = state.z
        _, v_pred = clamp_to_stroke(x, 2.0 * v_half - state.v, geometry)
        chambers = (state.p_A, state.p_B, state.T_A, state.T_B)
        predicted = [c + h * r for c, r in zip(chambers, rates)]
        moved = PlantState(x=x, v=v_pred, p_A=predicted[0], p_B=predicted[1],
                           T_A=predicted[2], T_B=predicted[3], z=z)
        rates_end = model.chamber_rates(moved, u_A, u_B, params)
        p_A, p_B, T_A, T_B = [c + 0.5 * h * (r0 + r1)
                              for c, r0, r1 in zip(chambers, rates, rates_end)]
        end = PlantState(x=x, v=v_pred, p_A=p_A, p_B=p_B, T_A=T_A, T_B=T_B, z=z)
        v = self._kick(end, v_half, 0.5 * h, F_ext, params)
        x, v = clamp_to_stroke(x, v, geometry)
        return PlantState(x=x, v=v, p_A=p_A, p_B=p_B, T_A=T_A, T_B=T_B, z=z)

    def step(self, model, state, u_A, u_B, F_ext, params):
        """The state one sample later, commands u_A, u_B [V] and external force F_ext [N] held.

        Example (8 V / 2 V for 1 ms: the piston has broken away and moves forward):

        >>> from servopneu_jax.plant.equilibrium import rest_state
        >>> from servopneu_jax.plant.models import FullModel
        >>> from servopneu_jax.plant.params import thesis_params
        >>> params = thesis_params()
        >>> rest = rest_state(4.4, 4.428, params).state
        >>> moved = FixedStepIntegrator().step(FullModel(), rest, 8.0, 2.0, 0.0, params)
        >>> float(moved.x) > 0, round(float(moved.v) * 1e3, 2)
        (True, 0.47)
        """

        def body(_, current):
            return self.substep(model, current, u_A, u_B, F_ext, params)

        return jax.lax.fori_loop(0, self.substeps, body, state)

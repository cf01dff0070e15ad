"""Reference-grade integration of the same right-hand side, for accuracy checks.

- `scipy_reference`: SciPy's Radau (implicit, order 5) on `plant_rates`, sample by sample
  with the commands held, tolerances down to rtol 1e-10. End stops are handled exactly as
  events: the piston hits a stop (x = +-l/2), loses its velocity (perfectly inelastic, like
  `clamp_to_stroke`) and rests there, with dx/dt = dv/dt = 0, until the free acceleration
  points back into the stroke. Needs SciPy (the `test` extra).
- `diffrax_reference`: diffrax Kvaerno5 with an adaptive PID step controller, one solve per
  sample inside a `lax.scan`. Reference-grade inside the stroke; it applies the end stops
  only at sample boundaries, so use the SciPy path for runs with end-stop contacts.
Both are 10^3-10^5 times slower than `FixedStepIntegrator`; they are the yardstick, not the
workhorse (NUMERICS.md).
"""

import diffrax
import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax.plant.geometry import clamp_to_stroke
from servopneu_jax.plant.models import STATE_FIELDS, PlantState, plant_rates

#: absolute tolerances per state (x, v, p_A, p_B, T_A, T_B, z) in SI units
REFERENCE_ATOL = np.array([1e-10, 1e-9, 1e-3, 1e-3, 1e-7, 1e-7, 1e-14])


def state_vector(state):
    """The state as a vector in STATE_FIELDS order (x, v, p_A, p_B, T_A, T_B, z).

    Example (a round trip with `state_from_vector`):

    >>> from servopneu_jax.plant.equilibrium import rest_state
    >>> from servopneu_jax.plant.models import FullModel
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> rest = rest_state(4.4, 4.428, params).state
    >>> y = state_vector(rest)
    >>> y.shape, float(state_from_vector(y).p_A) == float(rest.p_A)
    ((7,), True)
    """
    return jnp.stack([getattr(state, name) for name in STATE_FIELDS])


def state_from_vector(y):
    """The `PlantState` of a vector in STATE_FIELDS order.

    Example:

    >>> float(state_from_vector(jnp.arange(7.0)).T_A)
    4.0
    """
    return PlantState(**{name: y[i] for i, name in enumerate(STATE_FIELDS)})


def scipy_reference(model, params, initial_state, u_A, u_B, F_ext=None, *, rtol=1e-10,
                    sample_time=1e-3):
    """Integrate with SciPy Radau; returns a `PlantState` of numpy arrays, shape (N + 1,).

    Example: 20 ms with valve A at 8 V and B at 2 V from rest; the fixed-step integrator
    (`simulate_open_loop`, 10 substeps) ends within 1 um of it:

    >>> from servopneu_jax.plant.equilibrium import rest_state
    >>> from servopneu_jax.plant.models import FullModel
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> rest = rest_state(4.4, 4.428, params).state
    >>> from servopneu_jax.sim.open_loop import simulate_open_loop
    >>> u_A, u_B = jnp.full(20, 8.0), jnp.full(20, 2.0)
    >>> reference = scipy_reference(FullModel(), params, rest, u_A, u_B)
    >>> fixed = simulate_open_loop(FullModel(), params, rest, u_A, u_B).states
    >>> reference.x.shape, round(float(reference.x[-1]) * 1e3, 3)
    ((21,), 1.249)
    >>> abs(float(fixed.x[-1]) - float(reference.x[-1])) < 1e-6
    True
    """
    from scipy.integrate import solve_ivp

    u_A, u_B = np.asarray(u_A, float), np.asarray(u_B, float)
    F_ext = np.zeros_like(u_A) if F_ext is None else np.asarray(F_ext, float)
    half = 0.5 * float(params.geometry.l)

    def free_rates(y, uA, uB, F):
        return state_vector(plant_rates(model, state_from_vector(y), uA, uB, F, params))

    def contact_rates(y, uA, uB, F):
        return free_rates(y, uA, uB, F).at[0].set(0.0).at[1].set(0.0).at[6].set(0.0)

    compiled = {
        False: (jax.jit(free_rates), jax.jit(jax.jacfwd(free_rates))),
        True: (jax.jit(contact_rates), jax.jit(jax.jacfwd(contact_rates))),
    }
    free_acceleration = jax.jit(lambda y, uA, uB, F: free_rates(y, uA, uB, F)[1])

    y = np.asarray(state_vector(initial_state), float)
    contact = 0  # +1 at the upper stop, -1 at the lower stop
    history = [y.copy()]
    for k in range(len(u_A)):
        command = (u_A[k], u_B[k], F_ext[k])
        t, t_end = 0.0, sample_time
        while t < t_end * (1 - 1e-12):
            rates, jacobian = compiled[contact != 0]
            if contact == 0:
                upper = lambda _t, yy: yy[0] - half  # noqa: E731
                lower = lambda _t, yy: yy[0] + half  # noqa: E731
                upper.terminal, upper.direction = True, 1.0
                lower.terminal, lower.direction = True, -1.0
                events = [upper, lower]
            else:
                side = contact
                release = lambda _t, yy: side * float(free_acceleration(yy, *command))  # noqa: E731
                release.terminal, release.direction = True, -1.0
                events = [release]
            solution = solve_ivp(
                lambda _t, yy: np.asarray(rates(yy, *command)), (t, t_end), y, method="Radau",
                rtol=rtol, atol=REFERENCE_ATOL, jac=lambda _t, yy: np.asarray(jacobian(yy, *command)),
                events=events,
            )
            if solution.status < 0:
                raise RuntimeError(f"SciPy reference failed at sample {k}: {solution.message}")
            y, t = solution.y[:, -1].copy(), float(solution.t[-1])
            if solution.status == 1:  # an event ended the segment
                if contact == 0:
                    side = 1 if solution.t_events[0].size else -1
                    y[0], y[1] = side * half, 0.0
                    pushes_out = side * float(free_acceleration(y, *command)) > 0.0
                    contact = side if pushes_out else 0
                else:
                    contact = 0
        history.append(y.copy())
    stacked = np.stack(history)
    return PlantState(**{name: stacked[:, i] for i, name in enumerate(STATE_FIELDS)})


def diffrax_reference(model, params, initial_state, u_A, u_B, F_ext=None, *, rtol=1e-8,
                      atol_scale=1.0, sample_time=1e-3, max_steps=100_000):
    """Integrate with diffrax Kvaerno5 (adaptive); returns a `PlantState` of shape (N + 1,).

    End stops are applied only at sample boundaries (see module docstring).

    Example (the 20 ms of `scipy_reference`'s example: the two references agree to 1e-10 m):

    >>> from servopneu_jax.plant.equilibrium import rest_state
    >>> from servopneu_jax.plant.models import FullModel
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> rest = rest_state(4.4, 4.428, params).state
    >>> u_A, u_B = jnp.full(20, 8.0), jnp.full(20, 2.0)
    >>> adaptive = diffrax_reference(FullModel(), params, rest, u_A, u_B)
    >>> reference = scipy_reference(FullModel(), params, rest, u_A, u_B)
    >>> abs(float(adaptive.x[-1]) - float(reference.x[-1])) < 1e-10
    True
    """
    if F_ext is None:
        F_ext = jnp.zeros_like(u_A)
    term = diffrax.ODETerm(
        lambda t, y, args: state_vector(plant_rates(model, state_from_vector(y), *args, params))
    )
    solver = diffrax.Kvaerno5()
    controller = diffrax.PIDController(rtol=rtol, atol=jnp.asarray(REFERENCE_ATOL) * atol_scale)

    def body(y, command):
        solution = diffrax.diffeqsolve(
            term, solver, 0.0, sample_time, sample_time / 10, y, args=command,
            stepsize_controller=controller, max_steps=max_steps,
        )
        state = state_from_vector(solution.ys[-1])
        x, v = clamp_to_stroke(state.x, state.v, params.geometry)
        y = state_vector(PlantState(x=x, v=v, p_A=state.p_A, p_B=state.p_B, T_A=state.T_A,
                                  T_B=state.T_B, z=state.z))
        return y, y

    y0 = state_vector(initial_state)
    _, ys = jax.lax.scan(body, y0, (u_A, u_B, F_ext))
    ys = jnp.concatenate([y0[None], ys])
    return state_from_vector(ys.T)

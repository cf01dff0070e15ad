"""Rest states, the commands that give target pressures, and the thesis's linearisation (2.6).

At rest (v = 0, fixed volume, T = T_amb) each chamber's pressure is set by its own valve
alone: the supply flow through R1 equals the exhaust flow through R2. `rest_pressure` solves
that balance; the friction holds the piston if the net pneumatic force is within the LuGre
breakaway force alpha0 + alpha1 (the bristles then carry it: z = F / sigma0).
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax.plant.params import with_friction_model
from servopneu_jax.plant.models import PlantState, ReducedModel, plant_rates, pneumatic_force
from servopneu_jax.plant.valve import restriction_conductance, valve_mass_flows

_BISECTION_STEPS = 80


def _bisect_increasing(function, lower, upper):
    """Root of an increasing scalar function on [lower, upper] by bisection (no gradient)."""

    def body(_, bounds):
        lo, hi = bounds
        mid = 0.5 * (lo + hi)
        positive = function(mid) > 0.0
        return jnp.where(positive, lo, mid), jnp.where(positive, mid, hi)

    lo, hi = jax.lax.fori_loop(0, _BISECTION_STEPS, body, (lower, upper))
    return 0.5 * (lo + hi)


def solve_increasing(function, lower, upper):
    """Root of an increasing scalar function on [lower, upper], differentiable.

    Bisection (outside the gradient), then one Newton step whose value change is ~0 but which
    carries the implicit-function gradient -f_theta / f_x with respect to anything `function`
    closes over.

    Example (sqrt(c) as the root of x^2 - c, and its gradient 1 / (2 sqrt(c))):

    >>> root = lambda c: solve_increasing(lambda x: x**2 - c, 0.0, 2.0)
    >>> round(float(root(2.0)), 12), round(float(jax.grad(root)(2.0)), 12)
    (1.414213562373, 0.353553390593)
    """
    guess = jax.lax.stop_gradient(_bisect_increasing(function, lower, upper))
    value, slope = jax.jvp(function, (guess,), (jnp.ones_like(guess),))
    return guess - value / jax.lax.stop_gradient(slope) + jax.lax.stop_gradient(value / slope)


def chamber_net_flow(u, p, T, params):
    """Net mass flow into a chamber [kg/s] through its valve at command u [V], pressure p, temperature T.

    Example (at 4.4 V the chamber fills at 2 bar and empties at 3.5 bar: its rest pressure
    lies between, 2.75 bar):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> [float(chamber_net_flow(4.4, p, 293.15, params)) > 0 for p in (2e5, 3.5e5)]
    [True, False]
    """
    m1, m2 = valve_mass_flows(u, p, T, params.valve, params.air)
    return m1 - m2


def rest_pressure(u, params, T=None):
    """Chamber pressure [Pa] at which the valve's net flow vanishes, command u [V] held.

    Solved on [p_atm, p_s] by `solve_increasing` (the net flow falls monotonically with p), so
    the result carries the implicit-function gradient with respect to u and params.

    Example (the forward equilibrium commands of Table 2.4, 4.4 V on valve A and 4.428 V on
    valve B; with the fitted characteristic the pressures are 2.75 and 3.01 bar, where the
    thesis prints 2.8 and 3.36 bar):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> [round(float(rest_pressure(u, params)) / 1e5, 2) for u in (4.4, 4.428)]
    [2.75, 3.01]
    """
    air = params.air
    T = air.T_amb if T is None else T
    return solve_increasing(lambda p: -chamber_net_flow(u, p, T, params),
                            air.p_atm * (1 + 1e-9), air.p_s * (1 - 1e-9))


def command_for_pressure(p_target, params):
    """Valve command [V] whose rest pressure is p_target [Pa] (solved on 0..10 V).

    Example (the command that holds a chamber at 3 bar):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> round(float(command_for_pressure(3e5, params)), 3)
    4.426
    """
    return solve_increasing(
        lambda u: rest_pressure(u, params) - p_target, jnp.asarray(0.0), jnp.asarray(10.0)
    )


class RestState(eqx.Module):
    """A rest state: the plant state, the net pneumatic force [N] and whether friction holds it.

    Example (Table 2.4's commands leave 1.9 N for the bristles; 8 V / 2 V push 482 N, far
    beyond the 38.5 N breakaway):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> [(round(float(r.net_force), 1), bool(r.holds))
    ...  for r in (rest_state(4.4, 4.428, params), rest_state(8.0, 2.0, params))]
    [(1.9, True), (482.2, False)]
    """

    state: PlantState
    net_force: jnp.ndarray
    holds: jnp.ndarray


def rest_state(u_A, u_B, params, x=0.0, F_ext=0.0):
    """Rest state of the plant with commands u_A, u_B [V] held at position x [m].

    Temperatures are T_amb, v = 0 and the bristle deflection z = (F_pneumatic - F_ext) / sigma0
    carries the net force; `holds` is False when that force exceeds alpha0 + alpha1, i.e. no
    rest state exists and the piston would move.

    Example (Table 2.4's forward equilibrium, about 2.8 and 3.0 bar):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> rest = rest_state(4.4, 4.428, thesis_params(), x=0.0)
    >>> p_A, p_B = float(rest.state.p_A) / 1e5, float(rest.state.p_B) / 1e5
    >>> round(p_A, 2), round(p_B, 2), bool(rest.holds)
    (2.75, 3.01, True)
    """
    p_A = rest_pressure(u_A, params)
    p_B = rest_pressure(u_B, params)
    net_force = pneumatic_force(p_A, p_B, params) - F_ext
    friction = params.friction
    T = params.air.T_amb
    x = jnp.asarray(x, dtype=p_A.dtype)
    state = PlantState(
        x=x, v=jnp.zeros_like(x), p_A=p_A, p_B=p_B, T_A=T + 0.0 * x, T_B=T + 0.0 * x,
        z=net_force / friction.sigma0,
    )
    holds = jnp.abs(net_force) <= friction.alpha0 + friction.alpha1
    return RestState(state=state, net_force=net_force, holds=holds)


def valve_coefficients(u, p, params):
    """Flow gain G_u = dm/du [kg/(V s)] and flow-pressure coefficient G_p = dm/dp [kg/(Pa s)].

    Partial derivatives of the chamber's net valve flow at (u, p), T = T_amb: the quantities of
    eqs 2.84 and 2.95. At a rest point G_p = -G_u / (dp/du), the thesis's eq 2.99.

    Example (valve A at its forward rest point: opening it fills, a higher pressure empties):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> G_u, G_p = valve_coefficients(4.4, rest_pressure(4.4, params), params)
    >>> f"{float(G_u):.3g} kg/(V s)", f"{float(G_p):.3g} kg/(Pa s)"
    ('0.00103 kg/(V s)', '-1.1e-09 kg/(Pa s)')
    """
    T = params.air.T_amb
    G_u = jax.grad(chamber_net_flow, argnums=0)(u, p, T, params)
    G_p = jax.grad(chamber_net_flow, argnums=1)(u, p, T, params)
    return G_u, G_p


class Linearisation(eqx.Module):
    """The 4th-order linear model (eqs 2.103-2.110) at an equilibrium.

    **Fields:** `A` (4, 4) and `B` (4, 2) for states (x, v, p_A, p_B) and inputs (u_A, u_B);
    `u0`, `p0` (2,) the equilibrium commands [V] and pressures [Pa]; `G_u`, `G_p` (2,) the valve
    coefficients of A and B; `tau` (2,) the chamber time constants tau_A, tau_B [s].

    Example (the pressure rows of B: each valve feeds its own chamber only):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> lin = linearise(thesis_params())
    >>> float(lin.B[2, 1]), float(lin.B[3, 0]), float(lin.B[2, 0]) > 0, float(lin.B[3, 1]) > 0
    (0.0, 0.0, True, True)
    """

    A: jnp.ndarray
    B: jnp.ndarray
    u0: jnp.ndarray
    p0: jnp.ndarray
    G_u: jnp.ndarray
    G_p: jnp.ndarray
    tau: jnp.ndarray


#: the forward equilibrium commands of Table 2.4 (u_A0, u_B0) [V]
THESIS_FORWARD_COMMANDS = (4.4, 4.428)


def linearise(params, x=0.0, u0=THESIS_FORWARD_COMMANDS):
    """Linearise the reduced model (viscous friction k_a, eq 2.58) at a rest point.

    **Arguments:** `params`; `x` equilibrium position [m]; `u0` (u_A0, u_B0) [V], default the
    forward equilibrium of Table 2.4 (4.4 V, 4.428 V), where Table 2.6 was measured. The
    pressures are the rest pressures of these commands (the thesis's p_A0 = 2.8 bar is likewise
    not exactly force-balanced: friction holds the few newtons left).

    **Returns:** `Linearisation`. A and B are `jax.jacfwd` of the reduced right-hand side in
    (x, v, p_A, p_B) and (u_A, u_B), with the polytropic references at the rest pressures.

    Example (the chambers' time constants at mid-stroke, Fig. 2.10):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> lin = linearise(thesis_params(), x=0.0)
    >>> lin.A.shape, lin.B.shape, [round(float(t), 2) for t in lin.tau]
    ((4, 4), (4, 2), [1.71, 1.66])
    """
    return _linearise(params, jnp.asarray(x, dtype=float), jnp.asarray(u0, dtype=float))


@jax.jit
def _linearise(params, x, u0):
    """`linearise` compiled as one program: run op by op, its root solves and Jacobians
    took 17.5 s (hundreds of small compilations), compiled 2.5 s."""
    p0 = jnp.stack([rest_pressure(u0[0], params), rest_pressure(u0[1], params)])
    air = eqx.tree_at(lambda a: (a.p_A0, a.p_B0), params.air, (p0[0], p0[1]))
    linear_params = with_friction_model(eqx.tree_at(lambda p: p.air, params, air), "viscous")
    T = params.air.T_amb
    model = ReducedModel()

    def rates(state_vector, commands):
        x_, v_, p_A, p_B = state_vector
        state = PlantState(x=x_, v=v_, p_A=p_A, p_B=p_B, T_A=T, T_B=T, z=jnp.zeros_like(x_))
        d = plant_rates(model, state, commands[0], commands[1], 0.0, linear_params)
        return jnp.stack([d.x, d.v, d.p_A, d.p_B])

    state0 = jnp.stack([jnp.asarray(x, dtype=p0.dtype), 0.0, p0[0], p0[1]])
    A = jax.jacfwd(rates, argnums=0)(state0, u0)
    B = jax.jacfwd(rates, argnums=1)(state0, u0)
    coefficients = [valve_coefficients(u0[i], p0[i], params) for i in range(2)]
    G_u = jnp.stack([c[0] for c in coefficients])
    G_p = jnp.stack([c[1] for c in coefficients])
    tau = -1.0 / jnp.stack([A[2, 2], A[3, 3]])
    return Linearisation(A=A, B=B, u0=u0, p0=p0, G_u=G_u, G_p=G_p, tau=tau)


def transfer_function(A, B, output, input_):
    """SISO transfer function (numerator, denominator) coefficients, highest power first.

    Uses C (sI - A)^-1 B = (det(sI - A + B C) - det(sI - A)) / det(sI - A) for the unit output
    row `output` (0 = x, 1 = v, 2 = p_A, 3 = p_B) and input column `input_` (0 = u_A, 1 = u_B).
    G22 of eq 2.114 is (1, 1); G41 of eq 2.115 is (3, 0).

    Example (G22, u_B to v: second-order numerator over the 4th-order denominator with a
    free integrator, s = 0, for the position):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> lin = linearise(thesis_params())
    >>> numerator, denominator = transfer_function(lin.A, lin.B, 1, 1)
    >>> len(numerator), len(denominator), abs(float(denominator[-1])) < 1e-9
    (3, 5, True)
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(B, dtype=float)[:, [input_]]
    c = np.zeros((1, A.shape[0]))
    c[0, output] = 1.0
    denominator = np.poly(A)
    numerator = np.poly(A - b @ c) - denominator
    # leading terms cancel exactly in theory; drop the round-off they leave
    tiny = np.abs(numerator) <= 1e-12 * np.max(np.abs(numerator))
    first = int(np.argmin(tiny)) if not np.all(tiny) else len(numerator) - 1
    return numerator[first:], denominator


def velocity_sensitivity_to_pressure(u_B, p_B, params):
    """dv/dp_B [m/(s Pa)] at steady forward motion with both restrictions choked (eq 2.123).

    From v = (R T_B / A_B) C_B1 rho0 p_s / p_B - (R T_B / A_B) C_B2 rho0 (eq 2.121, T_B = T_s):
    dv/dp_B = -(R T_B / A_B) C_B1(u_B) rho0 p_s / p_B^2 (magnitude returned). The thesis's eq
    2.123 prints an extra factor p_s; its Table 2.8 values follow the form used here.

    Example (u_B = 6 V at 3 bar: a 1-bar rise of p_B slows the piston by 0.08 m/s):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> f"{float(velocity_sensitivity_to_pressure(6.0, 3e5, thesis_params())):.3g}"
    '8e-07'
    """
    air = params.air
    C1 = restriction_conductance(u_B, params.valve.supply)
    return air.R * air.T_s / params.geometry.A_B * C1 * air.rho0 * air.p_s / p_B**2

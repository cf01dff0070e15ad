"""Two SISO loops behind a static decoupler, in force and level coordinates (thesis ch. 5).

With the piston held, the two valves move the pneumatic force F = p_A A_A - p_B A_B [N] and the
pressure level L = (p_A + p_B) / 2 [Pa] as

    d(F, L)/dt = G_rate (u_A - u_A0, u_B - u_B0) + ...,   G_rate = C B_p,
    C = [[A_A, -A_B], [1/2, 1/2]]

(B_p the pressure rows of the linearisation's input matrix, eqs 2.103-2.110, at Table 2.4's
equilibrium; diagonal, since each valve feeds one chamber). Its relative gain lambda_11 =
A_A / (A_A + A_B) = 0.538 at every frequency (tuning/state_feedback/interaction.py): every
valve moves force and level almost equally, the case where Astrom, Johansson and Wang (2002,
"Design of decoupled PI controllers for two-by-two systems") decouple with a constant matrix,
D = G^-1. Decision: D inverts the rate gain G_rate, not the steady gain G0 = C (-A_p^-1 B_p):
with the piston held each chamber is an integrator with a slow leakage pole (tau = 1.7 s), so
G0 is 1.7 times G_rate per valve and describes the response only after seconds; both have the
same interaction (the same RGA), and D_rate makes each virtual input a rate. Through D the
controller acts on (w_F [N/s], w_L [Pa/s]), each of which moves one output:

    u = u0 + F_v v_ref + D (w_F, w_L),  saturated to 0-10 V
    force loop:  F_ref = F0 + K_x e + K_v (v_ref - v_hat) + K_i xi,   e = x_ref - x
                 w_F   = K_F (F_ref - F)                        (F0 = F at the operating point)
    level loop:  w_L   = K_L (L0 - L) + xi_L,   dxi_L/dt = K_L (L0 - L) / Ti_L

F_v is the velocity feed-forward that holds both pressures at constant speed (as in the state
feedback, `state_feedback.velocity_feedforward`). K_F [1/s] is the force loop's bandwidth on
the measured force (the pressure readings). The position integral xi runs only while the reference
stands still and |e| >= `freeze`, and stops while a command saturates (as in the state
feedback). D, F_v and the operating point are design constants of the gains (`design_gains`),
held by the tuning.
"""

import equinox as eqx
import jax.numpy as jnp

from servopneu_jax.control.observation import CYLINDER, saturate
from servopneu_jax.control.state_feedback import OPERATING_COMMANDS, velocity_feedforward


class DecoupledGains(eqx.Module):
    """**Loops:** `K_x` [N/m], `K_v` [N s/m], `K_i` [N/(m s)], `freeze` [m], `K_F` [1/s], `K_L`
    [1/s], `Ti_L` [s]. **Design constants:** the decoupler `D_A_F`, `D_B_F` [V s/N], `D_A_L`,
    `D_B_L` [V s/Pa]; the velocity feed-forward `F_A_v`, `F_B_v` [V s/m]; the operating point
    `u_A0`, `u_B0` [V], `p_A0`, `p_B0` [Pa].

    Example (designed for the thesis plant at mid-stroke, 4 kg: K_x = m (2 pi 8 Hz)^2):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> gains = design_gains(thesis_params())
    >>> round(float(gains.K_x)), round(float(gains.p_A0)), round(float(gains.p_B0))
    (10106, 275487, 301386)
    """

    K_x: jnp.ndarray
    K_v: jnp.ndarray
    K_i: jnp.ndarray
    freeze: jnp.ndarray
    K_F: jnp.ndarray
    K_L: jnp.ndarray
    Ti_L: jnp.ndarray
    D_A_F: jnp.ndarray
    D_A_L: jnp.ndarray
    D_B_F: jnp.ndarray
    D_B_L: jnp.ndarray
    F_A_v: jnp.ndarray
    F_B_v: jnp.ndarray
    u_A0: jnp.ndarray
    u_B0: jnp.ndarray
    p_A0: jnp.ndarray
    p_B0: jnp.ndarray


#: The held design constants (the tuning moves the loop gains only).
DESIGN_CONSTANTS = ("D_A_F", "D_A_L", "D_B_F", "D_B_L", "F_A_v", "F_B_v",
                    "u_A0", "u_B0", "p_A0", "p_B0")


def force_level_matrix(areas):
    """C: (p_A, p_B) [Pa] -> (F [N], L [Pa]), `areas` = (A_A, A_B) [m^2].

    Example (3 bar in both chambers: the annulus is smaller, the force points forward):

    >>> C = force_level_matrix((8.0425e-4, 6.9115e-4))
    >>> [round(float(v), 2) for v in C @ jnp.array([3e5, 3e5])]
    [33.93, 300000.0]
    """
    A_A, A_B = areas
    return jnp.array([[A_A, -A_B], [0.5, 0.5]])


def rate_gain(linearisation, areas):
    """G_rate (2 x 2): d(F, L)/dt [N/s, Pa/s] per (u_A, u_B) change [V], piston held.

    Example: its relative gain lambda_11 = G11 G22 / (G11 G22 - G12 G21) is A_A / (A_A +
    A_B) = 0.538 (the module docstring):

    >>> from servopneu_jax.control.state_feedback import OPERATING_COMMANDS
    >>> from servopneu_jax.plant.equilibrium import linearise
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> G = rate_gain(linearise(params, u0=OPERATING_COMMANDS),
    ...               (params.geometry.A_A, params.geometry.A_B))
    >>> round(float(G[0, 0] * G[1, 1] / (G[0, 0] * G[1, 1] - G[0, 1] * G[1, 0])), 3)
    0.538
    """
    return force_level_matrix(areas) @ linearisation.B[2:, :]


def design_gains(params, x=0.0, mass=None, bandwidth_hz=8.0, damping=0.9, integral_ratio=0.2,
                 freeze=1e-5, K_F=250.0, K_L=30.0, Ti_L=0.5):
    """`DecoupledGains` designed at position x [m]: D = G_rate^-1 and F_v from the linearisation at
    Table 2.4's forward equilibrium; the force loop as a PD on the moving mass (`mass` [kg],
    default the parameters' m) with natural frequency `bandwidth_hz` and `damping`
    (K_x = m w^2, K_v = 2 zeta w m), and K_i = integral_ratio w K_x.

    Example: the decoupler inverts the rate gain, D G_rate = I:

    >>> from servopneu_jax.control.state_feedback import OPERATING_COMMANDS
    >>> from servopneu_jax.plant.equilibrium import linearise
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> gains = design_gains(params)
    >>> D = jnp.array([[gains.D_A_F, gains.D_A_L], [gains.D_B_F, gains.D_B_L]])
    >>> G = rate_gain(linearise(params, u0=OPERATING_COMMANDS),
    ...               (params.geometry.A_A, params.geometry.A_B))
    >>> bool(jnp.allclose(D @ G, jnp.eye(2)))
    True
    """
    from servopneu_jax.plant.equilibrium import linearise

    linearisation = linearise(params, x=x, u0=OPERATING_COMMANDS)
    areas = (params.geometry.A_A, params.geometry.A_B)
    D = jnp.linalg.inv(rate_gain(linearisation, areas))
    m = params.m if mass is None else mass
    w = 2.0 * jnp.pi * bandwidth_hz
    feedforward = velocity_feedforward(linearisation)
    values = dict(K_x=m * w**2, K_v=2.0 * damping * w * m, K_i=integral_ratio * w * m * w**2,
                  freeze=freeze, K_F=K_F, K_L=K_L, Ti_L=Ti_L, D_A_F=D[0, 0], D_A_L=D[0, 1],
                  D_B_F=D[1, 0], D_B_L=D[1, 1], F_A_v=feedforward[0], F_B_v=feedforward[1],
                  u_A0=OPERATING_COMMANDS[0], u_B0=OPERATING_COMMANDS[1],
                  p_A0=linearisation.p0[0], p_B0=linearisation.p0[1])
    return DecoupledGains(**{k: jnp.asarray(v, dtype=float) for k, v in values.items()})


class DecoupledState(eqx.Module):
    """`integral` xi [m s]; `level_integral` xi_L [Pa]; `direction` +1 while the force loop
    pushes forward (w_F >= 0; for plots only).

    Example:

    >>> state = DecoupledController().init()
    >>> float(state.integral), float(state.level_integral), float(state.direction)
    (0.0, 0.0, 1.0)
    """

    integral: jnp.ndarray
    level_integral: jnp.ndarray
    direction: jnp.ndarray


class DecoupledController(eqx.Module):
    """**Fields:** `areas` (A_A, A_B) [m^2] (Table 2.2; what the controller knows of the
    cylinder); `sample_time` [s] (static).

    Example: 0.1 mm short at the operating point, the force loop asks K_F K_x e more force
    per second and the decoupler turns it into both valves' commands (A fills, B vents):

    >>> from servopneu_jax.control.observation import Observation
    >>> from servopneu_jax.plant.params import thesis_params
    >>> gains = design_gains(thesis_params())
    >>> obs = Observation(x=0.0, p_A=gains.p_A0, p_B=gains.p_B0, v_hat=0.0, a_hat=0.0,
    ...                   x_ref=1e-4, v_ref=0.0, x_ref_prev=1e-4)
    >>> controller = DecoupledController()
    >>> _, (u_A, u_B) = controller.step(gains, controller.init(), obs)
    >>> round(float(u_A), 3), round(float(u_B), 3)
    (4.696, 4.135)
    """

    areas: tuple = CYLINDER[:2]
    sample_time: float = eqx.field(static=True, default=1e-3)

    def init(self):
        """The controller state at rest (both integrals zero, forward).

        Example:

        >>> float(DecoupledController().init().direction)
        1.0
        """
        zero = jnp.asarray(0.0)
        return DecoupledState(integral=zero, level_integral=zero, direction=jnp.asarray(1.0))

    def rest_commands(self):
        """Table 2.4's forward equilibrium, the design's operating point.

        Example:

        >>> [float(u) for u in DecoupledController().rest_commands()]
        [4.4, 4.428]
        """
        return jnp.asarray(OPERATING_COMMANDS[0]), jnp.asarray(OPERATING_COMMANDS[1])

    def step(self, gains, state, obs):
        """One sample: returns the new state and the valve commands (u_A, u_B) [V].

        Example: on target at the operating point both loops are quiet: the rest commands:

        >>> from servopneu_jax.control.observation import Observation
        >>> from servopneu_jax.plant.params import thesis_params
        >>> gains = design_gains(thesis_params())
        >>> obs = Observation(x=0.0, p_A=gains.p_A0, p_B=gains.p_B0, v_hat=0.0, a_hat=0.0,
        ...                   x_ref=0.0, v_ref=0.0, x_ref_prev=0.0)
        >>> controller = DecoupledController()
        >>> _, (u_A, u_B) = controller.step(gains, controller.init(), obs)
        >>> round(float(u_A), 3), round(float(u_B), 3)
        (4.4, 4.428)
        """
        A_A, A_B = self.areas
        error = obs.x_ref - obs.x
        force = obs.p_A * A_A - obs.p_B * A_B
        force0 = gains.p_A0 * A_A - gains.p_B0 * A_B
        level_error = (gains.p_A0 + gains.p_B0 - obs.p_A - obs.p_B) / 2.0
        force_ref = force0 + gains.K_x * error + gains.K_v * (obs.v_ref - obs.v_hat) \
            + gains.K_i * state.integral
        w_F = gains.K_F * (force_ref - force)
        w_L = gains.K_L * level_error + state.level_integral
        u_A = gains.u_A0 + gains.F_A_v * obs.v_ref + gains.D_A_F * w_F + gains.D_A_L * w_L
        u_B = gains.u_B0 + gains.F_B_v * obs.v_ref + gains.D_B_F * w_F + gains.D_B_L * w_L
        u_A_sat, u_B_sat = saturate(u_A), saturate(u_B)
        saturated = (u_A_sat != u_A) | (u_B_sat != u_B)
        hold = (jnp.abs(error) < gains.freeze) | saturated | (obs.v_ref != 0.0)
        integral = jnp.where(hold, state.integral, state.integral + self.sample_time * error)
        level_integral = jnp.where(
            saturated, state.level_integral,
            state.level_integral + self.sample_time * gains.K_L * level_error / gains.Ti_L)
        new_state = DecoupledState(integral=integral, level_integral=level_integral,
                                   direction=jnp.where(w_F >= 0.0, 1.0, -1.0))
        return new_state, (u_A_sat, u_B_sat)

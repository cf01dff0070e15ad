"""The classical PI-D position controller of section 3.2.2 (Fig 3.1, Table 3.1), the datum.

One command u drives both valves symmetrically about their null commands:
u_A = u_A,null + u, u_B = u_B,null - u (the thesis's "u_A = -u_B"), with

    u = K e + u_I - K_d v_hat,    e = x_ref - x   (eq 3.1 with the D term on the measurement)
    du_I/dt = K dz(e) / T_i + (sat(u) - u) / T_a

- derivative on the measurement: the Kalman velocity estimate, so no derivative kick on steps;
- integrator dead-zone dz(e) = e - clip(e, -w, w) (Simulink's dead-zone block: zero inside
  +-w, continuous outside), w = 3 mm. The thesis names a dead-zone (Fig 3.1, Table 3.1)
  and, in section 3.3.2, describes one as "an error window where the integral action is
  turned off", which also reads as a switch, dz(e) = e outside +-w; decided: the block;
  `dead_zone_form="switch"` gives the other reading (the chapter-4 diagnosis runs both: the
  switch hunts more, `servopneu reproduce`);
- anti-windup by back-calculation: the integrator is driven back at rate 1/T_a by the amount
  the command exceeds what the valves can take. sat() limits u so that both valves stay in
  0-10 V.
The integral action u_I [V] is integrated by forward Euler at 1 kHz.

Null commands (decided; the thesis does not say which): the forward equilibrium of Table 2.4,
u_A,null = 4.4 V, u_B,null = 4.428 V, at which the piston rests at mid-stroke.
"""

import equinox as eqx
import jax.numpy as jnp

from servopneu_jax.control.observation import saturate


class ClassicalGains(eqx.Module):
    """Table 3.1: `K` [V/m], `K_d` [V s/m], `T_i` [s], `T_a` [s], `dead_zone` [m] (half-width).

    Example:

    >>> gains = ClassicalGains()
    >>> float(gains.K), float(gains.T_i), float(gains.dead_zone)
    (85.0, 0.12, 0.003)
    """

    K: jnp.ndarray = 85.0
    K_d: jnp.ndarray = 3.9
    T_i: jnp.ndarray = 0.12
    T_a: jnp.ndarray = 0.04
    dead_zone: jnp.ndarray = 3e-3


class ClassicalState(eqx.Module):
    """`integral` the integral action [V]; `direction` +1 when u >= 0 (for plots only).

    Example:

    >>> state = ClassicalPID().init()
    >>> float(state.integral), float(state.direction)
    (0.0, 1.0)
    """

    integral: jnp.ndarray
    direction: jnp.ndarray


def dead_zone(e, width):
    """Zero inside [-width, width], e -+ width outside (continuous).

    Example (the +-3 mm integrator dead zone of Table 3.1):

    >>> [round(float(e), 6) for e in dead_zone(jnp.array([-5e-3, 1e-3, 4e-3]), 3e-3)]
    [-0.002, 0.0, 0.001]
    """
    return e - jnp.clip(e, -width, width)


class ClassicalPID(eqx.Module):
    """Symmetric PI-D. **Fields:** `u_null_A`, `u_null_B` [V]; `sample_time` [s] (static);
    `dead_zone_form` (static): "block" (dz(e) = e - clip(e, -w, w), the default) or "switch"
    (dz(e) = e where |e| > w, else 0).

    Example: one sample 10 mm short of the reference, at rest: u = K e = 0.85 V on both
    valves about their nulls; the integrator gets K (e - 3 mm) / T_i for 1 ms (eq 3.1):

    >>> from servopneu_jax.control.observation import Observation
    >>> obs = Observation(x=0.0, p_A=3e5, p_B=3e5, v_hat=0.0, a_hat=0.0, x_ref=0.01,
    ...                   v_ref=0.0, x_ref_prev=0.01)
    >>> controller, gains = ClassicalPID(), ClassicalGains()
    >>> state, (u_A, u_B) = controller.step(gains, controller.init(), obs)
    >>> round(float(u_A), 3), round(float(u_B), 3)
    (5.25, 3.578)
    >>> round(float(state.integral), 6)
    0.004958
    """

    u_null_A: jnp.ndarray = 4.4
    u_null_B: jnp.ndarray = 4.428
    sample_time: float = eqx.field(static=True, default=1e-3)
    dead_zone_form: str = eqx.field(static=True, default="block")

    def __check_init__(self):
        if self.dead_zone_form not in ("block", "switch"):
            raise ValueError("dead_zone_form must be 'block' or 'switch', "
                             f"got {self.dead_zone_form!r}")

    def init(self):
        """The controller state at rest (integrator at zero, forward).

        Example:

        >>> float(ClassicalPID().init().integral)
        0.0
        """
        return ClassicalState(integral=jnp.asarray(0.0), direction=jnp.asarray(1.0))

    def rest_commands(self):
        """(u_A, u_B) [V] with the piston at rest and no error: the null commands.

        Example (the forward equilibrium of Table 2.4):

        >>> [float(u) for u in ClassicalPID().rest_commands()]
        [4.4, 4.428]
        """
        return self.u_null_A, self.u_null_B

    def command_limits(self):
        """Range of u [V] for which both u_A and u_B stay within 0-10 V.

        Example (u_A = 4.4 + u >= 0, u_B = 4.428 - u >= 0):

        >>> [round(float(u), 3) for u in ClassicalPID().command_limits()]
        [-4.4, 4.428]
        """
        lower = jnp.maximum(-self.u_null_A, self.u_null_B - 10.0)
        upper = jnp.minimum(10.0 - self.u_null_A, self.u_null_B)
        return lower, upper

    def step(self, gains, state, obs):
        """One sample: returns the new state and the valve commands (u_A, u_B) [V].

        Example: moving at 0.1 m/s onto the reference, the D term on the measurement brakes,
        u = -K_d v_hat = -0.39 V:

        >>> from servopneu_jax.control.observation import Observation
        >>> obs = Observation(x=0.0, p_A=3e5, p_B=3e5, v_hat=0.1, a_hat=0.0, x_ref=0.0,
        ...                   v_ref=0.0, x_ref_prev=0.0)
        >>> controller = ClassicalPID()
        >>> _, (u_A, u_B) = controller.step(ClassicalGains(), controller.init(), obs)
        >>> round(float(u_A), 3), round(float(u_B), 3)
        (4.01, 4.818)
        """
        e = obs.x_ref - obs.x
        u = gains.K * e + state.integral - gains.K_d * obs.v_hat
        lower, upper = self.command_limits()
        u_sat = jnp.clip(u, lower, upper)
        if self.dead_zone_form == "block":
            integrated = dead_zone(e, gains.dead_zone)
        else:
            integrated = jnp.where(jnp.abs(e) > gains.dead_zone, e, 0.0)
        rate = gains.K * integrated / gains.T_i + (u_sat - u) / gains.T_a
        integral = state.integral + self.sample_time * rate
        u_A = saturate(self.u_null_A + u_sat)
        u_B = saturate(self.u_null_B - u_sat)
        return ClassicalState(integral=integral, direction=jnp.where(u_sat >= 0, 1.0, -1.0)), (u_A, u_B)

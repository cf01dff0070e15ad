"""The developed two-valve controller of section 3.3 (Figs 3.2, 3.12, 3.21; Tables 3.2, 3.3).

Four controllers run at every sample: a pressure controller and a motion controller for each
direction. For forward motion (d = +1) chamber A is the main chamber and B the auxiliary one;
for backward motion (d = -1) the roles swap. The active pair drives the valves:

Pressure controller, on the main chamber's valve, regulating the auxiliary pressure
(eqs 3.3, 3.4):
    u_main = u_int + u_prop + u_FF + u_pmain
    u_prop  = K_P (p_ref - p_aux)                  p_ref = 3 bar
    u_FF    = d K_v v_ff                           velocity feed-forward
    u_pmain = -K_pa (p_main - p_main0)             main-chamber pressure term
    du_int/dt = K_P (p_ref - p_aux) / Ti_P + (sat(u_main) - u_main) / Ta_P
                while |e_x| >= freeze; held (u_int = u_frz) inside the freeze zone.
Motion controller, on the auxiliary chamber's valve (P position loop in cascade with a P-D
velocity loop, Table 3.3):
    v_cmd  = K_pos e_x,  e_x = x_ref - x
    u_aux  = u_aux0 + d K_vel (v_cmd - v_hat) + d K_d a_hat + K_ep (p_ref - p_aux) / 1 bar
K_vel = -40 V s/m is the forward value (the thesis: "the sign flips for backward"); the
derivative term flips with it, so both controllers brake by filling the auxiliary chamber.

Switching (section 3.3.4): strategy 1, forward iff x_ref - x >= 0; strategy 2, forward iff
the new reference is above the previous one. Strategy 2 is read as comparing set-points: the
direction changes when x_ref(t) - x_ref(t-1) is non-zero and keeps its value while the
reference stands still (a literal per-sample test would switch to forward at the end of
every backward move). Bumpless transfer (eq 3.18): the inactive pressure integrator is reset
every sample to u_int = u_velocity - (u_prop + u_FF + u_pmain), where u_velocity is the
(saturated) command the active motion controller sends to that valve.

Beyond the thesis, `volume_scaling` (the `volume-scaled` controller kind): both loops act on
the plant through a chamber's pressure, whose response to a valve command scales as 1/V
(eqs 2.29-2.32, 2.41: dp/dt = gamma (R T qm - p dV/dt) / V, the valve's mass flow qm set
by the command). At the stroke ends the small chamber's volume is 3-4 times smaller than at
mid-stroke (near its dead volume V_d), so a loop tuned at mid-stroke has 3-4 times the gain
there and limit-cycles (measured: the thesis gains at 2 kg from -185 to -195 mm bang the
auxiliary valve between 0 and 10 V and stop 3.5 mm short). With `volume_scaling`, every
command deviation of the pressure controller (its proportional, feed-forward and
main-pressure terms and its integrator's rate) is multiplied by V_main(x) / V_main(0), and
the motion controller's deviation u_aux - u_aux0 by V_aux(x) / V_aux(0), x the encoder
reading and the volumes those of the thesis geometry (`observation.CHAMBER_GEOMETRY`): the
loop gains are then those at mid-stroke everywhere. At x = 0 both factors are 1.

Decisions on the open choices (FACTS.md), each a setting:
- K_ep is in V/bar: with Pa its 1.45 would put 14 500 V on a 0.1 bar error.
- K_pa multiplies the deviation of the main pressure from its equilibrium p_main0 (Tables 2.4,
  2.5: 2.8 bar forward, 3.36 bar backward). With an integrator beside it, the absolute form
  differs only by the constant K_pa p_main0 absorbed in u_int.
- the velocity fed forward is the route's derivative (`feedforward="route"`) or the position
  loop's output K_pos e_x (`feedforward="position_loop"`).
- the offsets: u_int starts at the main valve's equilibrium command, u_aux0 is the auxiliary
  valve's (Tables 2.4, 2.5: forward 4.4 / 4.428 V, backward 4.47 / 4.428 V).
"""

import equinox as eqx
import jax.numpy as jnp

from servopneu_jax.control.observation import CHAMBER_GEOMETRY, saturate
from servopneu_jax.plant.geometry import chamber_volumes

BAR = 1e5


class TwoValveGains(eqx.Module):
    """Tables 3.2 and 3.3 (universal tuning; pressures in Pa, except K_ep in V/bar).

    **Pressure loop:** `K_P` [V/Pa], `Ti_P` [s], `K_v` [V s/m], `K_pa` [V/Pa], `Ta_P` [s],
    `freeze` [m] (half-width of the integrator freeze zone).
    **Motion loop:** `K_pos` [1/s], `K_vel` [V s/m] (forward sign), `K_d` [V s^2/m],
    `K_ep` [V/bar].

    Example:

    >>> gains = TwoValveGains()
    >>> float(gains.K_pos), float(gains.K_vel), float(gains.K_ep)
    (35.0, -40.0, 1.45)
    """

    K_P: jnp.ndarray = 2e-5
    Ti_P: jnp.ndarray = 0.09
    K_v: jnp.ndarray = 10.0
    K_pa: jnp.ndarray = 2e-5
    Ta_P: jnp.ndarray = 0.35
    freeze: jnp.ndarray = 5e-4
    K_pos: jnp.ndarray = 35.0
    K_vel: jnp.ndarray = -40.0
    K_d: jnp.ndarray = 0.5
    K_ep: jnp.ndarray = 1.45


class TwoValveState(eqx.Module):
    """`integral_fwd`, `integral_bwd` the pressure integrators [V] (forward drives valve A,
    backward valve B); `direction` +1 forward, -1 backward.

    Example (at rest, each integrator at its main valve's equilibrium, Tables 2.4, 2.5):

    >>> state = TwoValveController().init()
    >>> float(state.integral_fwd), float(state.integral_bwd), float(state.direction)
    (4.4, 4.47, 1.0)
    """

    integral_fwd: jnp.ndarray
    integral_bwd: jnp.ndarray
    direction: jnp.ndarray


class TwoValveController(eqx.Module):
    """The two-valve controller with its operating points and switching settings.

    **Fields:** `p_ref` auxiliary pressure reference [Pa]; `u_A0_fwd`, `u_B0_fwd`,
    `p_A0_fwd` the forward equilibrium (Table 2.4); `u_A0_bwd`, `u_B0_bwd`, `p_B0_bwd` the
    backward one (Table 2.5); static: `strategy` 1 or 2, `feedforward` "route" or
    "position_loop", `bumpless` (eq 3.18 on or off), `sample_time` [s], `volume_scaling`
    (the loop gains held at their mid-stroke values, module docstring) and the
    `chamber_geometry` (`observation.ChamberGeometry`) it uses.

    Example: at the forward equilibrium (p_A = 2.8 bar, p_B = 3 bar = p_ref) with the
    reference 1 mm ahead, the pressure controller holds valve A at 4.4 V and the motion
    controller opens valve B's exhaust: u_B = 4.428 + K_vel K_pos e = 4.428 - 1.4 V:

    >>> from servopneu_jax.control.observation import Observation
    >>> at = lambda x_ref, v_ref=0.0, x_ref_prev=None: Observation(
    ...     x=0.0, p_A=2.8e5, p_B=3e5, v_hat=0.0, a_hat=0.0, x_ref=x_ref, v_ref=v_ref,
    ...     x_ref_prev=x_ref if x_ref_prev is None else x_ref_prev)
    >>> controller = TwoValveController()
    >>> _, (u_A, u_B) = controller.step(TwoValveGains(), controller.init(), at(1e-3))
    >>> round(float(u_A), 3), round(float(u_B), 3)
    (4.4, 3.028)
    """

    p_ref: jnp.ndarray = 3.0 * BAR
    u_A0_fwd: jnp.ndarray = 4.4
    u_B0_fwd: jnp.ndarray = 4.428
    p_A0_fwd: jnp.ndarray = 2.8 * BAR
    u_A0_bwd: jnp.ndarray = 4.428
    u_B0_bwd: jnp.ndarray = 4.47
    p_B0_bwd: jnp.ndarray = 3.36 * BAR
    strategy: int = eqx.field(static=True, default=2)
    feedforward: str = eqx.field(static=True, default="route")
    bumpless: bool = eqx.field(static=True, default=True)
    sample_time: float = eqx.field(static=True, default=1e-3)
    volume_scaling: bool = eqx.field(static=True, default=False)
    chamber_geometry: tuple = eqx.field(static=True, default=CHAMBER_GEOMETRY)

    def __check_init__(self):
        if self.strategy not in (1, 2):
            raise ValueError(f"switching strategy must be 1 or 2, got {self.strategy!r}")
        if self.feedforward not in ("route", "position_loop"):
            raise ValueError(f"feedforward must be 'route' or 'position_loop', got {self.feedforward!r}")

    def init(self):
        """The controller state at rest: the integrators at the equilibrium commands, forward.

        Example:

        >>> float(TwoValveController().init().direction)
        1.0
        """
        return TwoValveState(integral_fwd=jnp.asarray(self.u_A0_fwd),
                             integral_bwd=jnp.asarray(self.u_B0_bwd),
                             direction=jnp.asarray(1.0))

    def rest_commands(self):
        """(u_A, u_B) [V] at rest in the forward configuration (Table 2.4).

        Example:

        >>> [float(u) for u in TwoValveController().rest_commands()]
        [4.4, 4.428]
        """
        return self.u_A0_fwd, self.u_B0_fwd

    def active_direction(self, state, obs):
        """+1 forward or -1 backward for this sample (section 3.3.4).

        Example: strategy 2 follows the set-point's steps, strategy 1 the error's sign:

        >>> from servopneu_jax.control.observation import Observation
        >>> at = lambda x_ref, v_ref=0.0, x_ref_prev=None: Observation(
        ...     x=0.0, p_A=2.8e5, p_B=3e5, v_hat=0.0, a_hat=0.0, x_ref=x_ref, v_ref=v_ref,
        ...     x_ref_prev=x_ref if x_ref_prev is None else x_ref_prev)
        >>> state = TwoValveController().init()
        >>> float(TwoValveController().active_direction(state, at(0.01, x_ref_prev=0.02)))
        -1.0
        >>> float(TwoValveController(strategy=1).active_direction(state, at(0.01)))
        1.0
        """
        if self.strategy == 1:
            return jnp.where(obs.x_ref - obs.x >= 0.0, 1.0, -1.0)
        step = obs.x_ref - obs.x_ref_prev
        return jnp.where(step > 0.0, 1.0, jnp.where(step < 0.0, -1.0, state.direction))

    def pressure_terms(self, gains, obs, d, p_main, p_aux, p_main0):
        """u_prop + u_FF + u_pmain [V] of the pressure controller of direction d.

        Example: with both pressures at their references, only the velocity feed-forward
        K_v v_ref = 10 V s/m x 0.1 m/s acts:

        >>> from servopneu_jax.control.observation import Observation
        >>> at = lambda x_ref, v_ref=0.0, x_ref_prev=None: Observation(
        ...     x=0.0, p_A=2.8e5, p_B=3e5, v_hat=0.0, a_hat=0.0, x_ref=x_ref, v_ref=v_ref,
        ...     x_ref_prev=x_ref if x_ref_prev is None else x_ref_prev)
        >>> terms = TwoValveController().pressure_terms(TwoValveGains(), at(0.0, v_ref=0.1),
        ...                                             1.0, 2.8e5, 3e5, 2.8e5)
        >>> round(float(terms), 6)
        1.0
        """
        e_x = obs.x_ref - obs.x
        v_ff = obs.v_ref if self.feedforward == "route" else gains.K_pos * e_x
        u_prop = gains.K_P * (self.p_ref - p_aux)
        u_ff = d * gains.K_v * v_ff
        u_pmain = -gains.K_pa * (p_main - p_main0)
        return u_prop + u_ff + u_pmain

    def motion_command(self, gains, obs, d, p_aux, u_aux0):
        """u_aux [V] of the motion controller of direction d (before saturation).

        Example (1 mm behind, at rest: u_aux0 + K_vel K_pos e = 4.428 - 40 x 35 x 0.001 V):

        >>> from servopneu_jax.control.observation import Observation
        >>> at = lambda x_ref, v_ref=0.0, x_ref_prev=None: Observation(
        ...     x=0.0, p_A=2.8e5, p_B=3e5, v_hat=0.0, a_hat=0.0, x_ref=x_ref, v_ref=v_ref,
        ...     x_ref_prev=x_ref if x_ref_prev is None else x_ref_prev)
        >>> u = TwoValveController().motion_command(TwoValveGains(), at(1e-3), 1.0, 3e5, 4.428)
        >>> round(float(u), 3)
        3.028
        """
        e_x = obs.x_ref - obs.x
        v_cmd = gains.K_pos * e_x
        return (u_aux0 + d * gains.K_vel * (v_cmd - obs.v_hat) + d * gains.K_d * obs.a_hat
                + gains.K_ep * (self.p_ref - p_aux) / BAR)

    def volume_factors(self, x):
        """(V_A(x) / V_A(0), V_B(x) / V_B(0)) at position x [m] with `volume_scaling`, else
        (1, 1): the factors on the valve-command deviations of chamber A's and B's valve.

        Example: 150 mm towards chamber A's end its volume is less than half its mid-stroke
        value:

        >>> scaled = TwoValveController(volume_scaling=True)
        >>> [round(float(f), 2) for f in scaled.volume_factors(-0.15)]
        [0.43, 1.55]
        >>> TwoValveController().volume_factors(-0.15)
        (1.0, 1.0)
        """
        if not self.volume_scaling:
            return 1.0, 1.0
        (V_A, V_B), (V_A0, V_B0) = (chamber_volumes(position, self.chamber_geometry)
                                    for position in (x, 0.0))
        return V_A / V_A0, V_B / V_B0

    def _integrate(self, gains, integral, u, u_sat, p_aux, e_x, scale):
        rate = scale * gains.K_P * (self.p_ref - p_aux) / gains.Ti_P + (u_sat - u) / gains.Ta_P
        frozen = jnp.abs(e_x) < gains.freeze
        return jnp.where(frozen, integral, integral + self.sample_time * rate)

    def step(self, gains, state, obs):
        """One sample: returns the new state and the valve commands (u_A, u_B) [V].

        Example: a backward set-point step makes the backward pair active. With the pressures
        of the forward equilibrium, valve B (pressure) = 4.47 + K_P (3 - 2.8 bar) - K_pa
        (3 - 3.36 bar) = 4.47 + 0.4 + 0.72 V; valve A (motion) = 4.428 - 1.4 + K_ep 0.2 bar:

        >>> from servopneu_jax.control.observation import Observation
        >>> at = lambda x_ref, v_ref=0.0, x_ref_prev=None: Observation(
        ...     x=0.0, p_A=2.8e5, p_B=3e5, v_hat=0.0, a_hat=0.0, x_ref=x_ref, v_ref=v_ref,
        ...     x_ref_prev=x_ref if x_ref_prev is None else x_ref_prev)
        >>> controller = TwoValveController()
        >>> state, (u_A, u_B) = controller.step(TwoValveGains(), controller.init(),
        ...                                     at(-1e-3, x_ref_prev=0.0))
        >>> float(state.direction), round(float(u_A), 3), round(float(u_B), 3)
        (-1.0, 3.318, 5.59)
        """
        d = self.active_direction(state, obs)
        forward = d > 0
        e_x = obs.x_ref - obs.x
        scale_A, scale_B = self.volume_factors(obs.x)
        # forward pair: pressure on valve A (regulating p_B), motion on valve B
        rest_fwd = scale_A * self.pressure_terms(gains, obs, 1.0, obs.p_A, obs.p_B,
                                                 self.p_A0_fwd)
        u_A_pressure = state.integral_fwd + rest_fwd
        u_B_motion = saturate(self.u_B0_fwd + scale_B * (
            self.motion_command(gains, obs, 1.0, obs.p_B, self.u_B0_fwd) - self.u_B0_fwd))
        # backward pair: pressure on valve B (regulating p_A), motion on valve A
        rest_bwd = scale_B * self.pressure_terms(gains, obs, -1.0, obs.p_B, obs.p_A,
                                                 self.p_B0_bwd)
        u_B_pressure = state.integral_bwd + rest_bwd
        u_A_motion = saturate(self.u_A0_bwd + scale_A * (
            self.motion_command(gains, obs, -1.0, obs.p_A, self.u_A0_bwd) - self.u_A0_bwd))

        u_A_pressure_sat = saturate(u_A_pressure)
        u_B_pressure_sat = saturate(u_B_pressure)
        integral_fwd = self._integrate(gains, state.integral_fwd, u_A_pressure,
                                       u_A_pressure_sat, obs.p_B, e_x, scale_A)
        integral_bwd = self._integrate(gains, state.integral_bwd, u_B_pressure,
                                       u_B_pressure_sat, obs.p_A, e_x, scale_B)
        if self.bumpless:  # eq 3.18 for the inactive pressure controller
            integral_fwd = jnp.where(forward, integral_fwd, u_A_motion - rest_fwd)
            integral_bwd = jnp.where(forward, u_B_motion - rest_bwd, integral_bwd)
        u_A = jnp.where(forward, u_A_pressure_sat, u_A_motion)
        u_B = jnp.where(forward, u_B_motion, u_B_pressure_sat)
        new_state = TwoValveState(integral_fwd=integral_fwd, integral_bwd=integral_bwd, direction=d)
        return new_state, (u_A, u_B)

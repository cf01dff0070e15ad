"""Gain scheduling of the two-valve controller over position and payload (thesis ch. 5).

The chamber stiffness, and with it the loop the two-valve controller closes, changes along the
stroke (the volumes, eqs 2.103-2.110) and with the payload. Here five of its gains are smooth
functions of the set-point position x_ref and of an online mass estimate m_hat:

    g(x_ref, m_hat) = g_mid * r_x(xi) * r_m(mu),   xi = clip(x_ref / x_end, -1, 1),
    ln r_x(xi) = ln(g_xpos) xi (xi + 1) / 2 + ln(g_xneg) xi (xi - 1) / 2
    mu = clip(ln(m_hat / m_mid) / ln(m_heavy / m_mid), -1, 1),  ln r_m likewise from g_mheavy
    (mu = +1) and g_mlight (mu = -1), with m_mid = sqrt(m_light m_heavy)

for g in `SCHEDULED` = (K_P, K_pos, K_vel, K_d, K_ep): a quadratic in log gain through the
multipliers at the stroke ends (g_xneg at -x_end, g_xpos at +x_end) and at the light and heavy
payloads; all multipliers 1 is the plain two-valve controller. Log-quadratic keeps each gain's
sign and makes every multiplier a positive number, so the auto-tuning's log-gain
parameterisation (tune/loop.py) tunes them as it tunes any gain.

Decisions (settings of `ScheduledController`):
- the schedule reads the set-point, not the encoder: the schedule adds no loop of its own and
  the 5 um quantisation stays out of the gains;
- the payload comes from `MassEstimator` (recursive least squares during accelerations); the
  estimate is clipped to [m_light, m_heavy] for the schedule.
"""

import dataclasses

import equinox as eqx
import jax.numpy as jnp

from servopneu_jax.control.extended_gains import extended_gains, two_valve_part
from servopneu_jax.control.mass_estimator import MassEstimator, MassEstimatorState
from servopneu_jax.control.two_valve import TwoValveController, TwoValveState

SCHEDULED = ("K_P", "K_pos", "K_vel", "K_d", "K_ep")
KNOTS = ("xneg", "xpos", "mlight", "mheavy")
MULTIPLIER_NAMES = tuple(f"{gain}_{knot}" for gain in SCHEDULED for knot in KNOTS)

ScheduledGains = extended_gains(
    "ScheduledGains", __name__, {name: 1.0 for name in MULTIPLIER_NAMES},
    "The two-valve gains at mid-stroke and the middle payload (`TwoValveGains`) and the "
    "schedule's multipliers [-], `<gain>_xneg`, `<gain>_xpos`, `<gain>_mlight`, `<gain>_mheavy` "
    "for each gain of `SCHEDULED`.\n\n"
    "    Example (preset `scheduled universal`: the thesis's gains, every multiplier 1):\n\n"
    "    >>> from servopneu_jax.control.presets import preset_gains\n"
    "    >>> gains = preset_gains('scheduled')\n"
    "    >>> float(gains.K_pos), float(gains.K_pos_xneg), float(gains.K_vel_mheavy)\n"
    "    (35.0, 1.0, 1.0)\n")


def log_quadratic(s, at_minus, at_plus):
    """ln r(s) through ln r(-1) = ln at_minus, ln r(0) = 0, ln r(1) = ln at_plus (s in [-1, 1]).

    Example (a multiplier 0.5 at one end, 1 at the middle, 2 at the other: geometric between):

    >>> [round(float(jnp.exp(log_quadratic(s, 0.5, 2.0))), 3) for s in (-1.0, 0.0, 0.5, 1.0)]
    [0.5, 1.0, 1.414, 2.0]
    """
    return jnp.log(at_plus) * s * (s + 1.0) / 2.0 + jnp.log(at_minus) * s * (s - 1.0) / 2.0


class ScheduledState(eqx.Module):
    """The two-valve controller's state and the mass estimator's.

    Example:

    >>> state = ScheduledController().init()
    >>> float(state.direction), float(state.mass.theta[0])
    (1.0, 4.0)
    """

    two_valve: TwoValveState
    mass: MassEstimatorState

    @property
    def direction(self):
        """+1 forward, -1 backward (the two-valve controller's active pair)."""
        return self.two_valve.direction


class ScheduledController(eqx.Module):
    """**Fields:** `two_valve` the scheduled `TwoValveController` (its settings: strategy,
    feed-forward, bumpless); `estimator` the `MassEstimator`; `x_end` the schedule's stroke end
    [m]; `m_light`, `m_heavy` the payload range of the schedule [kg].

    Example: with every multiplier 1 the scheduled controller is the two-valve controller
    (here 1 mm short at the forward equilibrium: valve B at 4.428 - K_vel K_pos e = 3.028 V):

    >>> from servopneu_jax.control.observation import Observation
    >>> from servopneu_jax.control.presets import preset_gains
    >>> obs = Observation(x=0.0, p_A=2.8e5, p_B=3e5, v_hat=0.0, a_hat=0.0, x_ref=1e-3,
    ...                   v_ref=0.0, x_ref_prev=1e-3)
    >>> controller = ScheduledController()
    >>> _, (u_A, u_B) = controller.step(preset_gains("scheduled"), controller.init(), obs)
    >>> round(float(u_A), 3), round(float(u_B), 3)
    (4.4, 3.028)
    """

    two_valve: TwoValveController = TwoValveController()
    estimator: MassEstimator = MassEstimator()
    x_end: float = 0.185
    m_light: float = 2.0
    m_heavy: float = 8.0

    def init(self):
        """The controller state at rest: the two-valve controller's and the estimator's.

        Example:

        >>> float(ScheduledController().init().two_valve.integral_fwd)
        4.4
        """
        return ScheduledState(two_valve=self.two_valve.init(), mass=self.estimator.init())

    def rest_commands(self):
        """(u_A, u_B) [V] at rest: the two-valve controller's forward equilibrium (Table 2.4).

        Example:

        >>> [float(u) for u in ScheduledController().rest_commands()]
        [4.4, 4.428]
        """
        return self.two_valve.rest_commands()

    def mass_estimate(self, state):
        """m_hat [kg], clipped to the schedule's payload range.

        Example (the estimator's first guess, 4 kg, inside 2-8 kg):

        >>> controller = ScheduledController()
        >>> float(controller.mass_estimate(controller.init()))
        4.0
        """
        return jnp.clip(state.mass.theta[0], self.m_light, self.m_heavy)

    def scheduled_gains(self, gains, x_ref, m_hat):
        """The `TwoValveGains` at set-point x_ref [m] and mass estimate m_hat [kg].

        Example: K_pos doubled at the positive stroke end, halved for the heavy payload; at
        x_end and 8 kg the two cancel, at mid-stroke and 4 kg (= sqrt(2 x 8)) neither acts:

        >>> import dataclasses
        >>> from servopneu_jax.control.presets import preset_gains
        >>> gains = dataclasses.replace(preset_gains("scheduled"), K_pos_xpos=2.0,
        ...                             K_pos_mheavy=0.5)
        >>> controller = ScheduledController()
        >>> [round(float(controller.scheduled_gains(gains, x, m).K_pos), 3)
        ...  for x, m in ((0.185, 8.0), (0.185, 4.0), (0.0, 4.0))]
        [35.0, 70.0, 35.0]
        """
        xi = jnp.clip(x_ref / self.x_end, -1.0, 1.0)
        m_mid = (self.m_light * self.m_heavy) ** 0.5
        mu = jnp.clip(jnp.log(m_hat / m_mid) / jnp.log(self.m_heavy / m_mid), -1.0, 1.0)
        base = two_valve_part(gains)
        values = {}
        for name in SCHEDULED:
            factor = (log_quadratic(xi, getattr(gains, f"{name}_xneg"),
                                    getattr(gains, f"{name}_xpos"))
                      + log_quadratic(mu, getattr(gains, f"{name}_mlight"),
                                      getattr(gains, f"{name}_mheavy")))
            values[name] = getattr(base, name) * jnp.exp(factor)
        return dataclasses.replace(base, **values)

    def step(self, gains, state, obs):
        """One sample: the schedule at this sample's set-point and the current mass estimate,
        the two-valve step with those gains, then the estimator's update. Returns the new state
        and the valve commands (u_A, u_B) [V].

        Example (the reference stands still 1 mm ahead; the mass estimate stays at its first
        guess, since the piston does not accelerate):

        >>> from servopneu_jax.control.observation import Observation
        >>> from servopneu_jax.control.presets import preset_gains
        >>> obs = Observation(x=0.0, p_A=2.8e5, p_B=3e5, v_hat=0.0, a_hat=0.0, x_ref=1e-3,
        ...                   v_ref=0.0, x_ref_prev=1e-3)
        >>> controller = ScheduledController()
        >>> state, _ = controller.step(preset_gains("scheduled"), controller.init(), obs)
        >>> float(controller.mass_estimate(state))
        4.0
        """
        local = self.scheduled_gains(gains, obs.x_ref, self.mass_estimate(state))
        two_valve, commands = self.two_valve.step(local, state.two_valve, obs)
        mass = self.estimator.update(state.mass, obs.p_A, obs.p_B, obs.v_hat, obs.a_hat)
        return ScheduledState(two_valve=two_valve, mass=mass), commands

"""Online estimate of the moving mass from the pressures and the Kalman acceleration.

The piston's equation of motion (eq 2.5, with friction reduced to two terms)

    p_A A_A - p_B A_B - p_atm A_h = m a + c v + F_c tanh(v / v_0)

is linear in theta = (m, c, F_c): the mass, a viscous and a Coulomb-like friction term that
keep friction out of the mass estimate. Recursive least squares with exponential forgetting
(Ljung, System Identification, eqs 11.63) on the regressor phi = (a_hat, v_hat,
tanh(v_hat / v_0)) and y = the pneumatic force from the pressure readings, both low-passed:

    k = P phi / (lambda + phi' P phi);  theta += k (y - phi' theta);  P = (P - k phi' P) / lambda

Both sides of the regression pass through the same first-order low-pass (20 Hz): the Kalman
acceleration lags the true one by about 6 ms and the pressure readings by 1.6 ms (their 100 Hz
filter, eq 2.125); a common filter leaves the linear relation intact and makes the differential
lag small against the filtered signals' time scale. Measured (RLS as here, thesis route, seed 0;
tests/test_scheduled.py checks the ordering): true 2 / 4 / 8 kg give 1.54 / 4.06 / 7.93 kg at
the end of the route (1.39 / 4.00 / 7.92 after its first quarter); without the filter and the
speed condition, 1.09 / 2.27 / 7.02 kg. At 2 kg the stick-slip moves faster than the Kalman
filter follows and the estimate stays about 25 % low; the schedule is tuned on the estimate,
so what it needs is an estimate that grows with the mass, which it does.

The update runs only while |a_f| >= `min_acceleration` and |v_f| >= `min_speed` (the mass
is visible only while the piston accelerates; at standstill the regressor is noise and
forgetting would blow P up: conditional updating; below ~0.03 m/s the Stribeck hump, which the
three terms do not model, correlates with the acceleration). The estimate serves gain
scheduling (`control/scheduled.py`).
"""

import equinox as eqx
import jax.numpy as jnp

from servopneu_jax.control.observation import CYLINDER, measured_pneumatic_force


class MassEstimatorState(eqx.Module):
    """`theta` = (m [kg], c [N s/m], F_c [N]); `covariance` P, (3, 3); `filtered` the
    low-passed (phi, y), (4,).

    Example (before any data: the first guess and the prior's variances):

    >>> state = MassEstimator().init()
    >>> [float(v) for v in state.theta], [float(v) for v in state.covariance.diagonal()]
    ([4.0, 0.0, 0.0], [16.0, 40000.0, 2500.0])
    """

    theta: jnp.ndarray
    covariance: jnp.ndarray
    filtered: jnp.ndarray


class MassEstimator(eqx.Module):
    """**Fields:** `m_start` the first guess [kg]; `start_sd` = prior standard deviations of
    (m [kg], c [N s/m], F_c [N]); `forgetting` lambda per sample; `min_acceleration` [m/s^2]
    and `min_speed` [m/s] (the update's conditions); `v_0` the Coulomb term's smoothing speed [m/s]; `cutoff_hz` the common low-pass of
    regressor and force [Hz]; `sample_time` [s]; `cylinder` (A_A, A_B, A_h [m^2], p_atm [Pa]),
    what the controller knows from the data sheet (`observation.CYLINDER`).

    Example: a piston oscillating at 2 Hz (|v| up to 0.63 m/s, |a| up to 7.9 m/s^2) whose
    pressure force is exactly 6 kg x a + 50 N s/m x v + 20 N tanh(v / v_0): after 2 s the
    estimate is theta = (6 kg, 50 N s/m, 20 N):

    >>> import jax
    >>> from servopneu_jax.control.observation import CYLINDER
    >>> A_A, A_B, A_h, p_atm = CYLINDER
    >>> estimator = MassEstimator()
    >>> t = jnp.arange(2000) * 1e-3
    >>> v, a = 0.63 * jnp.cos(4 * jnp.pi * t), -7.9 * jnp.sin(4 * jnp.pi * t)
    >>> force = 6.0 * a + 50.0 * v + 20.0 * jnp.tanh(v / estimator.v_0)
    >>> p_A = (force + p_atm * A_h + 3e5 * A_B) / A_A  # eq 2.5 with p_B = 3 bar
    >>> def sample(state, k):
    ...     return estimator.update(state, p_A[k], 3e5, v[k], a[k]), None
    >>> state, _ = jax.lax.scan(sample, estimator.init(), jnp.arange(2000))
    >>> [round(float(value), 1) for value in state.theta]
    [6.0, 50.0, 20.0]
    """

    m_start: float = 4.0
    start_sd: tuple = (4.0, 200.0, 50.0)
    forgetting: float = 0.9995
    min_acceleration: float = 0.5
    min_speed: float = 0.03
    v_0: float = 0.01
    cutoff_hz: float = 20.0
    sample_time: float = 1e-3
    cylinder: tuple = CYLINDER

    def init(self):
        """The estimator state before any data: theta = (m_start, 0, 0), P from `start_sd`.

        Example:

        >>> float(MassEstimator(m_start=5.0).init().theta[0])
        5.0
        """
        return MassEstimatorState(theta=jnp.asarray([self.m_start, 0.0, 0.0]),
                                  covariance=jnp.diag(jnp.square(jnp.asarray(self.start_sd))),
                                  filtered=jnp.zeros(4))

    def update(self, state, p_A, p_B, v_hat, a_hat):
        """One sample of the conditional RLS update; returns the new state.

        Example: at standstill the regressor carries no information and nothing is updated:

        >>> estimator = MassEstimator()
        >>> state = estimator.update(estimator.init(), 3e5, 3e5, 0.0, 0.0)
        >>> float(state.theta[0])
        4.0
        """
        pole = jnp.exp(-2.0 * jnp.pi * self.cutoff_hz * self.sample_time)
        raw = jnp.stack([a_hat, v_hat, jnp.tanh(v_hat / self.v_0), measured_pneumatic_force(p_A, p_B, self.cylinder)])
        filtered = pole * state.filtered + (1.0 - pole) * raw
        phi, y = filtered[:3], filtered[3]
        P = state.covariance
        P_phi = P @ phi
        gain = P_phi / (self.forgetting + phi @ P_phi)
        theta = state.theta + gain * (y - phi @ state.theta)
        covariance = (P - jnp.outer(gain, P_phi)) / self.forgetting
        excited = (jnp.abs(phi[0]) >= self.min_acceleration) & (jnp.abs(phi[1]) >= self.min_speed)
        return MassEstimatorState(theta=jnp.where(excited, theta, state.theta),
                                  covariance=jnp.where(excited, covariance, P), filtered=filtered)

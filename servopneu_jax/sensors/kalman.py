"""The 3-state Kalman filter of eqs 3.5-3.15: position, velocity and acceleration from the encoder.

Model (eqs 3.10-3.13): constant acceleration, x_t = A x_t-1 with
A = [[1, T, T^2/2], [0, 1, T], [0, 0, 1]], B = 0, C = [1, 0, 0].

The thesis takes Q and R from Carneiro and Almeida (2016) without printing them. Decided here:
- R = Delta^2 / 12 [m^2], the variance of the encoder's rounding error (Delta = 5 um).
- Q = q_j * [[T^5/20, T^4/8, T^3/6], [T^4/8, T^3/3, T^2/2], [T^3/6, T^2/2, T]], the
  covariance of a white-jerk process of spectral density q_j [m^2/s^5] integrated over one
  sample (the standard discretisation of the constant-acceleration model). q_j = 10 m^2/s^5:
  a thesis S-curve of 150 mm in 0.6 s has a peak jerk of 42 m/s^3, and q_j = 10 puts the
  estimator's poles at 65 Hz, well above the motion loop and below the 500 Hz Nyquist limit;
  its steady-state standard deviations are 1.6 um, 0.76 mm/s and 0.23 m/s^2.
Both are fields, so they can be changed, vmapped and differentiated.

Two modes: `steady_state=True` (the thesis's choice, eq 3.15: the gain K_ss from the discrete
algebraic Riccati equation 3.14, solved by the structured doubling algorithm), or the
time-varying filter of eqs 3.5-3.9 (Joseph form) started from `initial_std`.
"""

import equinox as eqx
import jax
import jax.numpy as jnp

from servopneu_jax.sensors.measurement import ENCODER_RESOLUTION

_DOUBLING_STEPS = 40


def transition_matrix(T):
    """A of eq 3.11 for sample time T [s].

    The state is (x, v, a): constant acceleration over one sample.

    Example:

    >>> transition_matrix(1e-3).tolist()
    [[1.0, 0.001, 5e-07], [0.0, 1.0, 0.001], [0.0, 0.0, 1.0]]
    """
    return jnp.array([[1.0, T, 0.5 * T * T], [0.0, 1.0, T], [0.0, 0.0, 1.0]])


def white_jerk_covariance(jerk_psd, T):
    """Q: covariance of one sample of a white-jerk process of spectral density jerk_psd.

    Q = q [[T^5/20, T^4/8, T^3/6], [T^4/8, T^3/3, T^2/2], [T^3/6, T^2/2, T]] for the state
    (x, v, a) of eq 3.11, q [m^2/s^5].

    Example (the acceleration row at q = 1, T = 1 ms):

    >>> [f"{value:.3g}" for value in white_jerk_covariance(1.0, 1e-3)[2].tolist()]
    ['1.67e-10', '5e-07', '0.001']
    """
    return jerk_psd * jnp.array([
        [T**5 / 20.0, T**4 / 8.0, T**3 / 6.0],
        [T**4 / 8.0, T**3 / 3.0, T**2 / 2.0],
        [T**3 / 6.0, T**2 / 2.0, T],
    ])


def solve_filter_riccati(A, C, Q, R):
    """P of the filter Riccati equation 3.14, P = A P A^T - A P C^T (C P C^T + R)^-1 C P A^T + Q.

    Structured doubling (Chu et al. 2004) on the dual control form: each step squares the
    convergence factor, so 40 steps reach machine precision for any stabilisable case here.
    Returns the a-priori (predicted) steady-state covariance.

    Example (the default filter's P satisfies eq 3.14 to rounding, relative to its largest
    entry, the acceleration variance 0.054 m^2/s^4; measured 1.3e-16):

    >>> A, C, Q, R = KalmanEstimator().matrices()
    >>> P = solve_filter_riccati(A, C, Q, R)
    >>> residual = A @ P @ A.T - A @ P @ C.T @ jnp.linalg.inv(C @ P @ C.T + R) @ C @ P @ A.T + Q - P
    >>> bool(jnp.max(jnp.abs(residual)) < 1e-14 * jnp.max(jnp.abs(P)))
    True
    """
    eye = jnp.eye(A.shape[0])

    def doubling_step(_, matrices):
        A_k, G_k, H_k = matrices
        W = eye + G_k @ H_k
        W_inv_A = jnp.linalg.solve(W, A_k)
        W_inv_G = jnp.linalg.solve(W, G_k)
        return (A_k @ W_inv_A, G_k + A_k @ W_inv_G @ A_k.T, H_k + A_k.T @ H_k @ W_inv_A)

    # a loop, not 40 unrolled copies: every closed loop's program holds this solve, and the
    # unrolled form was 41 LU factorisations and 160 triangular solves to compile each time
    start = (A.T, C.T @ jnp.linalg.solve(R, C), Q)
    _, _, H = jax.lax.fori_loop(0, _DOUBLING_STEPS, doubling_step, start)
    return 0.5 * (H + H.T)


class EstimatorState(eqx.Module):
    """`mean` the corrected estimate (x [m], v [m/s], a [m/s^2]); `covariance` (3, 3) the
    corrected covariance of the time-varying filter, or the constant predicted P_ss of eq 3.14
    in the steady-state mode; `gain` the last Kalman gain (3,) (constant, K_ss, in the
    steady-state mode: solved once in `init`, not every sample).

    Example (the time-varying filter starts from `initial_std`):

    >>> state = KalmanEstimator(steady_state=False).init(0.0)
    >>> state.gain.tolist(), [float(f"{v:.3g}") for v in state.covariance.diagonal()]
    ([0.0, 0.0, 0.0], [2.5e-11, 0.0001, 1.0])
    """

    mean: jnp.ndarray
    covariance: jnp.ndarray
    gain: jnp.ndarray


class KalmanEstimator(eqx.Module):
    """Position, velocity and acceleration from the encoder (eqs 3.5-3.15).

    **Fields:** `jerk_psd` q_j [m^2/s^5]; `position_variance` R [m^2]; `initial_std` the
    standard deviations of (x, v, a) at the start, for the time-varying filter;
    `steady_state` (static); `sample_time` [s] (static).

    Example: following an encoder ramp of 0.1 m/s for 0.3 s, the estimate has the ramp's
    velocity and no acceleration:

    >>> estimator = KalmanEstimator()
    >>> state = estimator.init(0.0)
    >>> for k in range(1, 301):
    ...     state = estimator.step(state, 0.1 * k * 1e-3)
    >>> [round(float(m), 6) for m in state.mean]
    [0.03, 0.1, -0.0]
    """

    jerk_psd: jnp.ndarray = 10.0
    position_variance: jnp.ndarray = ENCODER_RESOLUTION**2 / 12.0
    initial_std: tuple = (ENCODER_RESOLUTION, 0.01, 1.0)
    steady_state: bool = eqx.field(static=True, default=True)
    sample_time: float = eqx.field(static=True, default=1e-3)

    def matrices(self):
        """(A, C, Q, R) of eqs 3.11, 3.13 and the Q, R decided above.

        Example (R is the encoder's quantisation variance q^2 / 12):

        >>> A, C, Q, R = KalmanEstimator().matrices()
        >>> A.shape, C.tolist(), float(R[0, 0]) == 5e-6**2 / 12
        ((3, 3), [[1.0, 0.0, 0.0]], True)
        """
        T = self.sample_time
        A = transition_matrix(T)
        C = jnp.array([[1.0, 0.0, 0.0]])
        Q = white_jerk_covariance(jnp.asarray(self.jerk_psd), T)
        R = jnp.reshape(jnp.asarray(self.position_variance), (1, 1))
        return A, C, Q, R

    def steady_state_gain(self):
        """K_ss of eq 3.15, shape (3,), and the predicted steady-state covariance P_ss.

        Example (the defaults' gain on position, velocity and acceleration):

        >>> K, P = KalmanEstimator().steady_state_gain()
        >>> [float(f"{k:.4g}") for k in K]
        [0.5602, 226.9, 45950.0]
        """
        A, C, Q, R = self.matrices()
        P = solve_filter_riccati(A, C, Q, R)
        K = P @ C.T / (C @ P @ C.T + R)
        return K[:, 0], P

    def init(self, x_measured):
        """State before the first sample: at rest at the measured position.

        Example:

        >>> KalmanEstimator().init(0.01).mean.tolist()
        [0.01, 0.0, 0.0]
        """
        x_measured = jnp.asarray(x_measured)
        mean = jnp.stack([x_measured, 0.0 * x_measured, 0.0 * x_measured])
        if self.steady_state:
            K, P = self.steady_state_gain()
            return EstimatorState(mean=mean, covariance=P, gain=K)
        std = jnp.asarray(self.initial_std, dtype=mean.dtype)
        return EstimatorState(mean=mean, covariance=jnp.diag(std**2), gain=jnp.zeros(3))

    def step(self, state, x_measured):
        """Predict (eqs 3.5, 3.6) and correct with the new encoder reading (eqs 3.7-3.9).

        Example: one count read from rest moves the position estimate by K_ss[0] of it:

        >>> estimator = KalmanEstimator()
        >>> state = estimator.step(estimator.init(0.0), 5e-6)
        >>> round(float(state.mean[0]) / 5e-6, 4)
        0.5602
        """
        A, C, Q, R = self.matrices()
        predicted = A @ state.mean
        innovation = x_measured - predicted[0]
        if self.steady_state:
            return EstimatorState(mean=predicted + state.gain * innovation,
                                  covariance=state.covariance, gain=state.gain)
        P_pred = A @ state.covariance @ A.T + Q
        K = (P_pred @ C.T / (C @ P_pred @ C.T + R))[:, 0]
        I_KC = jnp.eye(3) - jnp.outer(K, C[0])
        P = I_KC @ P_pred @ I_KC.T + R[0, 0] * jnp.outer(K, K)
        return EstimatorState(mean=predicted + K * innovation, covariance=P, gain=K)

"""State feedback on the linearised plant, both valves as two independent inputs (thesis ch. 5).

The thesis names state feedback as the next step and had no time for it. This controller
uses the freedom that two valves give: the linearised 4th-order model (eqs 2.103-2.110,
`plant.equilibrium.linearise`) has two inputs, u_A and u_B, which move the pressure
difference (the force) and the pressure level (the stiffness) independently, and one gain
matrix sets both. With the error state

    z = [x - x_ref, v_hat - v_ref, p_A - p_A0, p_B - p_B0, xi],   xi = sum_k T (x_k - x_ref,k)

(encoder position, Kalman velocity, filtered pressure readings, the integrated position
error), the commands are

    u_A = u_A0 + F_A v_ref - K_A . z,   u_B = u_B0 + F_B v_ref - K_B . z,

with F the velocity feed-forward that keeps both pressures constant at constant speed
(`velocity_feedforward`), saturated to 0-10 V, about the forward equilibrium of Table 2.4
(u_A0 = 4.4 V, u_B0 = 4.428 V, and its rest pressures p_A0, p_B0). Friction at standstill
is left to the integral state; it runs only while the reference stands still (a move's lag
would wind it up), and is frozen while |x_ref - x| < `freeze` (so that a piston stuck within
the band is not pushed through the stiction again, which would hunt) and while a command
saturates (anti-windup by conditional integration).

`lqr_gains` designs K by discrete LQR on the linearisation at mid-stroke, zero-order-hold
discretised at 1 kHz and augmented with the integral state, with Bryson-style weights
(`LQRWeights`: the acceptable size of each penalised quantity). The operating point travels
with the gains (it is part of the design). The Kalman filter's and the 100 Hz pressure
filters' dynamics are not in the design but in its check: `closed_loop_matrix` assembles the
whole sampled linear loop with them. Measured performance and what limits it:
tuning/state_feedback/design.md; friction at standstill is handled by `fine_positioning.py`.
"""

import equinox as eqx
import jax
import jax.numpy as jnp

from servopneu_jax.control.observation import saturate
from servopneu_jax.sensors.kalman import solve_filter_riccati

GAIN_STATES = ("x", "v", "pA", "pB", "i")
OPERATING_COMMANDS = (4.4, 4.428)  # [V] Table 2.4, the forward equilibrium


class StateFeedbackGains(eqx.Module):
    """Rows K_A, K_B of the gain matrix and the integrator freeze zone.

    **Fields:** `K_A_x`, `K_B_x` [V/m]; `K_A_v`, `K_B_v` [V s/m]; `K_A_pA`, `K_A_pB`, `K_B_pA`,
    `K_B_pB` [V/Pa]; `K_A_i`, `K_B_i` [V/(m s)]; `F_A_v`, `F_B_v` the velocity feed-forward
    [V s/m]; `freeze` [m] (half-width); the operating point `u_A0`, `u_B0` [V], `p_A0`,
    `p_B0` [Pa].

    Example (the LQR design of the `lqr` preset: a position error opens the valves in
    opposite senses):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> gains = lqr_gains(thesis_params())
    >>> round(float(gains.K_A_x)), round(float(gains.K_B_x))
    (2523, -2198)
    """

    K_A_x: jnp.ndarray
    K_A_v: jnp.ndarray
    K_A_pA: jnp.ndarray
    K_A_pB: jnp.ndarray
    K_A_i: jnp.ndarray
    K_B_x: jnp.ndarray
    K_B_v: jnp.ndarray
    K_B_pA: jnp.ndarray
    K_B_pB: jnp.ndarray
    K_B_i: jnp.ndarray
    F_A_v: jnp.ndarray
    F_B_v: jnp.ndarray
    freeze: jnp.ndarray
    u_A0: jnp.ndarray
    u_B0: jnp.ndarray
    p_A0: jnp.ndarray
    p_B0: jnp.ndarray

    def matrix(self):
        """K, shape (2, 5): rows u_A, u_B; columns x, v, p_A, p_B, xi.

        Example:

        >>> K = gains_from_matrix(jnp.arange(10.0).reshape(2, 5), (0.0, 0.0), 1e-5, (4.4, 4.428),
        ...                       (2.75e5, 3.0e5)).matrix()
        >>> K.shape, float(K[1, 0])
        ((2, 5), 5.0)
        """
        return jnp.stack([jnp.stack([getattr(self, f"K_{valve}_{s}") for s in GAIN_STATES])
                          for valve in ("A", "B")])


def gains_from_matrix(K, feedforward, freeze, u0, p0):
    """`StateFeedbackGains` from a (2, 5) matrix, the velocity feed-forward (2,) [V s/m], the
    freeze half-width [m] and the operating point u0 (2,) [V], p0 (2,) [Pa].

    Example (a round trip through the matrix):

    >>> K = jnp.arange(10.0).reshape(2, 5)
    >>> gains = gains_from_matrix(K, (2.5, -2.7), 1e-5, (4.4, 4.428), (2.75e5, 3.0e5))
    >>> bool(jnp.all(gains.matrix() == K)), float(gains.K_B_x), float(gains.F_B_v)
    (True, 5.0, -2.7)
    """
    entries = {f"K_{valve}_{s}": K[r, c]
               for r, valve in enumerate(("A", "B")) for c, s in enumerate(GAIN_STATES)}
    entries.update(F_A_v=feedforward[0], F_B_v=feedforward[1], freeze=freeze, u_A0=u0[0],
                   u_B0=u0[1], p_A0=p0[0], p_B0=p0[1])
    return StateFeedbackGains(**{k: jnp.asarray(v, dtype=float) for k, v in entries.items()})


class StateFeedbackState(eqx.Module):
    """`integral` xi [m s]; `direction` +1 while u_A >= u_B - offset (for plots only).

    Example:

    >>> state = StateFeedbackController().init()
    >>> float(state.integral), float(state.direction)
    (0.0, 1.0)
    """

    integral: jnp.ndarray
    direction: jnp.ndarray


class StateFeedbackController(eqx.Module):
    """**Fields:** `sample_time` [s] (static); the operating point is in the gains.

    Example: 1 mm short at the operating point with position gains K_A_x = 2500 V/m,
    K_B_x = -2200 V/m (about the `lqr` design's): u = u0 - K z with z = (-1 mm, 0, 0, 0, 0),
    u_A = 4.4 + 2.5 V, u_B = 4.428 - 2.2 V:

    >>> from servopneu_jax.control.observation import Observation
    >>> K = jnp.zeros((2, 5)).at[:, 0].set(jnp.array([2500.0, -2200.0]))
    >>> gains = gains_from_matrix(K, (0.0, 0.0), 1e-5, (4.4, 4.428), (2.75e5, 3.0e5))
    >>> obs = Observation(x=0.0, p_A=2.75e5, p_B=3.0e5, v_hat=0.0, a_hat=0.0, x_ref=1e-3,
    ...                   v_ref=0.0, x_ref_prev=1e-3)
    >>> controller = StateFeedbackController()
    >>> _, (u_A, u_B) = controller.step(gains, controller.init(), obs)
    >>> round(float(u_A), 3), round(float(u_B), 3)
    (6.9, 2.228)
    """

    sample_time: float = eqx.field(static=True, default=1e-3)

    def init(self):
        """The controller state at rest (integral zero).

        Example:

        >>> float(StateFeedbackController().init().integral)
        0.0
        """
        return StateFeedbackState(integral=jnp.asarray(0.0), direction=jnp.asarray(1.0))

    def rest_commands(self):
        """The commands the plant starts at rest under: Table 2.4's forward equilibrium (the
        preset's operating point).

        Example:

        >>> [float(u) for u in StateFeedbackController().rest_commands()]
        [4.4, 4.428]
        """
        return jnp.asarray(OPERATING_COMMANDS[0]), jnp.asarray(OPERATING_COMMANDS[1])

    def step(self, gains, state, obs):
        """One sample: returns the new state and the valve commands (u_A, u_B) [V].

        Example: the integral runs only while the reference stands still and |e| >= `freeze`
        (here 1 mm short for one sample: xi = T e = 1e-3 s x -1e-3 m):

        >>> from servopneu_jax.control.observation import Observation
        >>> gains = gains_from_matrix(jnp.zeros((2, 5)), (0.0, 0.0), 1e-5, (4.4, 4.428),
        ...                           (2.75e5, 3.0e5))
        >>> obs = Observation(x=0.0, p_A=2.75e5, p_B=3.0e5, v_hat=0.0, a_hat=0.0, x_ref=1e-3,
        ...                   v_ref=0.0, x_ref_prev=1e-3)
        >>> controller = StateFeedbackController()
        >>> state, _ = controller.step(gains, controller.init(), obs)
        >>> float(state.integral)
        -1e-06
        """
        error = obs.x - obs.x_ref
        z = jnp.stack([error, obs.v_hat - obs.v_ref, obs.p_A - gains.p_A0, obs.p_B - gains.p_B0,
                       state.integral])
        feedforward = jnp.stack([gains.F_A_v, gains.F_B_v]) * obs.v_ref
        u_A, u_B = jnp.stack([gains.u_A0, gains.u_B0]) + feedforward - gains.matrix() @ z
        u_A_sat, u_B_sat = saturate(u_A), saturate(u_B)
        hold = (jnp.abs(error) < gains.freeze) | (u_A_sat != u_A) | (u_B_sat != u_B) | (
            obs.v_ref != 0.0)
        integral = jnp.where(hold, state.integral, state.integral + self.sample_time * error)
        direction = jnp.where(u_A - gains.u_A0 >= u_B - gains.u_B0, 1.0, -1.0)
        return StateFeedbackState(integral=integral, direction=direction), (u_A_sat, u_B_sat)


class LQRWeights(eqx.Module):
    """Bryson-style LQR weights: the acceptable size of each penalised quantity.

    **Fields:** `x` [m], `v` [m/s], `force` [N] (the pneumatic force's deviation, p_A A_A -
    p_B A_B about the operating point), `level` [Pa] (the mean chamber pressure's deviation:
    the stiffness), `i` [m s] (the integral), `u` [V] (both commands). The two inputs let
    force and level be weighted apart: the force must move freely to accelerate and to hold
    against friction, the level is kept near the operating point.

    Example (the `lqr` preset's weights):

    >>> weights = LQRWeights()
    >>> float(weights.x), float(weights.force), float(weights.u)
    (0.0003, 100.0, 1.0)
    """

    x: jnp.ndarray = 3e-4
    v: jnp.ndarray = 0.05
    force: jnp.ndarray = 100.0
    level: jnp.ndarray = 0.3e5
    i: jnp.ndarray = 1e-4
    u: jnp.ndarray = 1.0


def discretise(A, B, T):
    """Zero-order-hold discretisation (A_d, B_d) at sample time T [s] (matrix exponential).

    Example (an integrator: A_d = 1, B_d = T):

    >>> A_d, B_d = discretise(jnp.zeros((1, 1)), jnp.ones((1, 1)), 1e-3)
    >>> float(A_d[0, 0]), float(B_d[0, 0])
    (1.0, 0.001)
    """
    n, m = A.shape[0], B.shape[1]
    block = jnp.zeros((n + m, n + m)).at[:n, :n].set(A).at[:n, n:].set(B)
    exponential = jax.scipy.linalg.expm(block * T)
    return exponential[:n, :n], exponential[:n, n:]


def augmented_model(linearisation, T):
    """(A, B) of the sampled plant (x, v, p_A, p_B) plus xi_k+1 = xi_k + T x_k.

    Example:

    >>> from servopneu_jax.plant.equilibrium import linearise
    >>> from servopneu_jax.plant.params import thesis_params
    >>> A, B = augmented_model(linearise(thesis_params(), u0=OPERATING_COMMANDS), 1e-3)
    >>> A.shape, B.shape, float(A[4, 0]), float(A[4, 4])
    ((5, 5), (5, 2), 0.001, 1.0)
    """
    A_d, B_d = discretise(linearisation.A, linearisation.B, T)
    A = jnp.zeros((5, 5)).at[:4, :4].set(A_d).at[4, 0].set(T).at[4, 4].set(1.0)
    B = jnp.zeros((5, 2)).at[:4, :].set(B_d)
    return A, B


def lqr_matrix(A, B, weights, areas):
    """Discrete LQR gain K (u = -K z) for the augmented model and the weights; `areas`
    (A_A, A_B) [m^2] map the pressures to force and level.

    Example: the sampled loop A - B K it designs is stable (spectral radius below 1):

    >>> from servopneu_jax.plant.equilibrium import linearise
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> A, B = augmented_model(linearise(params, u0=OPERATING_COMMANDS), 1e-3)
    >>> K = lqr_matrix(A, B, LQRWeights(), (params.geometry.A_A, params.geometry.A_B))
    >>> K.shape, round(float(spectral_radius(A - B @ K)), 4)
    ((2, 5), 0.997)
    """
    A_A, A_B = areas
    penalised = jnp.array([[1.0, 0.0, 0.0, 0.0, 0.0],
                           [0.0, 1.0, 0.0, 0.0, 0.0],
                           [0.0, 0.0, A_A, -A_B, 0.0],
                           [0.0, 0.0, 0.5, 0.5, 0.0],
                           [0.0, 0.0, 0.0, 0.0, 1.0]])
    scales = jnp.stack([weights.x, weights.v, weights.force, weights.level, weights.i])
    Q = penalised.T @ jnp.diag(1.0 / jnp.square(scales)) @ penalised
    R = jnp.eye(B.shape[1]) / jnp.square(weights.u)
    P = solve_filter_riccati(A.T, B.T, Q, R)  # the control Riccati equation is the dual
    return jnp.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)


def lqr_gains(params, weights=None, freeze=1e-5, x=0.0, T=1e-3):
    """`StateFeedbackGains` by LQR on the linearisation at position x [m] about Table 2.4's
    forward equilibrium (module docstring); the default weights are the `lqr` preset's.

    Example (the design's operating point travels with the gains):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> gains = lqr_gains(thesis_params())
    >>> float(gains.u_A0), round(float(gains.p_A0)), round(float(gains.p_B0))
    (4.4, 275487, 301386)
    """
    from servopneu_jax.plant.equilibrium import linearise

    weights = LQRWeights() if weights is None else weights
    linearisation = linearise(params, x=x, u0=OPERATING_COMMANDS)
    A, B = augmented_model(linearisation, T)
    K = lqr_matrix(A, B, weights, (params.geometry.A_A, params.geometry.A_B))
    return gains_from_matrix(K, velocity_feedforward(linearisation), freeze,
                             OPERATING_COMMANDS, linearisation.p0)


def velocity_feedforward(linearisation):
    """[V s/m] per valve: the command change that holds both pressures constant while the
    piston moves at constant speed (rows p_A, p_B of the linearisation with dp/dt = 0).

    Example: moving forward, valve A must fill faster and valve B vent faster:

    >>> from servopneu_jax.plant.equilibrium import linearise
    >>> from servopneu_jax.plant.params import thesis_params
    >>> F = velocity_feedforward(linearise(thesis_params(), u0=OPERATING_COMMANDS))
    >>> [round(float(f), 3) for f in F]
    [2.563, -2.668]
    """
    A, B = linearisation.A, linearisation.B
    return jnp.stack([-A[2, 1] / B[2, 0], -A[3, 1] / B[3, 1]])


def closed_loop_matrix(linearisation, gains, estimator, sensors, T=1e-3):
    """The whole sampled linear loop, z_k+1 = M z_k, about the operating point (regulation,
    x_ref = 0; saturation, quantisation, noise and the freeze zone left out).

    State z_k = (x, v, p_A, p_B of the plant at t_k; the two pressure filters' outputs y_k;
    the Kalman filter's previous posterior m_k-1 (x, v, a); the integral xi_k): 10 states. At
    sample k the filter reads x_k, m_k = (I - K_f C) A_f m_k-1 + K_f x_k; the controller uses
    x_k, the estimated velocity m_k[1], the readings y_k and xi_k; then the plant, the filters
    (y_k+1 = a y_k + (1 - a) p_k, eq 2.125) and the integral advance. The estimator and the
    pressure filters are what the LQR design leaves out; `spectral_radius(M)` < 1 says the
    loop with them is still stable (tests/test_state_feedback.py).

    Example (the `lqr` design with the default Kalman filter and pressure filters):

    >>> from servopneu_jax.plant.equilibrium import linearise
    >>> from servopneu_jax.plant.params import thesis_params
    >>> from servopneu_jax.sensors.kalman import KalmanEstimator
    >>> from servopneu_jax.sensors.measurement import Sensors
    >>> params = thesis_params()
    >>> M = closed_loop_matrix(linearise(params, u0=OPERATING_COMMANDS), lqr_gains(params),
    ...                        KalmanEstimator(), Sensors())
    >>> M.shape, bool(spectral_radius(M) < 1.0)
    ((10, 10), True)
    """
    A_d, B_d = discretise(linearisation.A, linearisation.B, T)
    A_f, C_f, _, _ = estimator.matrices()
    K_f, _ = estimator.steady_state_gain()
    a = sensors.filter_pole(T)
    K = gains.matrix()
    posterior = (jnp.eye(3) - jnp.outer(K_f, C_f[0])) @ A_f  # m_k from m_k-1
    # m_k = posterior m_k-1 + K_f x_k; the controller's inputs as rows over z_k
    n = 10
    plant, filt, est, integ = slice(0, 4), slice(4, 6), slice(6, 9), 9
    m_now = jnp.zeros((3, n)).at[:, est].set(posterior).at[:, 0].add(K_f)
    measured = jnp.zeros((5, n)).at[0, 0].set(1.0).at[1].set(m_now[1]) \
        .at[2, 4].set(1.0).at[3, 5].set(1.0).at[4, integ].set(1.0)
    u = -K @ measured  # (2, n)
    M = jnp.zeros((n, n))
    M = M.at[plant].set(jnp.zeros((4, n)).at[:, plant].set(A_d) + B_d @ u)
    M = M.at[filt].set(jnp.zeros((2, n)).at[:, filt].set(a * jnp.eye(2))
                       .at[:, 2:4].set((1.0 - a) * jnp.eye(2)))
    M = M.at[est].set(m_now)
    M = M.at[integ].set(jnp.zeros(n).at[integ].set(1.0).at[0].set(T))
    return M


def spectral_radius(M):
    """max |eigenvalue| of a square matrix.

    Example:

    >>> float(spectral_radius(jnp.diag(jnp.array([0.5, -0.9]))))
    0.9
    """
    return jnp.max(jnp.abs(jnp.linalg.eigvals(M)))

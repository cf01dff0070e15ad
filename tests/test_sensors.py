"""The measurement chain and the Kalman filter against analytic values and SciPy."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import scipy.linalg

from servopneu_jax.sensors.kalman import KalmanEstimator
from servopneu_jax.sensors.measurement import Sensors

T = 1e-3


def test_encoder_rounds_to_counts_with_a_straight_through_gradient():
    sensors = Sensors()
    assert float(sensors.encoder(jnp.asarray(0.0123456))) == pytest.approx(0.012345, abs=1e-15)
    assert float(sensors.encoder(jnp.asarray(-2.6e-6))) == pytest.approx(-5e-6, abs=1e-18)
    assert float(jax.grad(sensors.encoder)(jnp.asarray(0.01))) == 1.0
    exact = Sensors(straight_through=False)
    assert float(jax.grad(exact.encoder)(jnp.asarray(0.01))) == 0.0
    assert float(Sensors(ideal=True).encoder(jnp.asarray(0.0123456))) == 0.0123456


def test_filtered_pressure_noise_has_the_analytic_variance():
    """White noise of variance 81957.9 Pa^2 through the exactly discretised 100 Hz filter."""
    sensors = Sensors()
    n = 400_000
    noise = jax.vmap(lambda k: sensors.pressure_noise(k, (2,)))(jax.random.split(jax.random.key(1), n))

    def step(y, w):
        y = sensors.filter_step(y, 3e5 + w, T)
        return y, y

    _, y = jax.lax.scan(step, jnp.full(2, 3e5), noise)
    raw_var = float(jnp.var(noise))
    filtered_var = float(jnp.var(y[1000:]))
    analytic = float(sensors.filtered_noise_variance(T))
    a = np.exp(-2 * np.pi * 100 * T)
    assert analytic == pytest.approx(81957.9 * (1 - a) / (1 + a), rel=1e-12)
    assert analytic == pytest.approx(24_932, rel=1e-3)
    # sampling error of a variance estimate over ~4e5 correlated samples: well under 2 %
    assert raw_var == pytest.approx(81957.9, rel=0.01)
    assert filtered_var == pytest.approx(analytic, rel=0.02)
    assert float(jnp.mean(y[1000:])) == pytest.approx(3e5, abs=2.0)


def test_steady_state_gain_solves_the_riccati_equation_like_scipy():
    estimator = KalmanEstimator()
    A, C, Q, R = (np.asarray(m) for m in estimator.matrices())
    P_scipy = scipy.linalg.solve_discrete_are(A.T, C.T, Q, R)
    K, P = estimator.steady_state_gain()
    np.testing.assert_allclose(np.asarray(P), P_scipy, rtol=1e-6)
    np.testing.assert_allclose(np.asarray(K), (P_scipy @ C.T / (C @ P_scipy @ C.T + R))[:, 0], rtol=1e-6)
    # eq 3.14 holds to round-off
    residual = A @ P @ A.T - A @ P @ C.T @ np.linalg.inv(C @ P @ C.T + R) @ C @ P @ A.T + Q - P
    assert np.max(np.abs(residual)) < 1e-8 * np.max(np.abs(P))


def test_time_varying_gain_converges_to_the_steady_state_gain():
    steady, varying = KalmanEstimator(), KalmanEstimator(steady_state=False)

    def step(state, y):
        state = varying.step(state, y)
        return state, state.gain

    _, gains = jax.lax.scan(step, varying.init(0.0), jnp.zeros(300))
    K_ss, _ = steady.steady_state_gain()
    np.testing.assert_allclose(np.asarray(gains[-1]), np.asarray(K_ss), rtol=1e-6)
    assert float(jnp.abs(gains[0] - K_ss)[0]) > 0.01  # it did start elsewhere


@pytest.mark.parametrize("steady_state", [True, False])
def test_kalman_tracks_constant_acceleration_without_lag(steady_state):
    """The constant-acceleration model has no steady-state error on x = a t^2 / 2."""
    estimator = KalmanEstimator(steady_state=steady_state)
    a = 2.0
    t = jnp.arange(1, 1500) * T
    y = 0.5 * a * t**2

    def step(state, measurement):
        state = estimator.step(state, measurement)
        return state, state.mean

    _, means = jax.lax.scan(step, estimator.init(0.0), y)
    assert float(means[-1, 2]) == pytest.approx(a, rel=1e-6)
    assert float(means[-1, 1]) == pytest.approx(a * float(t[-1]), rel=1e-6)

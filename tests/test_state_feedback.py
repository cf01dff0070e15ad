"""The state-feedback controller: its LQR design against SciPy, and the controller kind
wired through the command line."""

import json

import jax.numpy as jnp
import numpy as np
from scipy.linalg import solve_discrete_are

from servopneu_jax.cli import main as cli_main
from servopneu_jax.control.presets import CONTROLLER_KINDS, PRESETS, preset_gains
from servopneu_jax.control.state_feedback import (
    LQRWeights,
    augmented_model,
    lqr_gains,
    lqr_matrix,
)
from servopneu_jax.plant.equilibrium import linearise
from servopneu_jax.plant.params import with_mass


def test_cli_choices_list_every_kind_and_preset():
    assert cli_main.CONTROLLER_CHOICES == CONTROLLER_KINDS
    assert set(cli_main.PRESET_CHOICES) == {p for presets in PRESETS.values() for p in presets}


def test_lqr_gain_matches_scipy_and_stabilises_the_linear_model(params):
    params = with_mass(params, 4.0)
    weights = LQRWeights()
    A, B = augmented_model(linearise(params, u0=(4.4, 4.428)), 1e-3)
    areas = (params.geometry.A_A, params.geometry.A_B)
    K = np.asarray(lqr_matrix(A, B, weights, areas))
    A, B = np.asarray(A), np.asarray(B)
    M = np.array([[1, 0, 0, 0, 0], [0, 1, 0, 0, 0], [0, 0, float(areas[0]), -float(areas[1]), 0],
                  [0, 0, 0.5, 0.5, 0], [0, 0, 0, 0, 1.0]])
    scales = np.array([float(getattr(weights, n)) for n in ("x", "v", "force", "level", "i")])
    Q = M.T @ np.diag(1 / scales**2) @ M
    R = np.eye(2) / float(weights.u) ** 2
    P = solve_discrete_are(A, B, Q, R)
    expected = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    np.testing.assert_allclose(K, expected, rtol=1e-6)
    assert np.max(np.abs(np.linalg.eigvals(A - B @ K))) < 1.0
    gains = lqr_gains(params)
    np.testing.assert_allclose(np.asarray(gains.matrix()), K, rtol=1e-12)
    assert float(gains.u_A0) == 4.4 and float(gains.p_A0) > 2e5


def test_state_feedback_runs_through_simulate_with_a_gains_file(tmp_path, run_cli):
    from servopneu_jax.io.gains_json import write_gains_json

    gains_path, out = tmp_path / "sf.json", tmp_path / "trace.csv"
    write_gains_json(gains_path, "state-feedback", preset_gains("state-feedback"))
    status, stdout, stderr = run_cli("simulate", "--route", "random", "--gains", str(gains_path),
                                     "--mass", "4", "--duration", "3", "--out", str(out))
    assert status == 0, stderr
    assert "state-feedback controller" in stdout and out.exists()
    status, _, stderr = run_cli("simulate", "--route", "thesis", "--controller", "state-feedback",
                                "--strategy", "1", "--out", str(tmp_path / "x.csv"))
    assert status == 2
    assert "--strategy and --volume-scaling apply to the two-valve, scheduled, fine, volume-scaled controllers only" in stderr
    assert json.loads(gains_path.read_text())["controller"] == "state-feedback"


def test_state_feedback_gains_are_differentiable(params):
    """The gains are a pytree of arrays: the tuning machinery can take their gradient."""
    import jax

    from servopneu_jax.control.presets import build_controller
    from servopneu_jax.plant.models import get_model
    from servopneu_jax.routes import step_route
    from servopneu_jax.sim.closed_loop import simulate_closed_loop

    route = step_route(0.005, duration=0.3, start=0.05, shape="scurve").sampled()
    controller = build_controller("state-feedback")

    def final_error(gains):
        result = simulate_closed_loop(get_model("reduced"), with_mass(params, 4.0), controller,
                                      gains, route.x_ref, route.v_ref, jax.random.key(0))
        return jnp.square(result.states.x[-1] - route.x_ref[-1])

    gradient = jax.grad(final_error)(preset_gains("state-feedback"))
    assert np.isfinite(float(gradient.K_A_x)) and float(gradient.K_A_x) != 0.0


def test_tuning_holds_the_operating_point_and_the_freeze_zone():
    from servopneu_jax.tune.config import HARD_SWITCH_GAINS, HELD_GAINS

    held = HARD_SWITCH_GAINS["state-feedback"] + HELD_GAINS["state-feedback"]
    assert set(held) == {"freeze", "u_A0", "u_B0", "p_A0", "p_B0"}
    names = set(preset_gains("state-feedback").__dataclass_fields__)
    assert set(held) < names


def test_sampled_loop_with_the_estimator_and_filters(params):
    """closed_loop_matrix equals a step-by-step linear recursion of the loop, and the lqr
    preset stays stable with the Kalman filter and the pressure filters in it."""
    from servopneu_jax.control.state_feedback import (
        closed_loop_matrix,
        discretise,
        spectral_radius,
    )
    from servopneu_jax.sensors.kalman import KalmanEstimator
    from servopneu_jax.sensors.measurement import Sensors

    estimator, sensors, T = KalmanEstimator(), Sensors(), 1e-3
    gains = preset_gains("state-feedback")
    for mass in (2.0, 4.0, 8.0):
        linearisation = linearise(with_mass(params, mass), u0=(4.4, 4.428))
        M = np.asarray(closed_loop_matrix(linearisation, gains, estimator, sensors, T))
        assert float(spectral_radius(M)) < 1.0
    A_d, B_d = (np.asarray(a) for a in discretise(linearisation.A, linearisation.B, T))
    A_f = np.asarray(estimator.matrices()[0])
    K_f = np.asarray(estimator.steady_state_gain()[0])
    a, K = float(sensors.filter_pole(T)), np.asarray(gains.matrix())
    z = np.random.default_rng(0).standard_normal(10) * np.array(
        [1e-3, 1e-2, 1e3, 1e3, 1e3, 1e3, 1e-3, 1e-2, 1e-1, 1e-4])
    s, y, m, xi = z[:4], z[4:6], z[6:9], z[9]
    for _ in range(30):
        predicted = A_f @ m
        m = predicted + K_f * (s[0] - predicted[0])
        u = -K @ np.array([s[0], m[1], y[0], y[1], xi])
        s, y, xi = A_d @ s + B_d @ u, a * y + (1 - a) * s[2:4], xi + T * s[0]
    expected = np.concatenate([s, y, m, [xi]])
    np.testing.assert_allclose(np.linalg.matrix_power(M, 30) @ z, expected, rtol=1e-8,
                               atol=1e-12 * np.abs(expected).max())

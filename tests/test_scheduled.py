"""Gain scheduling (control/scheduled.py) and the online mass estimate it reads
(control/mass_estimator.py)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from servopneu_jax.control.mass_estimator import MassEstimator
from servopneu_jax.control.presets import build_controller, gains_to_dict, preset_gains
from servopneu_jax.control.scheduled import MULTIPLIER_NAMES, SCHEDULED, ScheduledController
from servopneu_jax.plant.models import get_model
from servopneu_jax.plant.params import with_mass
from servopneu_jax.routes import route_from_targets
from servopneu_jax.sim.closed_loop import simulate_closed_loop


def _with(gains, **values):
    return type(gains)(**{**{k: getattr(gains, k) for k in gains_to_dict(gains)},
                          **{k: jnp.asarray(v) for k, v in values.items()}})


def test_schedule_passes_through_its_knots_by_hand():
    controller = ScheduledController()
    gains = _with(preset_gains("scheduled"), K_pos_xneg=0.5, K_pos_xpos=2.0, K_pos_mlight=0.8,
                  K_pos_mheavy=1.5, K_ep_xpos=3.0)
    base = float(gains.K_pos)
    at = lambda x, m: controller.scheduled_gains(gains, jnp.asarray(x), jnp.asarray(m))
    assert float(at(0.0, 4.0).K_pos) == pytest.approx(base, rel=1e-12)  # m_mid = sqrt(2 * 8)
    assert float(at(0.185, 4.0).K_pos) == pytest.approx(2.0 * base, rel=1e-12)
    assert float(at(-0.185, 4.0).K_pos) == pytest.approx(0.5 * base, rel=1e-12)
    assert float(at(0.3, 4.0).K_pos) == pytest.approx(2.0 * base, rel=1e-12)  # clipped
    assert float(at(0.0, 8.0).K_pos) == pytest.approx(1.5 * base, rel=1e-12)
    assert float(at(-0.185, 2.0).K_pos) == pytest.approx(0.5 * 0.8 * base, rel=1e-12)
    # between knots: ln r(0.5) = 0.375 ln 2 - 0.125 ln 0.5 (the quadratic in log gain)
    assert float(at(0.0925, 4.0).K_pos) == pytest.approx(
        base * np.exp(0.375 * np.log(2.0) - 0.125 * np.log(0.5)), rel=1e-12)
    assert float(at(0.185, 4.0).K_ep) == pytest.approx(3.0 * float(gains.K_ep), rel=1e-12)
    assert float(at(0.185, 4.0).K_vel) == float(gains.K_vel)  # sign kept, untouched
    assert len(MULTIPLIER_NAMES) == 4 * len(SCHEDULED)


def test_rls_recovers_mass_and_friction_from_consistent_data():
    """Data that satisfy F = m a + c v + F_c tanh(v / v_0) exactly: the filtered RLS returns
    (m, c, F_c); below the excitation thresholds it does not move."""
    estimator = MassEstimator(forgetting=1.0)
    t = np.arange(4000) * 1e-3
    v = 0.2 * np.sin(2 * np.pi * 1.3 * t) + 0.05 * np.sin(2 * np.pi * 4.1 * t)
    a = np.gradient(v, 1e-3)
    truth = np.array([6.0, 70.0, 22.0])
    force = truth[0] * a + truth[1] * v + truth[2] * np.tanh(v / estimator.v_0)
    p_B = np.full_like(t, 3e5)
    A_A, A_B, A_h, p_atm = estimator.cylinder
    p_A = (force + p_B * A_B + p_atm * A_h) / A_A

    def body(state, sample):
        return estimator.update(state, *sample), None

    samples = tuple(jnp.asarray(s) for s in (p_A, p_B, v, a))
    final, _ = jax.lax.scan(body, estimator.init(), samples)
    np.testing.assert_allclose(np.asarray(final.theta), truth, rtol=1e-3)
    still = tuple(jnp.asarray(s) for s in (p_A[:50], p_B[:50], 0 * v[:50], 0.1 + 0 * a[:50]))
    held, _ = jax.lax.scan(body, estimator.init(), still)
    np.testing.assert_array_equal(np.asarray(held.theta), np.asarray(estimator.init().theta))


@pytest.fixture(scope="module")
def runs(params):
    """The scheduled controller (multipliers 1) and the two-valve one on a three-move route
    at 2 and 8 kg, one vmapped compile each."""
    route = route_from_targets([0.1, -0.05, 0.08], period=1.5).sampled()
    out = {}
    for kind in ("two-valve", "scheduled"):
        controller = build_controller(kind)
        gains = preset_gains(kind)

        def lane(mass, controller=controller, gains=gains):
            return simulate_closed_loop(get_model("full"), with_mass(params, mass), controller,
                                        gains, route.x_ref, route.v_ref, jax.random.key(3))

        out[kind] = jax.jit(jax.vmap(lane))(jnp.asarray([2.0, 8.0]))
    return out


def test_multipliers_one_is_the_two_valve_controller(runs):
    np.testing.assert_allclose(np.asarray(runs["scheduled"].states.x),
                               np.asarray(runs["two-valve"].states.x), atol=1e-9)
    np.testing.assert_allclose(np.asarray(runs["scheduled"].u_A),
                               np.asarray(runs["two-valve"].u_A), atol=1e-8)


def test_mass_estimate_in_the_loop_grows_with_the_mass(runs):
    m_hat = np.asarray(runs["scheduled"].controller_states.mass.theta[:, -1, 0])
    assert 1.0 < m_hat[0] < 3.0 and 6.5 < m_hat[1] < 9.5, m_hat
    assert m_hat[1] > 3.0 * m_hat[0]


def test_scheduled_controller_runs_through_simulate_with_a_gains_file(tmp_path, run_cli):
    from servopneu_jax.io.gains_json import write_gains_json

    gains_path, out = tmp_path / "scheduled.json", tmp_path / "trace.csv"
    write_gains_json(gains_path, "scheduled", _with(preset_gains("scheduled"), K_pos_xpos=1.3))
    status, stdout, stderr = run_cli("simulate", "--route", "thesis", "--gains", str(gains_path),
                                     "--mass", "4", "--duration", "2", "--strategy", "1",
                                     "--out", str(out))
    assert status == 0, stderr
    assert "scheduled controller" in stdout and out.exists()

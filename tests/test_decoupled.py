"""The decoupled controller (control/decoupled.py): its decoupler against the linearisation by
hand, the loop terms, and the kind wired through the command line."""

import jax.numpy as jnp
import numpy as np
import pytest

from servopneu_jax.control.decoupled import DecoupledController, design_gains, rate_gain
from servopneu_jax.control.observation import Observation
from servopneu_jax.plant.equilibrium import linearise
from servopneu_jax.plant.params import with_mass


@pytest.fixture(scope="module")
def designed(params):
    return design_gains(with_mass(params, 4.0))


def test_decoupler_makes_each_virtual_input_move_one_output(params, designed):
    """Through D, w_F changes only dF/dt and w_L only dL/dt (the pressure rows of the
    linearisation, computed here by hand from B)."""
    B = np.asarray(linearise(params).B)[2:, :]  # (dp_A/dt, dp_B/dt) per (u_A, u_B)
    A_A, A_B = float(params.geometry.A_A), float(params.geometry.A_B)
    D = np.array([[float(designed.D_A_F), float(designed.D_A_L)],
                  [float(designed.D_B_F), float(designed.D_B_L)]])
    for w, expected in (((1.0, 0.0), (1.0, 0.0)), ((0.0, 1.0), (0.0, 1.0))):
        dp = B @ D @ np.array(w)
        rates = (A_A * dp[0] - A_B * dp[1], 0.5 * (dp[0] + dp[1]))
        np.testing.assert_allclose(rates, expected, atol=1e-9)
    np.testing.assert_allclose(np.asarray(rate_gain(linearise(params), (A_A, A_B))) @ D,
                               np.eye(2), atol=1e-12)


def test_controller_terms_by_hand(designed):
    controller = DecoupledController()
    g = designed
    obs = Observation(x=jnp.asarray(0.0101), p_A=g.p_A0 + 2000.0, p_B=g.p_B0 - 1000.0,
                      v_hat=jnp.asarray(0.002), a_hat=jnp.asarray(0.0), x_ref=jnp.asarray(0.01),
                      v_ref=jnp.asarray(0.0), x_ref_prev=jnp.asarray(0.01))
    state = controller.init()
    new, (u_A, u_B) = controller.step(g, state, obs)
    A_A, A_B = controller.areas
    e = 0.01 - 0.0101
    dF = 2000.0 * A_A + 1000.0 * A_B  # F - F0
    w_F = float(g.K_F) * (float(g.K_x) * e - float(g.K_v) * 0.002 - dF)
    w_L = float(g.K_L) * (-(2000.0 - 1000.0) / 2)
    assert float(u_A) == pytest.approx(4.4 + float(g.D_A_F) * w_F + float(g.D_A_L) * w_L)
    assert float(u_B) == pytest.approx(4.428 + float(g.D_B_F) * w_F + float(g.D_B_L) * w_L)
    assert float(new.integral) == pytest.approx(1e-3 * e)  # |e| = 0.1 mm >= freeze, ref still
    assert float(new.level_integral) == pytest.approx(1e-3 * w_L / float(g.Ti_L))


def test_decoupled_runs_through_simulate(tmp_path, run_cli):
    out = tmp_path / "trace.csv"
    status, stdout, stderr = run_cli("simulate", "--route", "thesis", "--controller", "decoupled",
                                     "--mass", "4", "--duration", "2", "--out", str(out))
    assert status == 0, stderr
    assert "decoupled controller" in stdout and out.exists()

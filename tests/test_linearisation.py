"""Equilibria, calibration targets, the jacfwd linearisation against eqs 2.75-2.90, and TFs."""

import control
import jax.numpy as jnp
import numpy as np
import pytest

from servopneu_jax.plant.equilibrium import (
    command_for_pressure,
    linearise,
    rest_pressure,
    rest_state,
    transfer_function,
    valve_coefficients,
)
from servopneu_jax.plant.valve import valve_mass_flows


@pytest.mark.parametrize("u, p_thesis", [(4.4, 2.8e5), (4.428, 3.0e5), (4.47, 3.36e5)])
def test_rest_pressures_match_tables_2_4_and_2_5_within_2_percent(params, u, p_thesis):
    assert abs(float(rest_pressure(jnp.asarray(u), params)) / p_thesis - 1.0) < 0.02


def test_valve_coefficients_match_table_2_6_within_15_percent(params):
    for u, p, G_u, G_p in ((4.4, 2.8e5, 1.1e-3, -1.158e-9), (4.428, 3.0e5, 1.0e-3, -1.091e-9)):
        ours = valve_coefficients(jnp.asarray(u), jnp.asarray(p), params)
        assert abs(float(ours[0]) / G_u - 1.0) < 0.15
        assert abs(float(ours[1]) / G_p - 1.0) < 0.15


def test_command_for_pressure_inverts_rest_pressure(params):
    for p in (2.0e5, 3.0e5, 5.0e5):
        u = command_for_pressure(jnp.asarray(p), params)
        assert abs(float(rest_pressure(u, params)) - p) < 1.0


def test_rest_state_reports_when_friction_cannot_hold(params):
    assert bool(rest_state(4.4, 4.428, params).holds)
    moving = rest_state(6.0, 4.428, params)
    assert not bool(moving.holds) and float(moving.net_force) > 38.48


@pytest.fixture(scope="module")
def lin(params):
    return linearise(params, x=0.0)


def test_jacobians_equal_the_analytic_entries(params, lin):
    g, air = params.geometry, params.air
    m, gamma, R, T = float(params.m), float(air.gamma), float(air.R), float(air.T_amb)
    n, k0 = float(air.n), float(air.k0)
    p_A0, p_B0 = (float(p) for p in lin.p0)
    V_A0 = float(g.V_d + g.A_A * 0.5 * g.l)
    V_B0 = float(g.V_d + g.A_B * 0.5 * g.l)
    A, B = np.asarray(lin.A), np.asarray(lin.B)
    # the reduced model's flow sees T(p) polytropic: dm/dp = G_p + m2 (n - 1) / (2 n p)
    G_p_poly = []
    for i, (u, p) in enumerate(zip(lin.u0, lin.p0)):
        _, m2 = valve_mass_flows(u, p, air.T_amb, params.valve, air)
        G_p_poly.append(float(lin.G_p[i]) + float(m2) * (n - 1) / (2 * n * float(p)))
    expected_A = np.zeros((4, 4))
    expected_A[0, 1] = 1.0
    expected_A[1, 1] = -float(params.friction.k_a) / m                      # 2.75
    expected_A[1, 2] = float(g.A_A) / m                                     # 2.76
    expected_A[1, 3] = -float(g.A_B) / m                                    # 2.77
    expected_A[2, 1] = -gamma * p_A0 * float(g.A_A) / V_A0                  # 2.81, psi_A
    expected_A[3, 1] = gamma * p_B0 * float(g.A_B) / V_B0                   # 2.87, physical sign
    expected_A[2, 2] = gamma * R * T / V_A0 * G_p_poly[0] - (gamma - 1) * k0 / V_A0 * (n - 1) / n * T / p_A0
    expected_A[3, 3] = gamma * R * T / V_B0 * G_p_poly[1] - (gamma - 1) * k0 / V_B0 * (n - 1) / n * T / p_B0
    np.testing.assert_allclose(A, expected_A, rtol=1e-8, atol=1e-6)
    expected_B = np.zeros((4, 2))
    expected_B[2, 0] = gamma * R * T / V_A0 * float(lin.G_u[0])             # 2.104 (2.85 sign erratum)
    expected_B[3, 1] = gamma * R * T / V_B0 * float(lin.G_u[1])
    np.testing.assert_allclose(B, expected_B, rtol=1e-8, atol=1e-6)
    np.testing.assert_allclose(lin.tau, [-1 / expected_A[2, 2], -1 / expected_A[3, 3]], rtol=1e-8)


def test_transfer_functions_match_python_control_and_eqs_2_114_to_2_116(params, lin):
    A, B = np.asarray(lin.A)[1:, 1:], np.asarray(lin.B)[1:]  # (v, p_A, p_B): x is a pure integrator
    system = control.ss(A, B, np.eye(3), np.zeros((3, 2)))
    for output, input_ in ((0, 1), (2, 0)):  # G22 = v / u_B, G41 = p_B / u_A
        num, den = transfer_function(A, B, output, input_)
        reference = control.ss2tf(system[output, input_])
        ref_num = np.atleast_1d(np.squeeze(reference.num[0][0]))
        ref_num = ref_num[np.argmax(np.abs(ref_num) > 1e-12 * np.max(np.abs(ref_num))):]
        ref_den = np.atleast_1d(np.squeeze(reference.den[0][0]))
        np.testing.assert_allclose(den / den[0], ref_den / ref_den[0], rtol=1e-7)
        np.testing.assert_allclose(num / den[0], ref_num / ref_den[0], rtol=1e-6)
    # analytic forms (psi_B with its physical, positive sign)
    m, k_a = float(params.m), float(params.friction.k_a)
    A_A, A_B = float(params.geometry.A_A), float(params.geometry.A_B)
    a, b = 1 / float(lin.tau[0]), 1 / float(lin.tau[1])
    psi_A, psi_B = A[1, 0], A[2, 0]
    b_A, b_B = B[1, 0], B[2, 1]
    den_analytic = [1.0, k_a / m + a + b,
                    k_a / m * (a + b) + a * b - psi_A * A_A / m + psi_B * A_B / m,
                    -psi_A * A_A * b / m + psi_B * A_B * a / m + k_a * a * b / m]
    num, den = transfer_function(A, B, 0, 1)
    np.testing.assert_allclose(den, den_analytic, rtol=1e-8)
    np.testing.assert_allclose(num, [-A_B / m * b_B, -A_B / m * b_B * a], rtol=1e-8)   # 2.114
    num, den = transfer_function(A, B, 2, 0)
    np.testing.assert_allclose(num, [psi_B * A_A / m * b_A], rtol=1e-8)                 # 2.115


def test_time_constants_fall_towards_the_ends_of_the_stroke(params):
    taus = np.array([np.asarray(linearise(params, x=x).tau) for x in (-0.19, 0.0, 0.19)])
    assert taus[0, 0] < taus[1, 0] < taus[2, 0]  # tau_A grows with V_A
    assert taus[0, 1] > taus[1, 1] > taus[2, 1]
    assert taus[0, 0] < 0.3 * taus[2, 0]

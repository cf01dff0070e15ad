"""Physics invariants: air mass, energy (the first law), adiabatic compression, LuGre steady
state, end stops."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from servopneu_jax.plant.equilibrium import rest_state
from servopneu_jax.plant.friction import (
    exact_bristle_update,
    lugre_force,
    steady_state_lugre_force,
)
from servopneu_jax.plant.chambers import eichelberg_heat_flow
from servopneu_jax.plant.geometry import chamber_volumes, heat_transfer_areas
from servopneu_jax.plant.models import (
    FullModel,
    PlantState,
    air_masses,
    chamber_flows,
    friction_force,
    plant_rates,
)
from servopneu_jax.plant.valve import chamber_streams
from servopneu_jax.plant.params import with_mass


def _sealed(params):
    """The plant with both valves closed and leak-free: every conductance is exactly zero."""
    zero = jnp.asarray(0.0)
    return eqx.tree_at(
        lambda p: (p.valve.supply.C_leak, p.valve.supply.C_gain,
                   p.valve.exhaust.C_leak, p.valve.exhaust.C_gain),
        params, (zero, zero, zero, zero))


def _moving_state(params, p_A=4.0e5, p_B=2.0e5):
    T = params.air.T_amb
    return PlantState(x=jnp.asarray(-0.1), v=jnp.asarray(0.0), p_A=jnp.asarray(p_A),
                      p_B=jnp.asarray(p_B), T_A=T, T_B=T, z=jnp.asarray(0.0))


def test_sealed_chambers_keep_their_air_mass_while_the_piston_moves(params, simulate_full):
    sealed = _sealed(params)
    state0 = _moving_state(sealed)
    n = 1000
    result = simulate_full(sealed, state0, jnp.full(n, 4.4), jnp.full(n, 4.4))
    states = result.states
    x, T_A = np.asarray(states.x), np.asarray(states.T_A)
    assert np.ptp(x) > 0.05  # the piston really moved (and oscillates on the air springs)
    assert np.ptp(T_A) > 5.0  # compression heats, heat transfer cools
    m_A, m_B = jax.vmap(lambda s: air_masses(s, sealed))(states)
    # The continuous equations conserve mass exactly (next test, to 1e-10); what is left here
    # is the integrator's O(h^2) error on p and T separately: measured 4e-8 over 1 s.
    assert np.max(np.abs(np.asarray(m_A) / float(m_A[0]) - 1.0)) < 1e-6
    assert np.max(np.abs(np.asarray(m_B) / float(m_B[0]) - 1.0)) < 1e-6


def test_open_valve_mass_rate_equals_net_restriction_flow(params):
    state = PlantState(x=jnp.asarray(0.05), v=jnp.asarray(0.3), p_A=jnp.asarray(3.5e5),
                       p_B=jnp.asarray(2.5e5), T_A=jnp.asarray(300.0), T_B=jnp.asarray(270.0),
                       z=jnp.asarray(1e-7))
    u_A, u_B = 6.5, 2.0
    rates = plant_rates(FullModel(), state, u_A, u_B, 0.0, params)
    _, mass_rates = jax.jvp(lambda s: air_masses(s, params), (state,), (rates,))
    (m_A1, m_A2), (m_B1, m_B2) = chamber_flows(state, u_A, u_B, params)
    np.testing.assert_allclose(mass_rates[0], m_A1 - m_A2, rtol=1e-10)
    np.testing.assert_allclose(mass_rates[1], m_B1 - m_B2, rtol=1e-10)


def _energy(state, params):
    """Internal energy of the air in both chambers, p V / (gamma - 1), plus the piston's
    kinetic energy [J]."""
    V_A, V_B = chamber_volumes(state.x, params.geometry)
    internal = (state.p_A * V_A + state.p_B * V_B) / (params.air.gamma - 1.0)
    return internal + 0.5 * params.m * state.v**2


def _power(state, u_A, u_B, F_ext, params):
    """What enters the air and the piston [W] by the first law: heat through the walls
    (eqs 2.13-2.14), the enthalpy of the streams c_p (sum m_in T_in - m_out T), less the work
    against the atmosphere on the rod side, the friction and the external load."""
    air, geometry = params.air, params.geometry
    c_p = air.gamma * air.R / (air.gamma - 1.0)
    area_A, area_B = heat_transfer_areas(state.x, geometry)
    (m_A1, m_A2), (m_B1, m_B2) = chamber_flows(state, u_A, u_B, params)
    power = 0.0
    for p, T, area, m1, m2 in ((state.p_A, state.T_A, area_A, m_A1, m_A2),
                               (state.p_B, state.T_B, area_B, m_B1, m_B2)):
        _, enthalpy_in, m_out = chamber_streams(m1, m2, air)
        power = power + eichelberg_heat_flow(p, T, area, air) + c_p * (enthalpy_in - m_out * T)
    drag = air.p_atm * geometry.A_h + friction_force(state.v, state.z, params) + F_ext
    return power - state.v * drag


@pytest.mark.parametrize("u_A, u_B, v", [(6.5, 2.0, 0.3), (2.0, 7.5, -0.8), (4.4, 4.428, 0.004)])
def test_energy_rate_is_the_first_law(params, u_A, u_B, v):
    """dE/dt of the full model's equations (E: the air's internal energy and the piston's
    kinetic energy) equals the heat, stream enthalpy and work that cross the boundary, at
    moving states with both valves open (filling, exhausting, near the null)."""
    state = PlantState(x=jnp.asarray(0.05), v=jnp.asarray(v), p_A=jnp.asarray(3.5e5),
                       p_B=jnp.asarray(2.5e5), T_A=jnp.asarray(300.0), T_B=jnp.asarray(270.0),
                       z=jnp.asarray(1e-7))
    rates = plant_rates(FullModel(), state, u_A, u_B, 5.0, params)
    _, dE = jax.jvp(lambda s: _energy(s, params), (state,), (rates,))
    power = _power(state, u_A, u_B, 5.0, params)
    # the terms reach kW (a stream's enthalpy); measured: the balance closes to 4e-13 W
    scale = abs(float(params.air.p_atm * params.geometry.A_h * v)) + 1.0
    assert float(dE) == pytest.approx(float(power), rel=1e-9, abs=1e-9 * scale)


def test_sealed_chambers_keep_their_energy_budget_over_a_run(params, simulate_full):
    """Sealed chambers (no stream), the piston released from 4 / 2 bar: over 1 s of the
    integrator the energy E changes by what the heat flow, the friction and the atmosphere
    took out, integrated by the trapezoidal rule on the 1 ms samples (the integrator's own
    substeps are finer). Measured: 10.5 J exchanged, E down 3.68 J, the budget closes to
    0.23 mJ (2e-5 of the exchange; leaving out the atmosphere's work would leave 0.9 J)."""
    sealed = _sealed(params)
    n = 1000
    states = simulate_full(sealed, _moving_state(sealed), jnp.full(n, 4.4),
                           jnp.full(n, 4.4)).states
    energy = np.asarray(jax.vmap(lambda s: _energy(s, sealed))(states))
    power = np.asarray(jax.vmap(lambda s: _power(s, 4.4, 4.4, 0.0, sealed))(states))
    dt = 1e-3
    exchanged = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * dt)])
    absolute = np.sum(0.5 * np.abs(power[1:] + power[:-1]) * dt)
    assert absolute > 1.0  # joules: the run did exchange energy
    assert np.max(np.abs(energy - energy[0] - exchanged)) < 1e-3 * absolute


def test_adiabatic_compression_follows_p_V_gamma(params, simulate_full):
    adiabatic = _sealed(eqx.tree_at(lambda p: p.air.lambda0, params, jnp.asarray(0.0)))
    state0 = _moving_state(adiabatic, p_A=5.0e5, p_B=1.5e5)
    n = 600
    states = simulate_full(adiabatic, state0, jnp.full(n, 4.4), jnp.full(n, 4.4)).states
    g = adiabatic.geometry
    V_A = g.V_d + g.A_A * (0.5 * g.l + states.x)
    V_B = g.V_d + g.A_B * (0.5 * g.l - states.x)
    gamma = float(adiabatic.air.gamma)
    assert float(jnp.ptp(states.p_A)) > 1e5
    for p, V in ((states.p_A, V_A), (states.p_B, V_B)):
        invariant = np.asarray(p * V**gamma)
        assert np.max(np.abs(invariant / invariant[0] - 1.0)) < 1e-6


@pytest.mark.parametrize("v", [-0.5, -0.01, -0.003, 0.002, 0.0077, 0.05, 1.0])
def test_lugre_steady_state_force_is_stribeck_plus_viscous(params, v):
    friction = params.friction
    v = jnp.asarray(v)
    z = jnp.asarray(0.0)
    for _ in range(200):
        z = exact_bristle_update(z, v, 1e-3, friction)
    np.testing.assert_allclose(lugre_force(v, z, friction),
                               steady_state_lugre_force(v, friction), rtol=1e-9)
    expected = (19.9850 + 18.4950 * np.exp(-(float(v) / 0.0077) ** 2)) * np.sign(float(v)) \
        + 76.63 * float(v)
    np.testing.assert_allclose(steady_state_lugre_force(v, friction), expected, rtol=1e-12)


def test_end_stops_hold_under_a_hard_push(params, simulate_full):
    light = with_mass(params, 2.0)
    state0 = rest_state(4.4, 4.428, light, x=0.15).state
    n = 800
    u_A = jnp.concatenate([jnp.full(n // 2, 10.0), jnp.full(n // 2, 0.0)])
    u_B = jnp.concatenate([jnp.full(n // 2, 0.0), jnp.full(n // 2, 10.0)])
    result = simulate_full(light, state0, u_A, u_B)
    x, v = np.asarray(result.states.x), np.asarray(result.states.v)
    assert int(result.nonfinite_sample) == -1
    assert x.max() == pytest.approx(0.2, abs=0.0) and x.min() == pytest.approx(-0.2, abs=0.0)
    assert np.all(np.abs(x) <= 0.2)
    assert np.sum(x == 0.2) > 100 and np.sum(x == -0.2) > 10  # rests at both stops
    assert np.max(np.abs(v)) > 1.0  # the impacts were fast
    assert np.all(v[x == 0.2] == 0.0)

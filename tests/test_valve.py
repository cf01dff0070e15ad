"""ISO 6358 flow and the valve characteristic: branches, continuity, monotonicity, leakage."""

import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax.plant.valve import (
    iso6358_mass_flow,
    restriction_conductance,
    restriction_mass_flow,
)


def test_iso6358_choked_and_subsonic_branches():
    C, b, rho0 = 1e-8, 0.5, 1.2926
    choked = iso6358_mass_flow(C, b, 6e5, 293.15, 2e5, rho0)
    np.testing.assert_allclose(choked, C * 6e5 * rho0, rtol=1e-14)
    ratio = 0.8
    expected = C * 6e5 * rho0 * np.sqrt(293.15 / 250.0) * np.sqrt(1 - ((ratio - b) / (1 - b)) ** 2)
    np.testing.assert_allclose(iso6358_mass_flow(C, b, 6e5, 250.0, 6e5 * ratio, rho0), expected,
                               rtol=1e-14)
    # continuous at the critical ratio and zero at equal pressures
    below = iso6358_mass_flow(C, b, 6e5, 293.15, 6e5 * (b - 1e-9), rho0)
    above = iso6358_mass_flow(C, b, 6e5, 293.15, 6e5 * (b + 1e-9), rho0)
    np.testing.assert_allclose(below, above, rtol=1e-8)
    assert float(iso6358_mass_flow(C, b, 6e5, 293.15, 6e5, rho0)) < 1e-12


def test_reverse_flow_takes_the_true_upstream_temperature():
    C, b, rho0 = 1e-8, 0.5, 1.2926
    forward = restriction_mass_flow(C, b, 7e5, 293.15, 3e5, 250.0, rho0)
    reverse = restriction_mass_flow(C, b, 3e5, 250.0, 7e5, 293.15, rho0)
    np.testing.assert_allclose(reverse, -forward, rtol=1e-14)
    # chamber (side 2) above the supply (side 1): reverse flow at the chamber's temperature
    hot_chamber = restriction_mass_flow(C, b, 7e5, 293.15, 8e5, 350.0, rho0)
    expected = -iso6358_mass_flow(C, b, 8e5, 350.0, 7e5, rho0)
    np.testing.assert_allclose(hot_chamber, expected, rtol=1e-14)
    assert float(hot_chamber) < 0
    grad = jax.grad(lambda p: restriction_mass_flow(C, b, 7e5, 293.15, p, 293.15, rho0))(7e5)
    assert np.isfinite(float(grad))


def test_characteristic_is_smooth_monotone_with_leakage_floors(params):
    u = jnp.linspace(0.0, 10.0, 2001)
    C1 = np.asarray(restriction_conductance(u, params.valve.supply))
    C2 = np.asarray(restriction_conductance(u, params.valve.exhaust))
    assert np.all(np.diff(C1) > 0) and np.all(np.diff(C2) < 0)
    assert C1.min() > 0 and C2.min() > 0
    assert 1e-11 < C1[np.searchsorted(u, 4.4)] < 1e-9  # a leak of a few 1e-10 near the null
    assert C1[-1] > 1e-8 and C2[0] > 1e-8               # fully open: ~2.4e-8
    slope = jax.vmap(jax.grad(lambda x: restriction_conductance(x, params.valve.exhaust)))(u)
    slope = np.asarray(slope)
    assert np.all(np.isfinite(slope))
    # smooth: the slope changes by less than 5 % of its range between 5 mV grid points
    assert np.max(np.abs(np.diff(slope))) < 0.05 * np.ptp(slope)

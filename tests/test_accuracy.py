"""The fast integrator against a SciPy Radau reference (rtol 1e-10) on the same right-hand side."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from conftest import stick_slip_and_stop_commands

from servopneu_jax.plant.equilibrium import rest_state
from servopneu_jax.plant.models import FullModel
from servopneu_jax.plant.params import with_mass
from servopneu_jax.sim.integrator import FixedStepIntegrator
from servopneu_jax.sim.open_loop import simulate_open_loop
from servopneu_jax.sim.reference import diffrax_reference, scipy_reference


@pytest.fixture(scope="module")
def scenario(params):
    light = with_mass(params, 2.0)
    u_A, u_B = stick_slip_and_stop_commands()
    state0 = rest_state(4.4, 4.45, light, x=0.1).state
    return light, state0, u_A, u_B


@pytest.fixture(scope="module")
def reference(scenario):
    params, state0, u_A, u_B = scenario
    return scipy_reference(FullModel(), params, state0, u_A, u_B, rtol=1e-10)


def _errors(fast, reference):
    x_error = np.max(np.abs(np.asarray(fast.states.x) - np.asarray(reference.x)))
    p_error = max(
        np.max(np.abs(np.asarray(getattr(fast.states, n)) - np.asarray(getattr(reference, n)))
               / np.asarray(getattr(reference, n)))
        for n in ("p_A", "p_B")
    )
    return x_error, p_error


def test_default_substeps_keep_pressure_within_0p2_percent(scenario, reference, simulate_full):
    """Default 10 substeps: pressure within 0.2 %; position measured at 8.3 um here (the
    release from the end stop and the stick-slip after it), so 5 um needs more substeps."""
    params, state0, u_A, u_B = scenario
    fast = simulate_full(params, state0, u_A, u_B)
    assert int(fast.nonfinite_sample) == -1
    x_error, p_error = _errors(fast, reference)
    assert p_error < 2e-3
    assert x_error < 15e-6


def test_fast_integrator_matches_radau_through_stick_slip_and_end_stop(scenario, reference):
    params, state0, u_A, u_B = scenario
    simulate = jax.jit(lambda p, s, a, b: simulate_open_loop(
        FullModel(), p, s, a, b, integrator=FixedStepIntegrator(substeps=40)))
    fast = simulate(params, state0, u_A, u_B)
    assert int(fast.nonfinite_sample) == -1
    x_fast, x_ref = np.asarray(fast.states.x), np.asarray(reference.x)
    v_ref = np.asarray(reference.v)
    # the scenario really has stick phases, slip, and an end-stop contact
    assert np.sum(np.abs(v_ref) < 1e-5) > 300
    assert np.max(v_ref) > 0.5
    assert np.sum(x_ref >= 0.2 - 1e-12) > 100
    assert np.all(x_fast <= 0.2) and np.all(x_fast >= -0.2)
    x_error, p_error = _errors(fast, reference)
    assert x_error < 5e-6
    assert p_error < 2e-3


def test_diffrax_reference_agrees_inside_the_stroke(params, simulate_full):
    state0 = rest_state(4.4, 4.428, params, x=-0.1).state
    n = 120
    u_A = jnp.full(n, 5.2)
    u_B = jnp.full(n, 3.9)
    reference = diffrax_reference(FullModel(), params, state0, u_A, u_B, rtol=1e-8)
    fast = simulate_full(params, state0, u_A, u_B)
    assert float(jnp.max(reference.v)) > 0.1  # it moved
    assert float(jnp.max(jnp.abs(reference.x - fast.states.x))) < 5e-6
    assert float(jnp.max(jnp.abs(reference.p_B - fast.states.p_B) / reference.p_B)) < 2e-3

"""Long runs (issue 9): 600 s of closed loop stays finite and physical; 600 s of sealed
chambers keep their air."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax.control.presets import build_controller, preset_gains
from servopneu_jax.metrics import result_metrics
from servopneu_jax.plant.models import FullModel, PlantState, air_masses
from servopneu_jax.routes import random_route
from servopneu_jax.scenarios import ScenarioProfile
from servopneu_jax.sim.closed_loop import simulate_closed_loop
from servopneu_jax.sim.open_loop import simulate_open_loop
from servopneu_jax.sweep import scenario_lane

SAMPLES = 600_000  # 600 s at 1 kHz


def test_600_s_of_closed_loop_stay_finite_and_physical(params):
    """300 random S-curve moves (1-150 mm, both ways; 600.5 s) with the thesis's two-valve
    controller and noisy sensors: no non-finite state, the pressures between half an
    atmosphere and 1.5 times the supply, the temperatures within 100 K of ambient, every move
    ends finite."""
    route = random_route(11, count=300).sampled()
    assert len(route.x_ref) >= SAMPLES
    result = jax.jit(lambda xr, vr: simulate_closed_loop(
        FullModel(), params, build_controller("two-valve"), preset_gains("two-valve"), xr, vr,
        jax.random.key(2)))(jnp.asarray(route.x_ref), jnp.asarray(route.v_ref))
    states = jax.tree_util.tree_map(np.asarray, result.states)
    assert int(result.nonfinite_sample) == -1
    for name in ("x", "v", "p_A", "p_B", "T_A", "T_B", "z"):
        assert np.all(np.isfinite(getattr(states, name))), name
    p_low, p_high = 0.5 * float(params.air.p_atm), 1.5 * float(params.air.p_s)
    assert p_low < states.p_A.min() and states.p_A.max() < p_high
    assert p_low < states.p_B.min() and states.p_B.max() < p_high
    T = float(params.air.T_amb)
    assert np.all(np.abs(states.T_A - T) < 100.0) and np.all(np.abs(states.T_B - T) < 100.0)
    moves, summary = result_metrics(result)
    assert len(moves) == 300 and np.isfinite(summary["max_ess_m"])


def test_600_s_of_sealed_chambers_keep_their_air_mass(params):
    """Both valves closed and leak-free (every conductance 0), the piston released from 4 / 2
    bar: it oscillates on the air springs and comes to rest; the air mass of each chamber stays
    within 1e-6 of its start over 600 s (measured: 4.2e-8 and 6.5e-9)."""
    zero = jnp.asarray(0.0)
    sealed = eqx.tree_at(
        lambda p: (p.valve.supply.C_leak, p.valve.supply.C_gain,
                   p.valve.exhaust.C_leak, p.valve.exhaust.C_gain), params, (zero,) * 4)
    T = params.air.T_amb
    start = PlantState(x=jnp.asarray(-0.1), v=jnp.asarray(0.0), p_A=jnp.asarray(4e5),
                       p_B=jnp.asarray(2e5), T_A=T, T_B=T, z=jnp.asarray(0.0))
    states = jax.jit(lambda: simulate_open_loop(
        FullModel(), sealed, start, jnp.full(SAMPLES, 4.4), jnp.full(SAMPLES, 4.4)).states)()
    m_A, m_B = jax.vmap(lambda s: air_masses(s, sealed))(states)
    assert np.all(np.isfinite(np.asarray(states.x)))
    assert np.ptp(np.asarray(states.x)) > 0.05  # it did move
    assert np.max(np.abs(np.asarray(m_A) / float(m_A[0]) - 1.0)) < 1e-6
    assert np.max(np.abs(np.asarray(m_B) / float(m_B[0]) - 1.0)) < 1e-6


def test_a_summary_only_sweep_lane_holds_nothing_that_grows_with_the_duration(params):
    """XLA's accounting of the compiled sweep block (4 scenarios): the temporaries of a 2-s and
    a 30-s dwell are the same size (the metrics are accumulated inside the scan); a lane that
    stored its trajectory would need about 80 bytes per sample and scenario more."""
    columns = (jnp.full(4, 4.0), jnp.zeros(4), jnp.full(4, 0.01), jnp.arange(4, dtype=jnp.int32))

    def temporary_bytes(dwell):
        lane = scenario_lane("two-valve", preset_gains("two-valve"), params,
                             ScenarioProfile(period=dwell))
        compiled = jax.jit(jax.vmap(lane)).lower(*columns).compile()
        return compiled.memory_analysis().temp_size_in_bytes

    short, long = temporary_bytes(2.0), temporary_bytes(30.0)
    extra_samples = 2 * (30.0 - 2.0) / 1e-3
    assert long - short < 1e-3 * extra_samples * 4  # under a thousandth of a byte per sample

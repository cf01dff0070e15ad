"""The sampled closed loop: determinism, vmap, the route contract, and gradients of every gain."""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from servopneu_jax.control.presets import build_controller, gain_names, preset_gains
from servopneu_jax.plant.models import FullModel
from servopneu_jax.plant.params import with_mass
from servopneu_jax.routes import Route
from servopneu_jax.sensors.measurement import Sensors
from servopneu_jax.sim.closed_loop import simulate_closed_loop

SHORT = Route(x0=0.0, times=(0.02,), targets=(0.02,), move_time=0.3, duration=0.4).sampled()


@pytest.fixture(scope="module")
def run_two_valve():
    controller = build_controller("two-valve")
    return jax.jit(lambda p, g, xr, vr, key: simulate_closed_loop(
        FullModel(), p, controller, g, xr, vr, key))


def test_same_seed_same_trajectory_other_seed_other_noise(params, run_two_valve):
    gains = preset_gains("two-valve")
    xr, vr = jnp.asarray(SHORT.x_ref), jnp.asarray(SHORT.v_ref)
    a = run_two_valve(params, gains, xr, vr, jax.random.key(7))
    b = run_two_valve(params, gains, xr, vr, jax.random.key(7))
    c = run_two_valve(params, gains, xr, vr, jax.random.key(8))
    for leaf_a, leaf_b in zip(jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b)):
        np.testing.assert_array_equal(np.asarray(leaf_a), np.asarray(leaf_b))
    assert not np.array_equal(np.asarray(a.p_B_measured), np.asarray(c.p_B_measured))
    assert int(a.nonfinite_sample) == -1
    # the controller saw the filtered, noisy channel, not the true pressure
    deviation = np.asarray(a.p_B_measured) - np.asarray(a.states.p_B)[:-1]
    assert np.std(deviation) > 100.0
    # the move happened: 20 mm within 0.3 mm at the end
    assert abs(float(a.states.x[-1]) - 0.02) < 3e-4


def test_per_sample_noise_keys_are_the_split_keys():
    """The loop derives sample k's key as fold_in(key, k) inside the scan (no (N,) key array
    per scenario); under JAX's default partitionable threefry that is split(key, N)[k], the
    keys earlier versions drew, so recorded results stay bit for bit the same."""
    key = jax.random.fold_in(jax.random.key(3), 17)
    split = jax.random.key_data(jax.random.split(key, 3000))
    folded = jax.random.key_data(jax.vmap(lambda k: jax.random.fold_in(key, k))(
        jnp.arange(3000)))
    np.testing.assert_array_equal(split, folded)


def test_vmap_over_masses_equals_single_runs(params, run_two_valve):
    gains = preset_gains("two-valve")
    xr, vr = jnp.asarray(SHORT.x_ref), jnp.asarray(SHORT.v_ref)
    masses = jnp.asarray([2.0, 8.0])
    batched = jax.jit(jax.vmap(lambda m: simulate_closed_loop(
        FullModel(), with_mass(params, m), build_controller("two-valve"), gains, xr, vr,
        jax.random.key(3))))(masses)
    for i, m in enumerate([2.0, 8.0]):
        single = run_two_valve(with_mass(params, m), gains, xr, vr, jax.random.key(3))
        np.testing.assert_allclose(np.asarray(batched.states.x[i]), np.asarray(single.states.x),
                                   rtol=0, atol=1e-12)
    assert not np.allclose(np.asarray(batched.states.x[0]), np.asarray(batched.states.x[1]))


def _loss_function(kind, params):
    controller = build_controller(kind)
    xr, vr = jnp.asarray(SHORT.x_ref), jnp.asarray(SHORT.v_ref)

    def loss(gains):
        result = simulate_closed_loop(FullModel(), params, controller, gains, xr, vr,
                                      jax.random.key(0), sensors=Sensors(ideal=True))
        return jnp.mean((result.states.x[1:] - xr) ** 2) * 1e6

    return loss


@pytest.mark.parametrize("kind", ["classical", "two-valve", "scheduled"])
def test_gradients_of_every_gain_agree_with_central_differences(params, kind):
    """Reverse mode through 0.4 s of closed loop (ideal sensors) against central differences.
    (The scheduled controller: every multiplier, through the schedule and the mass estimate.)

    The freeze-zone width enters only through the hard test |e_x| < freeze (eqs 3.3, 3.4):
    its exact derivative is zero almost everywhere, while a finite difference sees the
    freeze instant move. The simulator keeps the switch exact; a smooth surrogate for tuning
    belongs to the objective (the tuning issue). So `freeze` is checked to be exactly 0 in AD.
    """
    loss = _loss_function(kind, params)
    gains = preset_gains(kind)
    value, grad = jax.jit(jax.value_and_grad(loss))(gains)
    names = gain_names(kind)
    step = 1e-4

    def shifted(sign):
        return [dataclasses.replace(gains, **{n: getattr(gains, n) * (1 + sign * step)})
                for n in names]

    stacked = jax.tree_util.tree_map(lambda *l: jnp.stack(l), *(shifted(1) + shifted(-1)))
    values = np.asarray(jax.jit(jax.vmap(loss))(stacked))
    k = len(names)
    assert np.isfinite(float(value)) and float(value) > 0
    for i, name in enumerate(names):
        g = float(getattr(grad, name))
        assert np.isfinite(g), name
        if name == "freeze":
            assert g == 0.0
            continue
        h = step * float(getattr(gains, name))
        fd = (values[i] - values[k + i]) / (2 * h)
        scale = abs(float(value)) / abs(float(getattr(gains, name)))  # a relevant size
        assert abs(g - fd) <= 0.02 * abs(fd) + 1e-4 * scale, (name, g, fd)

"""Reverse-mode gradients against central finite differences; jit, vmap, retracing, float32."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from servopneu_jax._precision import cast_tree
from servopneu_jax.plant.friction import stribeck_level
from servopneu_jax.plant.models import FullModel, PlantState
from servopneu_jax.plant.params import with_mass
from servopneu_jax.sim.open_loop import simulate_open_loop

N_SAMPLES = 1000  # a 1-s horizon


def _sliding_start(params):
    """A piston already sliding forward (z at its steady value), so that the 1-s run stays in
    the smooth sliding regime: no stick, no stop (finite differences need a smooth loss)."""
    v0 = jnp.asarray(0.1)
    z0 = stribeck_level(v0, params.friction) / params.friction.sigma0
    return PlantState(x=jnp.asarray(-0.15), v=v0, p_A=jnp.asarray(3.3e5), p_B=jnp.asarray(2.9e5),
                      T_A=params.air.T_amb, T_B=params.air.T_amb, z=z0)


def _commands():
    t = jnp.arange(N_SAMPLES) * 1e-3
    return 4.62 + 0.05 * jnp.sin(6.0 * t), 4.25 - 0.05 * jnp.sin(4.0 * t)


def _loss(params):
    u_A, u_B = _commands()
    states = simulate_open_loop(FullModel(), params, _sliding_start(params), u_A, u_B).states
    return (jnp.mean(jnp.square(states.x / 0.1)) + jnp.mean(jnp.square(states.v))
            + jnp.mean(jnp.square((states.p_A - states.p_B) / 1e5)) + jnp.mean(states.T_B / 300.0))


def test_open_loop_gradient_matches_central_differences_for_every_parameter(params):
    u_A, u_B = _commands()
    states = simulate_open_loop(FullModel(), params, _sliding_start(params), u_A, u_B).states
    assert float(jnp.min(states.v)) > 0.0 and float(jnp.max(states.x)) < 0.2  # smooth regime
    leaves, treedef = jax.tree_util.tree_flatten(params)
    loss_of_leaves = jax.jit(lambda ls: _loss(jax.tree_util.tree_unflatten(treedef, ls)))
    gradient = jax.jit(jax.grad(lambda ls: _loss(jax.tree_util.tree_unflatten(treedef, ls))))(leaves)

    def perturbed(index, delta):
        return [leaf + delta if i == index else leaf for i, leaf in enumerate(leaves)]

    checked = 0
    for i, leaf in enumerate(leaves):
        step = 1e-4 * abs(float(leaf)) if float(leaf) != 0 else 1e-8
        fd = (float(loss_of_leaves(perturbed(i, step))) - float(loss_of_leaves(perturbed(i, -step)))) / (2 * step)
        ad = float(gradient[i])
        # sensitivity of the loss (~1) to a relative change of the parameter; below 1e-6 the
        # finite difference is round-off (measured: 42 leaves, 28 above 1e-5, 14 below 1e-7)
        scale = abs(fd) * abs(float(leaf))
        if scale < 1e-6:
            assert abs(ad * float(leaf)) < 1e-6, f"leaf {i}: AD {ad} where FD {fd}"
            continue
        assert ad == pytest.approx(fd, rel=1e-3), f"leaf {i}: AD {ad}, FD {fd}"
        checked += 1
    assert checked >= 20  # most physical parameters matter to this loss


def test_jit_vmap_over_mass_and_position_without_retracing(params):
    traces = []

    @jax.jit
    def final_position(mass, x0):
        traces.append(1)
        p = with_mass(params, mass)
        state = eqx.tree_at(lambda s: s.x, _sliding_start(p), x0)
        u_A, u_B = _commands()
        return simulate_open_loop(FullModel(), p, state, u_A[:200], u_B[:200]).states.x[-1]

    batched = jax.jit(jax.vmap(final_position))
    masses = jnp.array([2.0, 4.0, 6.0, 8.0])
    positions = jnp.array([-0.15, -0.05, 0.0, 0.05])
    first = batched(masses, positions)
    count = len(traces)
    second = batched(masses * 1.01, positions)
    assert len(traces) == count  # no retrace on a second call with new values
    singles = [float(final_position(m, x)) for m, x in zip(masses, positions)]
    np.testing.assert_allclose(first, singles, rtol=1e-12)
    assert np.all(np.asarray(second) != np.asarray(first))
    assert len(set(np.round(np.asarray(first), 9))) == 4  # each lane is its own scenario


def test_float32_runs_and_tracks_float64(params):
    u_A, u_B = _commands()
    state = _sliding_start(params)
    run = jax.jit(lambda p, s: simulate_open_loop(FullModel(), p, s, u_A[:300], u_B[:300]).states)
    double = run(params, state)
    single = run(cast_tree(params, jnp.float32), cast_tree(state, jnp.float32))
    assert single.x.dtype == jnp.float32
    assert bool(jnp.all(jnp.isfinite(single.x)))
    assert float(jnp.max(jnp.abs(single.x - double.x))) < 1e-4
    assert float(jnp.max(jnp.abs(single.p_A - double.p_A) / double.p_A)) < 1e-3

"""Open-loop simulation: a `lax.scan` of the fixed-step integrator over held commands."""

import equinox as eqx
import jax
import jax.numpy as jnp

from servopneu_jax.plant.models import PlantState
from servopneu_jax.sim.finite import keep_last_finite
from servopneu_jax.sim.integrator import FixedStepIntegrator


class OpenLoopResult(eqx.Module):
    """Trajectory of an open-loop run.

    **Fields:** `states` a `PlantState` of arrays of shape (N + 1,): the initial state, then
    the state after each sample; `nonfinite_sample` the index of the first sample whose state
    went non-finite (-1 if none). From that sample on, `states` repeats the last finite state,
    so a failure is reported, never silent NaN.

    Example (10 samples held at the rest state's commands: nothing moves, nothing fails):

    >>> from servopneu_jax.plant.equilibrium import rest_state
    >>> from servopneu_jax.plant.models import FullModel
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> rest = rest_state(4.4, 4.428, params).state
    >>> result = simulate_open_loop(FullModel(), params, rest, jnp.full(10, 4.4),
    ...                             jnp.full(10, 4.428))
    >>> result.states.x.shape, abs(float(result.states.x[-1])) < 1e-12, int(result.nonfinite_sample)
    ((11,), True, -1)
    """

    states: PlantState
    nonfinite_sample: jnp.ndarray


def simulate_open_loop(
    model, params, initial_state, u_A, u_B, F_ext=None, *, integrator=FixedStepIntegrator()
):
    """Simulate the plant under commands held one sample each.

    **Arguments:** `model` (`FullModel()` or `ReducedModel()`); `params` (`PlantParams`);
    `initial_state` (`PlantState`); `u_A`, `u_B` valve commands [V], shape (N,), clipped to
    0-10 V by the plant; `F_ext` external force [N], shape (N,) or None; `integrator`.

    **Returns:** `OpenLoopResult` with N + 1 states (1 ms apart by default).

    Works under `jit`, `vmap` and `grad`; the scan body is checkpointed so that reverse-mode
    memory stays bounded over long horizons (NUMERICS.md).

    Example (valve A opened by 1 V, valve B closed by 1 V, for 0.2 s):

    >>> import jax.numpy as jnp
    >>> from servopneu_jax.plant.equilibrium import rest_state
    >>> from servopneu_jax.plant.models import FullModel
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> start = rest_state(4.4, 4.428, params).state
    >>> u_A, u_B = jnp.full(200, 5.4), jnp.full(200, 3.428)
    >>> run = simulate_open_loop(FullModel(), params, start, u_A, u_B)
    >>> run.states.x.shape, bool(run.states.x[-1] > 0.01)
    ((201,), True)
    """
    if F_ext is None:
        F_ext = jnp.zeros_like(u_A)

    @jax.checkpoint
    def body(carry, commands):
        state, failed_at, index = carry
        new_state = integrator.step(model, state, *commands, params)
        state, failed_at = keep_last_finite(new_state, state, failed_at, index)
        return (state, failed_at, index + 1), state

    carry0 = (initial_state, jnp.asarray(-1), jnp.asarray(1))
    (_, failed_at, _), states = jax.lax.scan(body, carry0, (u_A, u_B, F_ext))
    states = jax.tree_util.tree_map(
        lambda first, rest: jnp.concatenate([first[None], rest]), initial_state, states
    )
    return OpenLoopResult(states=states, nonfinite_sample=failed_at)

"""Non-finite states are reported, never propagated: the shared rule of every simulation scan."""

import jax
import jax.numpy as jnp


def is_finite(tree):
    """True when every leaf of `tree` is finite.

    Example:

    >>> bool(is_finite({"x": jnp.ones(2), "p": jnp.array(jnp.nan)}))
    False
    """
    leaves = jax.tree_util.tree_leaves(tree)
    return jnp.all(jnp.stack([jnp.all(jnp.isfinite(leaf)) for leaf in leaves]))


def keep_last_finite(new_state, state, failed_at, index):
    """(state to carry, failed_at) after one scan step.

    The first time `new_state` is non-finite, `failed_at` becomes `index` (its position in the
    returned trajectory of N + 1 states: the initial state is 0); from then on the last finite
    state is repeated.

    Example (the 3rd state of a scan is NaN: reported at index 3, the last finite one kept):

    >>> state, failed_at = keep_last_finite(jnp.array(jnp.nan), jnp.array(1.0), jnp.array(-1), 3)
    >>> float(state), int(failed_at)
    (1.0, 3)
    """
    healthy = failed_at < 0
    finite = is_finite(new_state)
    failed_at = jnp.where(healthy & ~finite, index, failed_at)
    keep = healthy & finite
    state = jax.tree_util.tree_map(lambda n, o: jnp.where(keep, n, o), new_state, state)
    return state, failed_at

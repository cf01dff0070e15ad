"""Numerical precision policy: float64 by default.

The stiff LuGre loop and the finite-difference checks need double precision, so importing
`servopneu_jax` enables JAX's x64 mode (see NUMERICS.md). float32 stays selectable per call:
cast parameters and states with `cast_tree(tree, jnp.float32)`.
"""

import jax
import jax.numpy as jnp

jax.config.update("jax_enable_x64", True)


def cast_tree(tree, dtype):
    """Cast every floating-point array leaf of a pytree to `dtype` (float32 or float64)."""
    return jax.tree_util.tree_map(
        lambda leaf: jnp.asarray(leaf, dtype)
        if jnp.issubdtype(jnp.asarray(leaf).dtype, jnp.floating)
        else leaf,
        tree,
    )

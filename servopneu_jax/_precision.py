"""Numerical precision policy: float64 by default.

The stiff LuGre loop and the finite-difference checks need double precision, so importing
`servopneu_jax` enables JAX's x64 mode (see NUMERICS.md). float32 is selectable:
- for a whole process (the closed loop, sweeps, benchmarks): `use_precision("float32")`
  before anything is computed, which turns x64 off so every default float is float32;
- per call for the open-loop plant: `cast_tree(params_or_state, jnp.float32)`.
"""

import jax
import jax.numpy as jnp

jax.config.update("jax_enable_x64", True)


PRECISIONS = ("float64", "float32")


def use_precision(name):
    """Make `name` ('float64' | 'float32') the default float of this process.

    Example (anything else is refused; switching is shown in NUMERICS.md, not here, since it
    changes the whole process):

    >>> use_precision("float16")
    Traceback (most recent call last):
    ...
    ValueError: unknown precision 'float16'; expected float64 or float32
    """
    if name not in PRECISIONS:
        raise ValueError(f"unknown precision {name!r}; expected float64 or float32")
    jax.config.update("jax_enable_x64", name == "float64")


def current_precision():
    """'float64' or 'float32': the default float of this process.

    Example (the package's default):

    >>> current_precision()
    'float64'
    """
    return "float64" if jax.config.jax_enable_x64 else "float32"


def cast_tree(tree, dtype):
    """Cast every floating-point array leaf of a pytree to `dtype` (float32 or float64).

    Example (integer leaves are left alone):

    >>> tree = cast_tree({"x": jnp.ones(2), "n": jnp.arange(2)}, jnp.float32)
    >>> str(tree["x"].dtype), str(tree["n"].dtype)
    ('float32', 'int64')
    """
    return jax.tree_util.tree_map(
        lambda leaf: jnp.asarray(leaf, dtype)
        if jnp.issubdtype(jnp.asarray(leaf).dtype, jnp.floating)
        else leaf,
        tree,
    )

"""servopneu-jax: a differentiable JAX simulator of the thesis's two-valve servo-pneumatic system."""

from servopneu_jax import _precision  # noqa: F401  (float64 by default)

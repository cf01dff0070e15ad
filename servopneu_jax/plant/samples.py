"""A batch of plants for robust sweeps and tunings: scenario g runs on plant g mod count.

Made by `identify.fitted_plant.sample_plants` from an identification result (the plants the
trace cannot tell apart); accepted wherever a sweep or a tuning takes its plant parameters
(`sweep.scenario_lane`, `tune.objective.make_lane_loss`), through `plant_of_scenario`.
"""

import equinox as eqx
import jax


class PlantSamples(eqx.Module):
    """`stacked`: a `PlantParams` whose leaves carry a leading axis of `count` plants (plant 0
    the nominal one); all share one friction law (a static field).

    Example (two plants, 4 and 6 kg: scenario g runs on plant g mod 2):

    >>> import jax.numpy as jnp
    >>> from servopneu_jax.plant.params import thesis_params
    >>> plants = jax.tree_util.tree_map(lambda *leaves: jnp.stack(leaves),
    ...                                 thesis_params(m=4.0), thesis_params(m=6.0))
    >>> samples = PlantSamples(stacked=plants, count=2)
    >>> [float(samples.pick(g).m) for g in range(3)]
    [4.0, 6.0, 4.0]
    """

    stacked: object
    count: int = eqx.field(static=True)

    def pick(self, index):
        """The plant of scenario `index` (an int or a traced integer): plant index mod count.

        Example (under jit, with a traced index):

        >>> import jax.numpy as jnp
        >>> from servopneu_jax.plant.params import thesis_params
        >>> plants = jax.tree_util.tree_map(lambda *leaves: jnp.stack(leaves),
        ...                                 thesis_params(m=4.0), thesis_params(m=6.0))
        >>> samples = PlantSamples(stacked=plants, count=2)
        >>> float(jax.jit(lambda g: samples.pick(g).m)(3))
        6.0
        """
        return jax.tree_util.tree_map(lambda leaf: leaf[index % self.count], self.stacked)

    def nominal(self):
        """Plant 0.

        Example:

        >>> import jax.numpy as jnp
        >>> from servopneu_jax.plant.params import thesis_params
        >>> plants = jax.tree_util.tree_map(lambda *leaves: jnp.stack(leaves),
        ...                                 thesis_params(m=4.0), thesis_params(m=6.0))
        >>> samples = PlantSamples(stacked=plants, count=2)
        >>> float(samples.nominal().m)
        4.0
        """
        return self.pick(0)


def plant_of_scenario(params, index):
    """The plant scenario `index` runs on: `params` itself, or its pick if a `PlantSamples`.

    Example:

    >>> from servopneu_jax.plant.params import thesis_params
    >>> float(plant_of_scenario(thesis_params(m=2.0), 5).m)
    2.0
    """
    return params.pick(index) if isinstance(params, PlantSamples) else params


def nominal_plant(params):
    """`params` itself, or plant 0 of a `PlantSamples` (what a single run should use).

    Example:

    >>> from servopneu_jax.plant.params import thesis_params
    >>> float(nominal_plant(thesis_params()).m)
    4.0
    """
    return params.nominal() if isinstance(params, PlantSamples) else params

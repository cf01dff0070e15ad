"""Gain classes that extend the two-valve gains with more named scalars.

A controller built on the two-valve controller (gain scheduling, fine positioning) keeps its
gains as one flat module of scalar arrays, so that gains files, presets and the tuning treat
it as any other controller: every field is a named number.
"""

import dataclasses

import equinox as eqx
import jax.numpy as jnp

from servopneu_jax.control.two_valve import TwoValveGains

TWO_VALVE_NAMES = tuple(TwoValveGains.__dataclass_fields__)


def extended_gains(name, module, extra, doc):
    """An `eqx.Module` class `name` with the two-valve gains (their defaults: Tables 3.2, 3.3)
    and the fields of `extra` ({field: default}); `module` is the defining module's name.

    Example:

    >>> Demo = extended_gains("Demo", __name__, {"push": 2.0}, "Two-valve gains and a push [N].")
    >>> gains = Demo()
    >>> float(gains.K_pos), float(gains.push), Demo.__doc__
    (35.0, 2.0, 'Two-valve gains and a push [N].')
    """
    names = TWO_VALVE_NAMES + tuple(extra)
    namespace = {"__annotations__": {field: jnp.ndarray for field in names}, "__doc__": doc,
                 "__module__": module}
    namespace.update({field: getattr(TwoValveGains, field) for field in TWO_VALVE_NAMES})
    namespace.update(extra)
    return type(name, (eqx.Module,), namespace)


def extend_two_valve(kind, gains, preset=None):
    """Gains of `kind` (a two-valve kind) with the two-valve values of `gains` and the values of
    the kind's `preset` (default: its default preset) for the rest (e.g. schedule multipliers 1,
    the fine-positioning settings).

    Example (the thesis's specific two-valve gains finished by fine positioning):

    >>> from servopneu_jax.control.presets import preset_gains
    >>> gains = extend_two_valve("fine", preset_gains("two-valve", "specific"))
    >>> float(gains.K_pos), float(gains.preload)
    (42.0, 0.8)
    """
    from servopneu_jax.control.presets import preset_gains

    return dataclasses.replace(preset_gains(kind, preset),
                               **{field: getattr(gains, field) for field in TWO_VALVE_NAMES})


def two_valve_part(gains):
    """The `TwoValveGains` inside extended gains.

    Example:

    >>> from servopneu_jax.control.presets import preset_gains
    >>> part = two_valve_part(preset_gains("fine"))
    >>> type(part).__name__, float(part.K_pos)
    ('TwoValveGains', 35.0)
    """
    return TwoValveGains(**{field: getattr(gains, field) for field in TWO_VALVE_NAMES})

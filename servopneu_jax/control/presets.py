"""The controllers by name, and the thesis's gain presets.

- `classical`: the PI-D of Table 3.1 (one tuning: `universal`).
- `two-valve`: the developed controller; `universal` = Tables 3.2 and 3.3, `specific` =
  Table 4.4 (S-curves at 4 kg: K_pos = 42 1/s, K_ep = 0.8 V/bar, freeze zone +-0.3 mm).
- `state-feedback`: LQR on the linearised plant with both valves as inputs (beyond the
  thesis, `control/state_feedback.py`); `lqr` = the default `LQRWeights` at 4 kg, mid-stroke.
- `scheduled`: the two-valve controller with five gains scheduled over position and an online
  payload estimate (`control/scheduled.py`); `universal` = Tables 3.2 and 3.3 with every
  schedule multiplier 1 (the unscheduled controller).
- `decoupled`: a force loop and a level loop behind a constant decoupler (`control/decoupled.py`);
  `design` = `design_gains` at 4 kg, mid-stroke (8 Hz force-loop PD, K_F = 250 1/s).
"""

import dataclasses
import math

import jax.numpy as jnp

from servopneu_jax.control.classical import ClassicalGains, ClassicalPID
from servopneu_jax.control.decoupled import DecoupledController, DecoupledGains, design_gains
from servopneu_jax.control.scheduled import ScheduledController, ScheduledGains
from servopneu_jax.control.state_feedback import (
    StateFeedbackController,
    StateFeedbackGains,
    lqr_gains,
)
from servopneu_jax.control.two_valve import TwoValveController, TwoValveGains
from servopneu_jax.io.errors import InputError

CONTROLLER_KINDS = ("classical", "two-valve", "state-feedback", "scheduled", "decoupled")
#: The kinds built on the two-valve controller, which take its switching `strategy`.
TWO_VALVE_KINDS = ("two-valve", "scheduled")


def _lqr_preset():
    from servopneu_jax.plant.params import thesis_params, with_mass

    return lqr_gains(with_mass(thesis_params(), 4.0))


def _decoupled_preset():
    from servopneu_jax.plant.params import thesis_params, with_mass

    return design_gains(with_mass(thesis_params(), 4.0))


PRESETS = {
    "classical": {"universal": ClassicalGains()},
    "two-valve": {
        "universal": TwoValveGains(),
        "specific": TwoValveGains(K_pos=42.0, K_ep=0.8, freeze=3e-4),
    },
    "state-feedback": {"lqr": _lqr_preset},  # designed on demand (a Riccati solve)
    "scheduled": {"universal": ScheduledGains()},
    "decoupled": {"design": _decoupled_preset},
}
DEFAULT_PRESETS = {"classical": "universal", "two-valve": "universal", "state-feedback": "lqr",
                   "scheduled": "universal", "decoupled": "design"}

GAIN_CLASSES = {"classical": ClassicalGains, "two-valve": TwoValveGains,
                "state-feedback": StateFeedbackGains, "scheduled": ScheduledGains,
                "decoupled": DecoupledGains}


def check_kind(kind):
    if kind not in CONTROLLER_KINDS:
        raise InputError(f"unknown controller {kind!r}: use one of {', '.join(CONTROLLER_KINDS)}")
    return kind


def gain_names(kind):
    """The gain names of a controller kind, in their table order."""
    return tuple(field.name for field in dataclasses.fields(GAIN_CLASSES[check_kind(kind)]))


def preset_gains(kind, preset=None):
    """Gains of a named preset (default: the kind's `DEFAULT_PRESETS`), as float64 arrays."""
    presets = PRESETS[check_kind(kind)]
    preset = DEFAULT_PRESETS[kind] if preset is None else preset
    if preset not in presets:
        raise InputError(f"the {kind} controller has no preset {preset!r} "
                         f"(available: {', '.join(presets)})")
    gains = presets[preset]
    gains = gains() if callable(gains) else gains
    return GAIN_CLASSES[kind](**{name: jnp.asarray(getattr(gains, name), dtype=float)
                                 for name in gain_names(kind)})


def gains_from_dict(kind, values, where="gains"):
    """Gains from a {name: number} mapping; missing or extra names are refused."""
    names = gain_names(kind)
    missing = [n for n in names if n not in values]
    extra = [n for n in values if n not in names]
    if missing or extra:
        parts = []
        if missing:
            parts.append(f"missing {', '.join(missing)}")
        if extra:
            parts.append(f"unknown {', '.join(extra)}")
        raise InputError(f"{where}: the {kind} controller's gains are {', '.join(names)}; "
                         + "; ".join(parts))
    for name in names:
        value = values[name]
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            raise InputError(f"{where}: gain {name} must be a finite number, got {value!r}")
    return GAIN_CLASSES[kind](**{n: jnp.asarray(float(values[n])) for n in names})


def gains_to_dict(gains):
    return {field.name: float(getattr(gains, field.name)) for field in dataclasses.fields(gains)}


def build_controller(kind, **settings):
    """The controller module of a kind (settings: see `ClassicalPID`, `TwoValveController`,
    `StateFeedbackController`; the scheduled controller takes the two-valve settings)."""
    if check_kind(kind) == "classical":
        return ClassicalPID(**settings)
    if kind == "state-feedback":
        return StateFeedbackController(**settings)
    if kind == "scheduled":
        return ScheduledController(two_valve=TwoValveController(**settings))
    if kind == "decoupled":
        return DecoupledController(**settings)
    return TwoValveController(**settings)

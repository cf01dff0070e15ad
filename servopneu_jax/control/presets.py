"""The controllers by name, and the thesis's gain presets.

- `classical`: the PI-D of Table 3.1 (one tuning: `universal`).
- `two-valve`: the developed controller; `universal` = Tables 3.2 and 3.3, `specific` =
  Table 4.4 (S-curves at 4 kg: K_pos = 42 1/s, K_ep = 0.8 V/bar, freeze zone +-0.3 mm);
  `tuned` = the universal random-search tuning (tuning/universal/baseline.json, shipped as
  data/gains/two_valve_tuned.json).
- `state-feedback`: LQR on the linearised plant with both valves as inputs (beyond the
  thesis, `control/state_feedback.py`); `lqr` = the default `LQRWeights` at 4 kg, mid-stroke.
- `scheduled`: the two-valve controller with five gains scheduled over position and an online
  payload estimate (`control/scheduled.py`); `universal` = Tables 3.2 and 3.3 with every
  schedule multiplier 1 (the unscheduled controller); `payload` = the payload schedule found
  on top of the `tuned` two-valve gains (tuning/scheduled/search_payload.json, shipped as
  data/gains/scheduled_payload.json).
- `fine`: the two-valve controller's moves finished by planned slips at standstill
  (`control/fine_positioning.py`); `universal` = Tables 3.2 and 3.3 with `FINE_DEFAULTS`;
  `first` = the same with `FIRST_FINE_SETTINGS` (the settings of the first studies).
- `volume-scaled`: the two-valve controller with its loop gains held at their mid-stroke
  values along the stroke (`TwoValveController(volume_scaling=True)`, beyond the thesis,
  `control/two_valve.py`); `universal`, `specific` = the two-valve presets' gains; `tuned` =
  its universal tuning (tuning/volume_scaled/refined_wide.json, shipped as
  data/gains/volume_scaled_tuned.json).
- `decoupled`: a force loop and a level loop behind a constant decoupler (`control/decoupled.py`);
  `design` = `design_gains` at 4 kg, mid-stroke (8 Hz force-loop PD, K_F = 250 1/s).
"""

import dataclasses
import math
from importlib import resources

import jax.numpy as jnp

from servopneu_jax.control.classical import ClassicalGains, ClassicalPID
from servopneu_jax.control.decoupled import DecoupledController, DecoupledGains, design_gains
from servopneu_jax.control.fine_positioning import (
    FIRST_FINE_SETTINGS,
    FineController,
    FineGains,
)
from servopneu_jax.control.scheduled import ScheduledController, ScheduledGains
from servopneu_jax.control.state_feedback import (
    StateFeedbackController,
    StateFeedbackGains,
    lqr_gains,
)
from servopneu_jax.control.two_valve import TwoValveController, TwoValveGains
from servopneu_jax.io.errors import InputError

CONTROLLER_KINDS = ("classical", "two-valve", "state-feedback", "scheduled", "decoupled", "fine",
                    "volume-scaled")
#: The kinds built on the two-valve controller, which take its switching `strategy`.
TWO_VALVE_KINDS = ("two-valve", "scheduled", "fine", "volume-scaled")


def _lqr_preset():
    from servopneu_jax.plant.params import thesis_params, with_mass

    return lqr_gains(with_mass(thesis_params(), 4.0))


def _packaged(name):
    """A preset shipped as a gains file in servopneu_jax/data/gains/ (written by a study)."""

    def load():
        from servopneu_jax.io.gains_json import read_gains_json

        with resources.as_file(resources.files("servopneu_jax.data") / "gains" / name) as path:
            return read_gains_json(path)[1]

    return load


def _decoupled_preset():
    from servopneu_jax.plant.params import thesis_params, with_mass

    return design_gains(with_mass(thesis_params(), 4.0))


PRESETS = {
    "classical": {"universal": ClassicalGains()},
    "two-valve": {
        "universal": TwoValveGains(),
        "specific": TwoValveGains(K_pos=42.0, K_ep=0.8, freeze=3e-4),
        "tuned": _packaged("two_valve_tuned.json"),
    },
    "state-feedback": {"lqr": _lqr_preset},  # designed on demand (a Riccati solve)
    "scheduled": {"universal": ScheduledGains(), "payload": _packaged("scheduled_payload.json")},
    "decoupled": {"design": _decoupled_preset},
    "fine": {"universal": FineGains(), "first": FineGains(**FIRST_FINE_SETTINGS)},
    "volume-scaled": {"universal": TwoValveGains(),
                      "specific": TwoValveGains(K_pos=42.0, K_ep=0.8, freeze=3e-4),
                      "tuned": _packaged("volume_scaled_tuned.json")},
}
DEFAULT_PRESETS = {"classical": "universal", "two-valve": "universal", "state-feedback": "lqr",
                   "scheduled": "universal", "decoupled": "design", "fine": "universal",
                   "volume-scaled": "universal"}

GAIN_CLASSES = {"classical": ClassicalGains, "two-valve": TwoValveGains,
                "state-feedback": StateFeedbackGains, "scheduled": ScheduledGains,
                "decoupled": DecoupledGains, "fine": FineGains, "volume-scaled": TwoValveGains}


def check_kind(kind):
    """The controller kind, or InputError naming the known kinds.

    Example:

    >>> check_kind("fine")
    'fine'
    """
    if kind not in CONTROLLER_KINDS:
        raise InputError(f"unknown controller {kind!r}: use one of {', '.join(CONTROLLER_KINDS)}")
    return kind


def gain_names(kind):
    """The gain names of a controller kind, in their table order (Tables 3.1-3.3; the
    fields of its gains module, which a gains file must name exactly).

    Example:

    >>> gain_names("two-valve")
    ('K_P', 'Ti_P', 'K_v', 'K_pa', 'Ta_P', 'freeze', 'K_pos', 'K_vel', 'K_d', 'K_ep')
    """
    return tuple(field.name for field in dataclasses.fields(GAIN_CLASSES[check_kind(kind)]))


def preset_gains(kind, preset=None):
    """Gains of a named preset (default: the kind's `DEFAULT_PRESETS`), as float64 arrays.

    Example (Table 4.4's specific tuning):

    >>> float(preset_gains("two-valve", "specific").K_pos)
    42.0
    """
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
    """Gains from a {name: number} mapping; missing or extra names are refused.

    Example:

    >>> float(gains_from_dict("classical", gains_to_dict(preset_gains("classical"))).K)
    85.0
    >>> gains_from_dict("classical", {"K_p": 1})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: gains: the classical controller's gains are ...
    """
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
    """{gain name: float} of a gains module (the `gains` object of a gains file).

    Example (Table 3.1):

    >>> gains_to_dict(preset_gains("classical"))
    {'K': 85.0, 'K_d': 3.9, 'T_i': 0.12, 'T_a': 0.04, 'dead_zone': 0.003}
    """
    return {field.name: float(getattr(gains, field.name)) for field in dataclasses.fields(gains)}


def build_controller(kind, **settings):
    """The controller module of a kind (settings: see `ClassicalPID`, `TwoValveController`,
    `StateFeedbackController`; the scheduled and fine controllers take the two-valve ones).

    Example:

    >>> build_controller("two-valve", strategy=1).strategy
    1
    """
    if check_kind(kind) == "classical":
        return ClassicalPID(**settings)
    if kind == "state-feedback":
        return StateFeedbackController(**settings)
    if kind == "scheduled":
        return ScheduledController(two_valve=TwoValveController(**settings))
    if kind == "decoupled":
        return DecoupledController(**settings)
    if kind == "fine":
        return FineController(two_valve=TwoValveController(**settings))
    if kind == "volume-scaled":
        return TwoValveController(**{**settings, "volume_scaling": True})
    return TwoValveController(**settings)

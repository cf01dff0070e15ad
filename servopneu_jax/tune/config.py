"""Tuning configuration: a TOML file with the sections [tune], [scenarios], [objective] and
[validation]; every key is checked, unknown keys and impossible ranges are refused.

    [tune]        controller, preset (start gains), start_gains (a gains JSON, optional;
                  a relative path is relative to the configuration file),
                  tuned (gain names; default: all but the hard switches), method ("adam":
                  the gradient loop, `loop.py`; "random-search": the (1 + population)
                  search of `random_search.py`, `steps` generations of step size `sigma`),
                  seed, steps, batch, learning_rate, warmup, clip, lane_clip,
                  validate_every, patience, checkpoint_every, population, sigma,
                  explore, explore_spread (the random search's global phase: `explore`
                  candidates uniform within +-explore_spread in log-gain, each scored on
                  the validation grid, `random_search.py`),
                  volume_scaling (the two-valve kinds on the volume-scaled loop,
                  `control/two_valve.py`; written into the gains file's "settings")
    [scenarios]   training distribution: masses = [lo, hi] kg, positions = [lo, hi] m,
                  amplitudes = [lo, hi] m (magnitude log-uniform, sign random),
                  step_fraction (share of step moves), dwell [s]
    [objective]   weights ess, overshoot, tracking, activity, saturation, oscillation;
                  scales ess_scale [m], overshoot_scale [%], tracking_scale [m],
                  oscillation_scale [m]; relaxations ess_temperature_start/end [m],
                  scenario_temperature (soft maximum over scenarios), mean_weight,
                  log_losses (each scenario as log(1 + L))
    [validation]  held-out grid: masses, positions, amplitudes (lists as in `sweep`), seed,
                  shapes (["scurve", "step"]); the score's overshoot_weight (1) and
                  instability_weight (2) (`loop.validation_score`)
    [plant]       optional; used with `tune --plant FIT.json` (identify/fitted_plant.py):
                  samples (plants drawn from the fit, the nominal one first), seed,
                  unidentified_range (R: an unidentified parameter spans value/R..value*R)
"""

import dataclasses
import math
import os

from servopneu_jax.control.decoupled import DESIGN_CONSTANTS
from servopneu_jax.control.fine_positioning import FINE_DEFAULTS
from servopneu_jax.control.presets import PRESETS, TWO_VALVE_KINDS, check_kind, gain_names
from servopneu_jax.io.errors import InputError, check_seed
from servopneu_jax.io.params_toml import read_toml_document

METHODS = ("adam", "random-search")
FINE_SWITCHES = tuple(FINE_DEFAULTS)  # fine positioning: its mode thresholds and force loops
#: Gains that act through a hard switch (zero AD gradient): held at their start value unless
#: named in `tuned` (the gradient-free baseline may still move them).
HARD_SWITCH_GAINS = {"two-valve": ("freeze",), "classical": ("dead_zone",),
                     "state-feedback": ("freeze",), "scheduled": ("freeze",),
                     "decoupled": ("freeze",), "fine": ("freeze",) + FINE_SWITCHES,
                     "volume-scaled": ("freeze",)}
#: Design constants held unless named in `tuned`: the state feedback's operating point, the
#: decoupler with its operating point.
HELD_GAINS = {"state-feedback": ("u_A0", "u_B0", "p_A0", "p_B0"),
              "decoupled": DESIGN_CONSTANTS}


@dataclasses.dataclass(frozen=True)
class TuneSection:
    """[tune]: what is tuned and how (module docstring); the optimiser's `learning_rate`,
    `clip` (global gradient norm) and `lane_clip` (per scenario), `steps`, `batch`
    (scenarios per step), `warmup` (steps of the learning-rate ramp), `validate_every`,
    `patience` (validations without improvement before stopping), `checkpoint_every` [steps];
    the random search's `population` and `sigma` (log-gain step), and its global phase:
    `explore` candidates uniform within +-`explore_spread` in log-gain (0: none).

    Example (the defaults: Adam, 200 steps of 16 scenarios):

    >>> section = TuneSection()
    >>> section.method, section.steps, section.batch, section.learning_rate
    ('adam', 200, 16, 0.03)
    """

    controller: str = "two-valve"
    preset: str = "universal"
    start_gains: str = ""
    tuned: tuple = ()
    seed: int = 0
    steps: int = 200
    batch: int = 16
    learning_rate: float = 0.03
    warmup: int = 10
    clip: float = 1.0
    lane_clip: float = 3.0
    validate_every: int = 25
    patience: int = 4
    checkpoint_every: int = 5
    method: str = "adam"
    population: int = 7
    sigma: float = 0.2
    explore: int = 0
    explore_spread: float = 1.2
    volume_scaling: bool = False


@dataclasses.dataclass(frozen=True)
class ScenarioSection:
    """[scenarios]: the training distribution, `masses` [kg], `positions` [m], `amplitudes`
    [m] as [low, high] (amplitudes log-uniform in magnitude, random sign), `step_fraction`
    (the share of steps among the moves), `dwell` [s] from one move to the next.

    Example (the defaults span the thesis's payloads and the usable stroke):

    >>> section = ScenarioSection()
    >>> section.masses, section.positions, section.amplitudes
    ((2.0, 8.0), (-0.185, 0.185), (0.001, 0.15))
    """

    masses: tuple = (2.0, 8.0)
    positions: tuple = (-0.185, 0.185)
    amplitudes: tuple = (0.001, 0.15)
    step_fraction: float = 0.25
    dwell: float = 1.5


@dataclasses.dataclass(frozen=True)
class ObjectiveSection:
    """[objective]: the weights of the loss terms (e_ss, overshoot, tracking, command
    activity, saturation, oscillation), their scales (`ess_scale` [m], `overshoot_scale` [%],
    `tracking_scale` [m], `oscillation_scale` [m]) and the relaxations (`tune/objective.py`):
    `ess_temperature_start`/`_end` [m] (the annealed soft e_ss window), `scenario_temperature`
    (the soft maximum over scenarios), `mean_weight` (its blend with the mean), `log_losses`.

    Example (e_ss weighted most, judged against 0.1 mm):

    >>> section = ObjectiveSection()
    >>> section.ess, section.ess_scale, section.log_losses
    (1.0, 0.0001, True)
    """

    ess: float = 1.0
    overshoot: float = 0.3
    tracking: float = 0.05
    activity: float = 0.02
    saturation: float = 0.1
    oscillation: float = 1.0
    ess_scale: float = 1e-4
    overshoot_scale: float = 1.0
    tracking_scale: float = 1e-3
    oscillation_scale: float = 2e-5
    ess_temperature_start: float = 5e-5
    ess_temperature_end: float = 5e-6
    scenario_temperature: float = 1.0
    mean_weight: float = 0.5
    log_losses: bool = True


@dataclasses.dataclass(frozen=True)
class ValidationSection:
    """[validation]: the fixed held-out grid of the early stopping (`masses`, `positions`,
    `amplitudes` as `scenarios.parse_values` reads them), its noise `seed`, the `shapes`, and
    the score's `overshoot_weight` and `instability_weight` (`loop.validation_score`).

    Example:

    >>> section = ValidationSection()
    >>> section.masses, section.shapes, section.seed
    ('2:8:4', ('scurve', 'step'), 1000)
    """

    masses: str = "2:8:4"
    positions: str = "-0.18:0.18:5"
    amplitudes: str = "0.002,0.02,0.12,-0.001,-0.01,-0.06"
    seed: int = 1000
    shapes: tuple = ("scurve", "step")
    overshoot_weight: float = 1.0
    instability_weight: float = 2.0


@dataclasses.dataclass(frozen=True)
class PlantSection:
    """[plant] (optional, with `tune --plant FIT.json`): `samples` plants drawn from an
    identification (the nominal one first), their `seed`, and `unidentified_range` R (an
    unidentified parameter spans value / R .. value x R).

    Example:

    >>> PlantSection().samples, PlantSection().unidentified_range
    (16, 3.0)
    """

    samples: int = 16
    seed: int = 0
    unidentified_range: float = 3.0


@dataclasses.dataclass(frozen=True)
class TuneConfig:
    """A whole tuning configuration: the five sections (`read_config` builds and checks it).

    Example (a configuration with every section at its defaults):

    >>> config = TuneConfig(TuneSection(), ScenarioSection(), ObjectiveSection(),
    ...                     ValidationSection())
    >>> config.tune.controller, config.plant.samples
    ('two-valve', 16)
    """

    tune: TuneSection
    scenarios: ScenarioSection
    objective: ObjectiveSection
    validation: ValidationSection
    plant: PlantSection = PlantSection()

    def as_dict(self):
        """The configuration as nested dicts (as written into the gains file and hashed).

        Example:

        >>> config = TuneConfig(TuneSection(), ScenarioSection(), ObjectiveSection(),
        ...                     ValidationSection())
        >>> list(config.as_dict()), config.as_dict()["tune"]["steps"]
        (['tune', 'scenarios', 'objective', 'validation', 'plant'], 200)
        """
        return dataclasses.asdict(self)


SECTIONS = {"tune": TuneSection, "scenarios": ScenarioSection, "objective": ObjectiveSection,
            "validation": ValidationSection, "plant": PlantSection}
OPTIONAL_SECTIONS = ("plant",)


def _coerce(where, name, default, value):
    """`value` converted to the type of `default`, or an InputError naming where it is."""
    if isinstance(default, bool):
        ok = isinstance(value, bool)
    elif isinstance(default, int):
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif isinstance(default, float):
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) \
            and math.isfinite(value)
        value = float(value) if ok else value
    elif isinstance(default, str):
        ok = isinstance(value, str)
    else:  # tuple
        ok = isinstance(value, list)
        value = tuple(float(v) if isinstance(v, int) and not isinstance(v, bool) else v
                      for v in value) if ok else value
    if not ok:
        raise InputError(f"{where}: {name} = {value!r} has the wrong type "
                         f"(expected {type(default).__name__})")
    return value


def _section(document, name, cls, path):
    if name not in document and name in OPTIONAL_SECTIONS:
        return cls()
    if name not in document:
        raise InputError(f"{path}: missing section [{name}]")
    table = document[name]
    if not isinstance(table, dict):
        raise InputError(f"{path}: [{name}] must be a table")
    fields = {f.name: f.default for f in dataclasses.fields(cls)}
    unknown = [key for key in table if key not in fields]
    if unknown:
        raise InputError(f"{path}: unknown key(s) in [{name}]: {', '.join(unknown)} "
                         f"(known: {', '.join(fields)})")
    values = {key: _coerce(f"{path} [{name}]", key, fields[key], value)
              for key, value in table.items()}
    return cls(**values)


def _check(condition, message):
    if not condition:
        raise InputError(message)


def check_config(config, path):
    """Refuse impossible ranges and names.

    Example:

    >>> config = TuneConfig(TuneSection(steps=0), ScenarioSection(), ObjectiveSection(),
    ...                     ValidationSection())
    >>> check_config(config, "tune.toml")
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: tune.toml: [tune] steps = 0 must lie in 1..100000
    """
    tune, scenarios, objective = config.tune, config.scenarios, config.objective
    kind = check_kind(tune.controller)
    _check(tune.preset in PRESETS[kind], f"{path}: the {kind} controller has no preset "
                                         f"{tune.preset!r}")
    names = gain_names(kind)
    unknown = [name for name in tune.tuned if name not in names]
    _check(not unknown, f"{path}: [tune] tuned names unknown gains {unknown}; the {kind} "
                        f"controller's gains are {', '.join(names)}")
    for name, low, high in (("steps", 1, 100_000), ("batch", 1, 100_000),
                            ("validate_every", 1, 100_000), ("patience", 1, 1000),
                            ("checkpoint_every", 1, 100_000), ("warmup", 0, 100_000),
                            ("population", 1, 1000), ("explore", 0, 100_000)):
        value = getattr(tune, name)
        _check(low <= value <= high, f"{path}: [tune] {name} = {value} must lie in {low}..{high}")
    for name in ("learning_rate", "clip", "lane_clip", "sigma", "explore_spread"):
        _check(getattr(tune, name) > 0, f"{path}: [tune] {name} must be > 0")
    _check(not tune.volume_scaling or kind in TWO_VALVE_KINDS,
           f"{path}: [tune] volume_scaling applies to the {', '.join(TWO_VALVE_KINDS)} "
           "controllers only")
    _check(tune.method in METHODS, f"{path}: [tune] method = {tune.method!r} must be one of "
                                   f"{', '.join(METHODS)}")
    _check(tune.explore == 0 or tune.method == "random-search",
           f"{path}: [tune] explore is the random search's global phase: it needs "
           "method = 'random-search'")
    plant = config.plant
    _check(1 <= plant.samples <= 4096, f"{path}: [plant] samples must lie in 1..4096")
    _check(plant.unidentified_range > 1.0, f"{path}: [plant] unidentified_range must be > 1")
    for name, (low, high), bounds in (("masses", scenarios.masses, (0.1, 100.0)),
                                      ("positions", scenarios.positions, (-0.195, 0.195)),
                                      ("amplitudes", scenarios.amplitudes, (1e-6, 0.39))):
        _check(len(getattr(scenarios, name)) == 2,
               f"{path}: [scenarios] {name} must be [low, high]")
        _check(bounds[0] <= low <= high <= bounds[1],
               f"{path}: [scenarios] {name} = [{low:g}, {high:g}] must satisfy "
               f"{bounds[0]:g} <= low <= high <= {bounds[1]:g}")
    _check(0.0 <= scenarios.step_fraction <= 1.0,
           f"{path}: [scenarios] step_fraction must lie in 0..1")
    _check(0.7 <= scenarios.dwell <= 60.0, f"{path}: [scenarios] dwell must lie in 0.7..60 s")
    for field in dataclasses.fields(objective):
        value = getattr(objective, field.name)
        _check(isinstance(value, bool) or value >= 0,
               f"{path}: [objective] {field.name} must be >= 0")
    for name in ("ess_scale", "overshoot_scale", "tracking_scale", "oscillation_scale",
                 "ess_temperature_start", "ess_temperature_end", "scenario_temperature"):
        _check(getattr(objective, name) > 0, f"{path}: [objective] {name} must be > 0")
    _check(objective.mean_weight <= 1.0, f"{path}: [objective] mean_weight must lie in 0..1")
    for name in ("overshoot_weight", "instability_weight"):
        _check(getattr(config.validation, name) >= 0, f"{path}: [validation] {name} must be >= 0")
    _check(set(config.validation.shapes) <= {"scurve", "step"} and config.validation.shapes,
           f"{path}: [validation] shapes must be a non-empty list of 'scurve', 'step'")
    for section in ("tune", "validation", "plant"):
        check_seed(getattr(config, section).seed, f"{path}: [{section}] seed")


def read_config(path):
    """The `TuneConfig` of a TOML file (InputError on any problem).

    Example (the sections' other keys keep their defaults):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tune.toml"
    >>> _ = path.write_text('[tune]\\ncontroller = "classical"\\nsteps = 20\\n'
    ...                     '[scenarios]\\n[objective]\\n[validation]\\n')
    >>> config = read_config(path)
    >>> config.tune.controller, config.tune.steps, config.scenarios.masses
    ('classical', 20, (2.0, 8.0))
    """
    document = read_toml_document(path, "tuning configuration")
    unknown = [name for name in document if name not in SECTIONS]
    if unknown:
        raise InputError(f"{path}: unknown section(s) {', '.join(unknown)} "
                         f"(known: {', '.join(SECTIONS)})")
    config = TuneConfig(**{name: _section(document, name, cls, path)
                           for name, cls in SECTIONS.items()})
    start = config.tune.start_gains
    if start and not os.path.isabs(start):  # relative to the configuration file
        start = os.path.join(os.path.dirname(os.path.abspath(path)), start)
        config = dataclasses.replace(config,
                                     tune=dataclasses.replace(config.tune, start_gains=start))
    check_config(config, path)
    return config


def controller_settings(config):
    """The `build_controller` settings of a tuning ({"volume_scaling": True} or {}), which the
    tuned gains file records under "settings" (`io.gains_json.gains_settings`).

    Example:

    >>> config = TuneConfig(TuneSection(controller="fine", volume_scaling=True),
    ...                     ScenarioSection(), ObjectiveSection(), ValidationSection())
    >>> controller_settings(config)
    {'volume_scaling': True}
    """
    return {"volume_scaling": True} if config.tune.volume_scaling else {}


def tuned_names(config):
    """The gains the gradient moves: `tuned`, or every gain but the hard switches and the
    held design constants (`HELD_GAINS`).

    Example (the classical PI-D's dead zone is a hard switch, held):

    >>> config = TuneConfig(TuneSection(controller="classical"), ScenarioSection(),
    ...                     ObjectiveSection(), ValidationSection())
    >>> tuned_names(config)
    ('K', 'K_d', 'T_i', 'T_a')
    """
    kind = config.tune.controller
    if config.tune.tuned:
        return tuple(config.tune.tuned)
    held = HARD_SWITCH_GAINS[kind] + HELD_GAINS.get(kind, ())
    return tuple(name for name in gain_names(kind) if name not in held)

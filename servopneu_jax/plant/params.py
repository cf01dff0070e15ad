"""Plant parameters as equinox Modules with the thesis's defaults (SI units throughout).

Every numeric field is an array leaf, so a whole `PlantParams` can be vmapped (payloads,
parameter sweeps) and differentiated (identification). `PARAMETER_SPECS` is the single table
of every parameter: its TOML key (the thesis symbol in ASCII), unit, source and validity
check. `servopneu params` writes it; `--params FILE` reads any subset of it.
"""

from __future__ import annotations

import dataclasses
import json
from importlib import resources

import equinox as eqx
import jax.numpy as jnp

from servopneu_jax.plant.friction import FRICTION_MODELS


class Geometry(eqx.Module):
    """Cylinder geometry (Table 2.2, section 2.1).

    **Fields:** `A_A` piston area on the chamber-A side [m^2]; `A_B` annular area on the
    chamber-B side [m^2]; `A_h` rod cross-section [m^2]; `l` stroke [m]; `V_d` dead volume of
    each chamber [m^3].

    Example (the 32/12 mm, 400 mm-stroke cylinder: A_A - A_B = A_h):

    >>> g = thesis_params().geometry
    >>> float(g.A_A), float(g.A_B), float(g.l), abs(float(g.A_A - g.A_B - g.A_h)) < 1e-12
    (0.00080425, 0.00069115, 0.4, True)
    """

    A_A: jnp.ndarray
    A_B: jnp.ndarray
    A_h: jnp.ndarray
    l: jnp.ndarray
    V_d: jnp.ndarray


class Air(eqx.Module):
    """Air, supply and heat-transfer constants (Table 2.7).

    **Fields:** `gamma` heat-capacity ratio [-]; `R` gas constant [J/(kg K)]; `rho0` ISO 6358
    reference density [kg/m^3]; `p_s`, `p_atm` supply and atmospheric pressure [Pa, absolute];
    `T_amb`, `T_s` ambient and supply temperature [K]; `lambda0` Eichelberg coefficient
    [W/(m^2 K)] at (`p0_heat` [Pa], `T0_heat` [K]); `k0` average thermal conductance of the
    reduced model [W/K]; `n` polytropic index [-]; `p_A0`, `p_B0` reference pressures of the
    polytropic law (2.43, 2.45) [Pa].

    Example (7 bar absolute supply, air's gamma and R):

    >>> air = thesis_params().air
    >>> float(air.gamma), float(air.R), float(air.p_s), float(air.p_atm)
    (1.4, 287.1, 700000.0, 100000.0)
    """

    gamma: jnp.ndarray
    R: jnp.ndarray
    rho0: jnp.ndarray
    p_s: jnp.ndarray
    p_atm: jnp.ndarray
    T_amb: jnp.ndarray
    T_s: jnp.ndarray
    lambda0: jnp.ndarray
    p0_heat: jnp.ndarray
    T0_heat: jnp.ndarray
    k0: jnp.ndarray
    n: jnp.ndarray
    p_A0: jnp.ndarray
    p_B0: jnp.ndarray


class Friction(eqx.Module):
    """Friction parameters: LuGre (Table 2.3) and the linear model's viscous k_a (Table 2.7).

    **Fields:** `alpha0` Coulomb level [N]; `alpha1` Stribeck excess [N]; `v_s` Stribeck
    velocity [m/s]; `sigma0` bristle stiffness [N/m]; `sigma1` pre-sliding damping sigma1'
    [N s/m]; `v_c` damping cut-off velocity [m/s]; `sigma2` viscous coefficient [N s/m];
    `k_a` viscous coefficient of the linearised model [N s/m]; `model` (static) one of
    'lugre', 'stribeck', 'coulomb-viscous', 'viscous'.

    Example (Table 2.3: static friction alpha0 + alpha1 = 38.5 N):

    >>> f = thesis_params().friction
    >>> float(f.alpha0), float(f.alpha1), f.model
    (19.985, 18.495, 'lugre')
    """

    alpha0: jnp.ndarray
    alpha1: jnp.ndarray
    v_s: jnp.ndarray
    sigma0: jnp.ndarray
    sigma1: jnp.ndarray
    v_c: jnp.ndarray
    sigma2: jnp.ndarray
    k_a: jnp.ndarray
    model: str = eqx.field(static=True, default="lugre")


class Restriction(eqx.Module):
    """Characteristic of one valve restriction (see `servopneu_jax.plant.valve`).

    **Fields:** `C_leak` leakage conductance at the edge [m^3/(Pa s)]; `leak_slope` kappa,
    decay of the leakage with overlap [1/V]; `u_edge` metering edge [V]; `width` corner width
    [V]; `C_gain` metering slope [m^3/(Pa s V)]; `C_max` fully open conductance [m^3/(Pa s)];
    `b` critical pressure ratio [-]; `direction` (static) +1 if the restriction opens as u
    rises (R1, supply), -1 if it opens as u falls (R2, exhaust).

    Example (the shipped calibration: the supply edge above the 5-V null, the exhaust's below):

    >>> valve = thesis_params().valve
    >>> round(float(valve.supply.u_edge), 2), valve.supply.direction
    (6.67, 1)
    >>> round(float(valve.exhaust.u_edge), 2), valve.exhaust.direction
    (4.31, -1)
    """

    C_leak: jnp.ndarray
    leak_slope: jnp.ndarray
    u_edge: jnp.ndarray
    width: jnp.ndarray
    C_gain: jnp.ndarray
    C_max: jnp.ndarray
    b: jnp.ndarray
    direction: int = eqx.field(static=True, default=1)


class ValveCharacteristic(eqx.Module):
    """Both restrictions of one MPYE valve; the two valves of the rig are the same model (T2.1).

    Example:

    >>> valve = thesis_params().valve
    >>> type(valve.supply).__name__, valve.exhaust.direction
    ('Restriction', -1)
    """

    supply: Restriction
    exhaust: Restriction


class PlantParams(eqx.Module):
    """All plant parameters: geometry, air, friction, valve characteristic and payload mass.

    **Fields:** `geometry`, `air`, `friction`, `valve` (see their classes); `m` moving mass
    [kg] (thesis: payload 2-8 kg, nominal 4 kg, ch. 4).

    Example:

    >>> params = thesis_params()
    >>> float(params.m), float(params.geometry.V_d)
    (4.0, 5.15e-05)
    """

    geometry: Geometry
    air: Air
    friction: Friction
    valve: ValveCharacteristic
    m: jnp.ndarray


@dataclasses.dataclass(frozen=True)
class ParamSpec:
    """One plant parameter: TOML key, location in `PlantParams`, unit, source, validity.

    Example:

    >>> SPEC_BY_KEY["alpha0"]
    ParamSpec(key='alpha0', path=('friction', 'alpha0'), unit='N', source='Table 2.3', check='nonnegative')
    """

    key: str
    path: tuple[str, ...]
    unit: str
    source: str
    check: str  # 'positive', 'nonnegative', 'fraction', 'ratio_gt1', 'voltage', 'any'


def _valve_specs(index, group):
    name = f"{index}"
    where = "identification/valve (fitted)"
    return [
        ParamSpec(f"C{name}_leak", ("valve", group, "C_leak"), "m^3/(Pa s)", where, "positive"),
        ParamSpec(f"kappa{name}", ("valve", group, "leak_slope"), "1/V", where, "nonnegative"),
        ParamSpec(f"u{name}_edge", ("valve", group, "u_edge"), "V", where, "voltage"),
        ParamSpec(f"w{name}", ("valve", group, "width"), "V", where, "positive"),
        ParamSpec(f"C{name}_gain", ("valve", group, "C_gain"), "m^3/(Pa s V)", where, "positive"),
        ParamSpec(f"C{name}_max", ("valve", group, "C_max"), "m^3/(Pa s)", where, "positive"),
        ParamSpec(f"b{name}", ("valve", group, "b"), "-", "thesis 2.6 (about 0.5), not fitted",
                  "fraction"),
    ]


PARAMETER_SPECS: tuple[ParamSpec, ...] = tuple(
    [
        ParamSpec("A_A", ("geometry", "A_A"), "m^2", "Table 2.2", "positive"),
        ParamSpec("A_B", ("geometry", "A_B"), "m^2", "Table 2.2", "positive"),
        ParamSpec("A_h", ("geometry", "A_h"), "m^2", "Table 2.2", "positive"),
        ParamSpec("l", ("geometry", "l"), "m", "Table 2.2", "positive"),
        ParamSpec("V_d", ("geometry", "V_d"), "m^3", "section 2.1", "positive"),
        ParamSpec("gamma", ("air", "gamma"), "-", "Table 2.7", "ratio_gt1"),
        ParamSpec("R", ("air", "R"), "J/(kg K)", "Table 2.7", "positive"),
        ParamSpec("rho0", ("air", "rho0"), "kg/m^3", "Table 2.7", "positive"),
        ParamSpec("p_s", ("air", "p_s"), "Pa", "Table 2.7 (7 bar absolute)", "positive"),
        ParamSpec("p_atm", ("air", "p_atm"), "Pa", "Table 2.7 (1 bar absolute)", "positive"),
        ParamSpec("T_amb", ("air", "T_amb"), "K", "Table 2.7", "positive"),
        ParamSpec("T_s", ("air", "T_s"), "K", "Table 2.7", "positive"),
        ParamSpec("lambda0", ("air", "lambda0"), "W/(m^2 K)", "Table 2.7, eq 2.14", "nonnegative"),
        ParamSpec("p0_heat", ("air", "p0_heat"), "Pa",
                  "our choice: Eichelberg reference = p_atm (eq 2.14 leaves it open)", "positive"),
        ParamSpec("T0_heat", ("air", "T0_heat"), "K",
                  "our choice: Eichelberg reference = T_amb (eq 2.14 leaves it open)", "positive"),
        ParamSpec("k0", ("air", "k0"), "W/K", "Table 2.7, eq 2.41", "nonnegative"),
        ParamSpec("n", ("air", "n"), "-", "Table 2.7, eq 2.40", "ratio_gt1"),
        ParamSpec("p_A0", ("air", "p_A0"), "Pa", "Table 2.4 (polytropic reference, eq 2.43)",
                  "positive"),
        ParamSpec("p_B0", ("air", "p_B0"), "Pa", "Table 2.4 (polytropic reference, eq 2.45)",
                  "positive"),
        ParamSpec("alpha0", ("friction", "alpha0"), "N", "Table 2.3", "nonnegative"),
        ParamSpec("alpha1", ("friction", "alpha1"), "N", "Table 2.3", "nonnegative"),
        ParamSpec("v_s", ("friction", "v_s"), "m/s", "Table 2.3", "positive"),
        ParamSpec("sigma0", ("friction", "sigma0"), "N/m", "Table 2.3", "positive"),
        ParamSpec("sigma1", ("friction", "sigma1"), "N s/m", "Table 2.3 (sigma1')", "nonnegative"),
        ParamSpec("v_c", ("friction", "v_c"), "m/s", "Table 2.3", "positive"),
        ParamSpec("sigma2", ("friction", "sigma2"), "N s/m", "Table 2.3", "nonnegative"),
        ParamSpec("k_a", ("friction", "k_a"), "N s/m", "Table 2.7", "nonnegative"),
        ParamSpec("m", ("m",), "kg", "chapter 4 (nominal payload 4 kg)", "positive"),
    ]
    + _valve_specs(1, "supply")
    + _valve_specs(2, "exhaust")
)

SPEC_BY_KEY = {spec.key: spec for spec in PARAMETER_SPECS}

THESIS_VALUES = {
    "A_A": 8.0425e-4, "A_B": 6.9115e-4, "A_h": 1.1310e-4, "l": 0.4, "V_d": 5.15e-5,
    "gamma": 1.4, "R": 287.1, "rho0": 1.2926, "p_s": 7.0e5, "p_atm": 1.0e5,
    "T_amb": 293.15, "T_s": 293.15, "lambda0": 22.75, "p0_heat": 1.0e5, "T0_heat": 293.15,
    "k0": 0.1, "n": 1.35, "p_A0": 2.8e5, "p_B0": 3.0e5,
    "alpha0": 19.9850, "alpha1": 18.4950, "v_s": 0.0077, "sigma0": 32862500.0,
    "sigma1": 4.1547e-4, "v_c": 0.0024, "sigma2": 76.6300, "k_a": 57.81, "m": 4.0,
}

VALVE_CALIBRATION_FILE = "valve_calibration.json"


def shipped_valve_values() -> dict[str, float]:
    """The valve characteristic fitted by `identification/valve` (shipped in the package data).

    Example (14 numbers: 7 per restriction, R1 supply and R2 exhaust):

    >>> values = shipped_valve_values()
    >>> len(values), sorted(values)[:2]
    (14, ['C1_gain', 'C1_leak'])
    """
    text = resources.files("servopneu_jax.data").joinpath(VALVE_CALIBRATION_FILE).read_text()
    return {key: float(value) for key, value in json.loads(text)["params"].items()}


def default_values() -> dict[str, float]:
    """Every parameter's default value by TOML key: thesis numbers plus the fitted valve.

    Example (Table 2.3's Coulomb level [N] and the piston area [m^2] of the 32-mm bore):

    >>> values = default_values()
    >>> values["alpha0"], values["A_A"]
    (19.985, 0.00080425)
    """
    values = dict(THESIS_VALUES)
    values.update(shipped_valve_values())
    return values


def check_value(key: str, value) -> str | None:
    """Return a message if `value` is not valid for parameter `key`, else None.

    Example:

    >>> check_value("l", -1)
    "parameter 'l' = -1 m must be > 0"
    >>> check_value("l", 0.4) is None
    True
    """
    spec = SPEC_BY_KEY[key]
    try:
        number = float(value)
    except (TypeError, ValueError):
        return f"parameter {key!r} must be a number, got {value!r}"
    if number != number or number in (float("inf"), float("-inf")):
        return f"parameter {key!r} must be finite, got {value!r}"
    rules = {
        "positive": (number > 0, "must be > 0"),
        "nonnegative": (number >= 0, "must be >= 0"),
        "fraction": (0 < number < 1, "must lie strictly between 0 and 1"),
        "ratio_gt1": (number > 1, "must be > 1"),
        "voltage": (0 <= number <= 10, "must lie in 0..10 V"),
        "any": (True, ""),
    }
    ok, rule = rules[spec.check]
    if not ok:
        return f"parameter {key!r} = {number:g} {spec.unit} {rule}"
    return None


def check_consistency(values: dict[str, float]) -> list[str]:
    """Cross-parameter checks (areas, pressures) that single-value checks cannot see.

    Example (a rod area that does not match the bore and the annulus):

    >>> values = default_values()
    >>> check_consistency(values)
    []
    >>> check_consistency({**values, "A_h": 1e-4})
    ['areas are inconsistent: A_A - A_B - A_h = 1.31e-05 m^2 (must be ~0)']
    """
    problems = []
    if abs(values["A_A"] - values["A_B"] - values["A_h"]) > 1e-3 * values["A_A"]:
        problems.append(
            f"areas are inconsistent: A_A - A_B - A_h = "
            f"{values['A_A'] - values['A_B'] - values['A_h']:.4g} m^2 (must be ~0)"
        )
    if values["p_s"] <= values["p_atm"]:
        problems.append("supply pressure p_s must exceed p_atm")
    return problems


def _set_path(tree: dict, path, value):
    node = tree
    for name in path[:-1]:
        node = node.setdefault(name, {})
    node[path[-1]] = value


def params_from_values(values: dict[str, float], friction_model: str = "lugre") -> PlantParams:
    """Build `PlantParams` from a complete key -> value mapping (keys of `PARAMETER_SPECS`).

    Example (a round trip with `values_from_params`):

    >>> params = params_from_values({**default_values(), "m": 6.0}, friction_model="stribeck")
    >>> float(params.m), params.friction.model, values_from_params(params)["m"]
    (6.0, 'stribeck', 6.0)
    """
    if friction_model not in FRICTION_MODELS:
        raise ValueError(
            f"unknown friction model {friction_model!r}; expected one of {FRICTION_MODELS}"
        )
    nested: dict = {}
    for spec in PARAMETER_SPECS:
        _set_path(nested, spec.path, jnp.asarray(values[spec.key], dtype=float))
    valve = nested["valve"]
    return PlantParams(
        geometry=Geometry(**nested["geometry"]),
        air=Air(**nested["air"]),
        friction=Friction(**nested["friction"], model=friction_model),
        valve=ValveCharacteristic(
            supply=Restriction(**valve["supply"], direction=1),
            exhaust=Restriction(**valve["exhaust"], direction=-1),
        ),
        m=nested["m"],
    )


def values_from_params(params: PlantParams) -> dict[str, float]:
    """Inverse of `params_from_values`: the key -> float mapping of a (scalar) `PlantParams`
    (SI, the keys of `PARAMETER_SPECS`, as `servopneu params` writes them).

    Example:

    >>> values = values_from_params(thesis_params())
    >>> values["alpha0"], values["m"], len(values)
    (19.985, 4.0, 42)
    """
    values = {}
    for spec in PARAMETER_SPECS:
        node = params
        for name in spec.path:
            node = getattr(node, name)
        values[spec.key] = float(node)
    return values


def thesis_params(**overrides) -> PlantParams:
    """The thesis plant with the shipped valve calibration; keyword overrides by TOML key.

    Example (the 2 kg payload case):

    >>> float(thesis_params(m=2.0).m)
    2.0
    """
    friction_model = overrides.pop("friction_model", "lugre")
    values = default_values()
    for key, value in overrides.items():
        if key not in SPEC_BY_KEY:
            raise ValueError(f"unknown plant parameter {key!r}")
        message = check_value(key, value)
        if message:
            raise ValueError(message)
        values[key] = value
    return params_from_values(values, friction_model)


def with_friction_model(params: PlantParams, model: str) -> PlantParams:
    """A copy of `params` whose friction uses `model` (a static field: changing it recompiles).

    Example:

    >>> with_friction_model(thesis_params(), "coulomb-viscous").friction.model
    'coulomb-viscous'
    """
    if model not in FRICTION_MODELS:
        raise ValueError(f"unknown friction model {model!r}; expected one of {FRICTION_MODELS}")
    friction = dataclasses.replace(params.friction, model=model)
    return dataclasses.replace(params, friction=friction)


def with_mass(params: PlantParams, m) -> PlantParams:
    """A copy of `params` with moving mass m [kg] (a scalar or an array to vmap over).

    Example:

    >>> float(with_mass(thesis_params(), 8.0).m)
    8.0
    """
    return eqx.tree_at(lambda p: p.m, params, jnp.asarray(m, dtype=float))

"""Plant parameter files (TOML): `servopneu params --out plant.toml` writes, `--params FILE` reads.

The file has one table per group ([geometry], [air], [friction], [valve]); each key is a
thesis symbol in ASCII and appears once, with a comment giving its unit and source. A file
given to `--params` may hold any subset of the keys, in any table or at the top level, plus
`friction_model` ('lugre', 'stribeck', 'coulomb-viscous', 'viscous').
"""

import tomllib

from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.errors import InputError
from servopneu_jax.plant.friction import FRICTION_MODELS
from servopneu_jax.plant.params import (
    PARAMETER_SPECS,
    SPEC_BY_KEY,
    check_consistency,
    check_value,
    default_values,
    params_from_values,
)

GROUP_TITLES = {
    "geometry": "cylinder geometry",
    "air": "air, supply and heat transfer",
    "friction": "friction (LuGre, static models, linear model)",
    "valve": "valve characteristic C(u), b (both valves are the same model)",
    "m": "payload",
}


def params_toml_text(values=None, friction_model="lugre") -> str:
    """The TOML text of a full parameter set (defaults if `values` is None).

    Example (each key with its unit and source):

    >>> [line for line in params_toml_text().splitlines() if line.startswith("alpha0")]
    ['alpha0 = 19.985  # [N] Table 2.3']
    """
    values = default_values() if values is None else values
    lines = ["# servopneu-jax plant parameters, SI units (pressures absolute).",
             "# Any subset of these keys can be given to --params FILE.", ""]
    group = None
    for spec in PARAMETER_SPECS:
        name = spec.path[0] if spec.path[0] != "m" else "payload"
        if name != group:
            title = GROUP_TITLES.get(spec.path[0], name)
            lines += ["" if group else "", f"[{name}]  # {title}"]
            if name == "friction":
                lines.append(f'friction_model = "{friction_model}"  # one of {", ".join(FRICTION_MODELS)}')
            group = name
        lines.append(f"{spec.key} = {values[spec.key]!r}  # [{spec.unit}] {spec.source}")
    return "\n".join(lines) + "\n"


def write_params_toml(path, values=None, friction_model="lugre") -> None:
    """Write every plant parameter to `path` (atomically).

    Example (what it writes reads back as the defaults):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "plant.toml"
    >>> write_params_toml(path)
    >>> overrides, friction_model = read_params_overrides(path)
    >>> overrides == default_values(), friction_model
    (True, 'lugre')
    """
    atomic_write_text(path, params_toml_text(values, friction_model))


def _flatten(table, path, found, where):
    for key, value in table.items():
        if isinstance(value, dict):
            _flatten(value, path, found, where + [key])
            continue
        if key in found:
            raise InputError(f"{path}: key {key!r} appears more than once")
        found[key] = (value, ".".join(where + [key]))


def read_toml_document(path, what="file"):
    """The parsed TOML of `path`, or an InputError naming the file (`what` names its kind).

    Example:

    >>> read_toml_document("missing.toml", "tuning config")
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: missing.toml: no such tuning config
    """
    try:
        with open(path, "rb") as handle:
            return tomllib.load(handle)
    except FileNotFoundError:
        raise InputError(f"{path}: no such {what}") from None
    except tomllib.TOMLDecodeError as error:
        raise InputError(f"{path}: not valid TOML ({error})") from None
    except OSError as error:
        raise InputError(f"{path}: cannot read ({error.strerror})") from None


def read_params_overrides(path):
    """Read a parameter file: returns (overrides by key, friction_model or None), validated.

    Example (any subset of keys, in any table):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "rig.toml"
    >>> _ = path.write_text("m = 6.0\\n[friction]\\nalpha0 = 25\\n")
    >>> read_params_overrides(path)
    ({'m': 6.0, 'alpha0': 25.0}, None)
    >>> _ = path.write_text("[friction]\\nalpha9 = 25\\n")
    >>> read_params_overrides(path)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: ...rig.toml: unknown parameter 'friction.alpha9' (see `servopneu params`)
    """
    document = read_toml_document(path, "parameter file")
    found = {}
    _flatten(document, path, found, [])
    friction_model = None
    overrides = {}
    for key, (value, where) in found.items():
        if key == "friction_model":
            if value not in FRICTION_MODELS:
                raise InputError(f"{path}: friction_model = {value!r} is not one of {FRICTION_MODELS}")
            friction_model = value
            continue
        if key not in SPEC_BY_KEY:
            raise InputError(f"{path}: unknown parameter {where!r} (see `servopneu params`)")
        if isinstance(value, bool):
            raise InputError(f"{path}: parameter {key!r} must be a number, got {value!r}")
        message = check_value(key, value)
        if message:
            raise InputError(f"{path}: {message}")
        overrides[key] = float(value)
    return overrides, friction_model


def load_params(path=None, **cli_overrides):
    """`PlantParams` from the defaults, then the file at `path` (if any), then `cli_overrides`.

    `cli_overrides` (e.g. m=4.0 from --mass) are validated like file values; None values are
    ignored. Raises `InputError` with a message naming the file and key.

    Example (the command line's --mass over the defaults):

    >>> float(load_params(m=6.0).m), float(load_params(m=None).m)
    (6.0, 4.0)
    """
    values = default_values()
    friction_model = "lugre"
    if path is not None:
        overrides, model = read_params_overrides(path)
        values.update(overrides)
        friction_model = model or friction_model
    for key, value in cli_overrides.items():
        if value is None:
            continue
        message = check_value(key, value)
        if message:
            raise InputError(message)
        values[key] = float(value)
    problems = check_consistency(values)
    if problems:
        raise InputError("; ".join(problems))
    return params_from_values(values, friction_model)

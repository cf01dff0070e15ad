"""Gains files: JSON naming their controller, so any command given `--gains` can build it.

    {"controller": "two-valve", "gains": {"K_P": 2e-05, ...}, ...}

Other top-level keys (e.g. the tuning configuration and seed) are kept but not used here.
"""

from servopneu_jax.control.presets import (
    TWO_VALVE_KINDS,
    check_kind,
    gains_from_dict,
    gains_to_dict,
)
from servopneu_jax.io.errors import InputError
from servopneu_jax.io.json_file import read_json_object, write_json


def read_gains_json(path):
    """(controller kind, gains, whole document) from a gains JSON file.

    Example (a round trip through a file of Table 4.4's gains):

    >>> import pathlib, tempfile
    >>> from servopneu_jax.control.presets import preset_gains
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "gains.json"
    >>> write_gains_json(path, "two-valve", preset_gains("two-valve", "specific"),
    ...                  {"source": "Table 4.4"})
    >>> kind, gains, document = read_gains_json(path)
    >>> kind, float(gains.K_pos), document["source"]
    ('two-valve', 42.0, 'Table 4.4')
    """
    document = read_json_object(path)
    if "controller" not in document or "gains" not in document:
        raise InputError(f'{path}: a gains file is an object with "controller" and "gains"')
    kind = document["controller"]
    if not isinstance(kind, str):
        raise InputError(f'{path}: "controller" must be a string')
    try:
        check_kind(kind)
    except InputError as error:
        raise InputError(f"{path}: {error}") from None
    if not isinstance(document["gains"], dict):
        raise InputError(f'{path}: "gains" must be an object of name: number')
    return kind, gains_from_dict(kind, document["gains"], where=str(path)), document


#: controller settings a gains file may record under "settings" (what it was tuned with)
GAINS_FILE_SETTINGS = ("volume_scaling",)


def gains_settings(document, kind, path):
    """The controller settings a gains file records ({"volume_scaling": bool} or {}),
    checked: an object of known settings, for a kind built on the two-valve controller.

    Example:

    >>> gains_settings({"settings": {"volume_scaling": True}}, "fine", "g.json")
    {'volume_scaling': True}
    >>> gains_settings({"settings": {"volume_scaling": True}}, "classical", "g.json")
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: g.json: "settings" apply to the ... controllers only
    """
    settings = document.get("settings", {})
    if not isinstance(settings, dict) or any(
            key not in GAINS_FILE_SETTINGS or not isinstance(value, bool)
            for key, value in settings.items()):
        raise InputError(f'{path}: "settings" must be an object of '
                         f'{", ".join(GAINS_FILE_SETTINGS)} (true or false)')
    if settings and kind not in TWO_VALVE_KINDS:
        raise InputError(f'{path}: "settings" apply to the {", ".join(TWO_VALVE_KINDS)} '
                         "controllers only")
    return settings


def write_gains_json(path, kind, gains, extra=None):
    """Write a gains file atomically; `extra` top-level keys are added (not overriding).

    Example:

    >>> import json, pathlib, tempfile
    >>> from servopneu_jax.control.presets import preset_gains
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "gains.json"
    >>> write_gains_json(path, "classical", preset_gains("classical"), {"controller": "x", "seed": 3})
    >>> document = json.loads(path.read_text())
    >>> document["controller"], document["seed"], document["gains"]["K"]
    ('classical', 3, 85.0)
    """
    document = {"controller": check_kind(kind), "gains": gains_to_dict(gains)}
    for key, value in (extra or {}).items():
        document.setdefault(key, value)
    write_json(path, document)

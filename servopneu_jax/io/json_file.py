"""JSON files: read an object with messages that name the file, write atomically."""

import json

from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.errors import InputError


def read_json_object(path):
    """The JSON object in `path` (a dict); InputError naming the file for anything else.

    Example:

    >>> read_json_object("no/such/file.json")
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: no/such/file.json: no such file
    """
    try:
        with open(path) as handle:
            document = json.load(handle)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"{path}: cannot read ({error})") from None
    except json.JSONDecodeError as error:
        raise InputError(f"{path}: not valid JSON (line {error.lineno}: {error.msg})") from None
    if not isinstance(document, dict):
        raise InputError(f"{path}: expected a JSON object")
    return document


def write_json(path, document):
    """Write `document` as indented JSON, atomically.

    Example (a round trip with `read_json_object`):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "metrics.json"
    >>> write_json(path, {"max_ess_m": 1.4e-05})
    >>> read_json_object(path)
    {'max_ess_m': 1.4e-05}
    """
    atomic_write_text(path, json.dumps(document, indent=2) + "\n")

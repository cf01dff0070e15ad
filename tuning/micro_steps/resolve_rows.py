"""Every settings row of every script in this folder, resolved on FINE_DEFAULTS: the check that
a change of the defaults leaves the older rows as they were.

    python tuning/micro_steps/resolve_rows.py before.json      # before the change
    python tuning/micro_steps/resolve_rows.py after.json       # after it
    python tuning/micro_steps/resolve_rows.py --diff before.json after.json

A row is a dict of settings (or a gains pytree, or a (gains, ...) tuple) in a module-level dict
of a script; a module-level dict of numbers (a chain constant such as study.NEAR_RAMP) counts
as a row too. Each is resolved as {**FINE_DEFAULTS, **row} (or the pytree's values), keyed
"script.NAME.label". When FINE_DEFAULTS change, only the rows meant as "FINE_DEFAULTS of the
time" should change; any other row that does is one to pin (README.md, how the defaults were
chosen: study.py's chain constants, the later key wins). Rows that a script's main applies on
top of another constant (light_end.py, smallest.py: on study.ENDING_REFERENCE) show as changed
here when that constant's own keys are not in them; read their main before pinning.
"""

import argparse
import importlib
import pathlib
import sys

import equinox as eqx

from servopneu_jax.control.fine_positioning import FINE_DEFAULTS
from servopneu_jax.control.presets import gains_to_dict
from servopneu_jax.io.errors import InputError
from servopneu_jax.io.json_file import read_json_object, write_json

HERE = pathlib.Path(__file__).resolve().parent


def is_settings(value):
    return isinstance(value, dict) and bool(value) and all(
        isinstance(v, (int, float)) for v in value.values())


def resolved_rows():
    """{"script.NAME.label": resolved settings} over every script of this folder."""
    sys.path.insert(0, str(HERE))
    rows = {}
    for path in sorted(HERE.glob("*.py")):
        module = importlib.import_module(path.stem)
        for name, value in vars(module).items():
            if name.startswith("_") or not isinstance(value, dict) or value is FINE_DEFAULTS:
                continue
            key = f"{path.stem}.{name}"
            if is_settings(value):
                rows[key] = {**FINE_DEFAULTS, **value}
                continue
            for label, row in value.items():
                if is_settings(row) or row == {}:
                    rows[f"{key}.{label}"] = {**FINE_DEFAULTS, **row}
                elif isinstance(row, eqx.Module):
                    rows[f"{key}.{label}"] = gains_to_dict(row)
                elif isinstance(row, tuple) and row and isinstance(row[0], eqx.Module):
                    rows[f"{key}.{label}"] = [gains_to_dict(row[0]), *map(str, row[1:])]
    return rows


def diff(before, after):
    """Lines naming the rows added, gone and changed from `before` to `after`."""
    lines = [f"+ {key}" for key in after if key not in before]
    lines += [f"- {key}" for key in before if key not in after]
    lines += [f"~ {key}" for key in before if key in after and before[key] != after[key]]
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="+", metavar="FILE")
    parser.add_argument("--diff", action="store_true",
                        help="compare two files written before (+ added, - gone, ~ changed)")
    args = parser.parse_args()
    if args.diff:
        if len(args.files) != 2:
            sys.exit("resolve_rows.py --diff takes two files")
        try:
            before, after = (read_json_object(f) for f in args.files)
        except InputError as error:
            sys.exit(f"resolve_rows.py: {error}")
        print("\n".join(diff(before, after)) or "no row changed")
    elif len(args.files) != 1:
        sys.exit("resolve_rows.py takes one file to write (or --diff and two)")
    else:
        rows = resolved_rows()
        write_json(pathlib.Path(args.files[0]), rows)
        print(f"{len(rows)} rows resolved: {args.files[0]}")


if __name__ == "__main__":
    main()

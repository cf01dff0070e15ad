"""Trace and command CSV files (the contract of DESIGN.md).

A header of `signal_unit` names (`t_s`, `x_m` or `x_mm`, `pA_Pa` or `pA_bar`, ...), lines
starting with `#` carry metadata as `# key = value`. The reader converts units to SI, checks
that time increases, and rejects NaN, missing or unknown columns with a message that names
the file, the line and the column.
"""

import csv
import io
import math

from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.errors import InputError

#: signal -> {unit suffix: factor to SI}
SIGNALS = {
    "t": {"s": 1.0},
    "x": {"m": 1.0, "mm": 1e-3},
    "xref": {"m": 1.0, "mm": 1e-3},
    "vref": {"m_s": 1.0, "mm_s": 1e-3},
    "v": {"m_s": 1.0, "mm_s": 1e-3},
    "pA": {"Pa": 1.0, "bar": 1e5, "kPa": 1e3},
    "pB": {"Pa": 1.0, "bar": 1e5, "kPa": 1e3},
    "TA": {"K": 1.0},
    "TB": {"K": 1.0},
    "uA": {"V": 1.0},
    "uB": {"V": 1.0},
    "F": {"N": 1.0},
    "z": {"m": 1.0, "um": 1e-6},
    # closed-loop outputs: what the controller saw (readings, estimates) and its active pair
    "xmeas": {"m": 1.0, "mm": 1e-3},
    "pAmeas": {"Pa": 1.0, "bar": 1e5, "kPa": 1e3},
    "pBmeas": {"Pa": 1.0, "bar": 1e5, "kPa": 1e3},
    "vhat": {"m_s": 1.0, "mm_s": 1e-3},
    "ahat": {"m_s2": 1.0},
    "direction": {"sign": 1.0},
}


def parse_column_name(name):
    """Split 'pA_bar' into ('pA', 'bar'); None if the name is not a known signal and unit.

    Example:

    >>> parse_column_name("pA_bar"), parse_column_name("pA_psi")
    (('pA', 'bar'), None)
    """
    for signal, units in SIGNALS.items():
        for unit in units:
            if name == f"{signal}_{unit}":
                return signal, unit
    return None


def read_trace_csv(path, required=(), optional=()):
    """Read a CSV trace; returns (columns by signal in SI as lists of floats, metadata dict).

    **Arguments:** `path`; `required` signals that must be present (e.g. ('t', 'uA', 'uB'));
    `optional` signals that may be present. Any other column is refused.

    Example (bar and mm are read in SI; metadata lines come back as strings):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "trace.csv"
    >>> _ = path.write_text("# rig = A\\nt_s,x_mm,pA_bar\\n0,1.5,3\\n0.001,1.6,3.1\\n")
    >>> columns, metadata = read_trace_csv(path, required=("t", "x"), optional=("pA",))
    >>> columns["x"], columns["pA"], metadata
    ([0.0015, 0.0016], [300000.0, 310000.0], {'rig': 'A'})
    >>> read_trace_csv(path, required=("t", "x"))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: ...trace.csv, line 2, column 3: unknown column 'pA_bar' ...
    """
    try:
        with open(path, newline="") as handle:
            text = handle.read()
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"{path}: cannot read ({error})") from None
    metadata, rows, header, header_line = {}, [], None, None
    for number, line in enumerate(io.StringIO(text), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            body = stripped[1:]
            if "=" in body:
                key, value = body.split("=", 1)
                metadata[key.strip()] = value.strip()
            continue
        fields = next(csv.reader([stripped]))
        if header is None:
            header, header_line = [f.strip() for f in fields], number
            continue
        rows.append((number, fields))
    if header is None:
        raise InputError(f"{path}: empty file (no header line)")
    allowed = set(required) | set(optional)
    signals = []
    for column, name in enumerate(header, start=1):
        parsed = parse_column_name(name)
        if parsed is None or parsed[0] not in allowed:
            expected = ", ".join(sorted(allowed))
            raise InputError(f"{path}, line {header_line}, column {column}: unknown column "
                             f"{name!r} (expected signals {expected} with a unit suffix)")
        if parsed[0] in [s for s, _ in signals]:
            raise InputError(f"{path}, line {header_line}: signal {parsed[0]!r} appears twice")
        signals.append(parsed)
    missing = [s for s in required if s not in [p[0] for p in signals]]
    if missing:
        raise InputError(f"{path}: missing column(s) for {', '.join(missing)}")
    if not rows:
        raise InputError(f"{path}: no data rows")
    columns = {signal: [] for signal, _ in signals}
    for number, fields in rows:
        if len(fields) != len(signals):
            raise InputError(f"{path}, line {number}: {len(fields)} values, expected {len(signals)}")
        for column, ((signal, unit), raw) in enumerate(zip(signals, fields), start=1):
            try:
                value = float(raw)
            except ValueError:
                raise InputError(f"{path}, line {number}, column {column} ({signal}_{unit}): "
                                 f"not a number: {raw.strip()!r}") from None
            if not math.isfinite(value):
                raise InputError(f"{path}, line {number}, column {column} ({signal}_{unit}): "
                                 f"non-finite value {raw.strip()!r}")
            columns[signal].append(value * SIGNALS[signal][unit])
    if "t" in columns:
        times = columns["t"]
        for (number, _), previous, current in zip(rows[1:], times, times[1:]):
            if current <= previous:
                raise InputError(f"{path}, line {number}, column t_s: time does not increase "
                                 f"({current:g} s after {previous:g} s)")
    return columns, metadata


def write_trace_csv(path, columns, metadata=None):
    """Write columns (name -> sequence, names with unit suffixes) to a CSV file, atomically.

    Example (metadata lines first, 10 significant digits):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "trace.csv"
    >>> write_trace_csv(path, {"t_s": [0.0, 0.001], "x_m": [0.0, 1 / 3]}, {"mass_kg": 4.0})
    >>> path.read_text().splitlines()
    ['# mass_kg = 4.0', 't_s,x_m', '0,0', '0.001,0.3333333333']
    """
    names = list(columns)
    buffer = io.StringIO()
    for key, value in (metadata or {}).items():
        buffer.write(f"# {key} = {value}\n")
    buffer.write(",".join(names) + "\n")
    for row in zip(*(columns[name] for name in names)):
        buffer.write(",".join(f"{float(v):.10g}" for v in row) + "\n")
    atomic_write_text(path, buffer.getvalue())

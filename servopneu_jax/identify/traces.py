"""Recorded traces for identification: loading, resampling, the driving force, shooting windows.

A trace is the CSV of DESIGN.md (`servopneu_jax.io.trace_csv`): `t_s`, `x_m`/`x_mm`, and either
the chamber pressures `pA_*`, `pB_*` (absolute) or a measured driving force `F_N`; valve
commands `uA_V`, `uB_V` where the valve is identified. Metadata lines the identification reads
(all optional): `encoder_resolution_m`, `pressure_lowpass_hz` (a first-order low-pass the
DAQ applied to the pressures, undone exactly, see `undo_pressure_lowpass`).

Decisions (documented in identification/README.md):
- Resampling: a trace whose sampling interval varies by more than 1 % is interpolated
  linearly onto a uniform grid at its median interval; gaps over 10 intervals are refused.
- Velocity and acceleration at a sample come from a local quadratic least-squares fit of the
  position over +-`half_width` samples (Savitzky-Golay); they serve the inverse-model initial
  guess and the restart of each shooting window, never the output-error residual.
- Train / validation split by time: the trace is cut into 1-s blocks and every
  `validation_every`-th block (the 4th by default) is held out, so validation covers the
  same operating conditions as training, interleaved in time; shooting windows are cut
  inside the blocks (`window_starts`).
"""

import dataclasses

import numpy as np

from servopneu_jax.io.errors import InputError
from servopneu_jax.io.trace_csv import read_trace_csv

TRACE_SIGNALS = ("t", "x", "pA", "pB", "F", "uA", "uB")
#: signals a recorded trace may carry that the identification does not use (the closed-loop
#: output of `servopneu simulate --route` loads too: its x_m, pA_Pa, pB_Pa are the true ones)
IGNORED_SIGNALS = ("v", "xref", "vref", "TA", "TB", "z", "xmeas", "pAmeas", "pBmeas", "vhat",
                   "ahat", "direction")


@dataclasses.dataclass(frozen=True, eq=False)
class RecordedTrace:
    """A trace on a uniform grid, SI units: `t` [s], `x` [m], `p_A`, `p_B` [Pa] (or None),
    `F` [N] (or None), `u_A`, `u_B` [V] (or None), `sample_time` [s], `metadata`, `path`.

    Example (pressures recorded in bar are read in Pa):

    >>> import pathlib, tempfile
    >>> from servopneu_jax.io.trace_csv import write_trace_csv
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "rig.csv"
    >>> t = np.arange(100) * 1e-3
    >>> write_trace_csv(path, {"t_s": t, "x_m": 0.01 * t, "pA_bar": np.full(100, 3.0),
    ...                        "pB_bar": np.full(100, 3.0)}, {"mass_kg": 4.0})
    >>> trace = load_trace(path)
    >>> len(trace), round(trace.sample_time, 9), float(trace.p_A[0]), trace.u_A is None
    (100, 0.001, 300000.0, True)
    """

    t: np.ndarray
    x: np.ndarray
    p_A: np.ndarray | None
    p_B: np.ndarray | None
    F: np.ndarray | None
    u_A: np.ndarray | None
    u_B: np.ndarray | None
    sample_time: float
    metadata: dict
    path: str

    def __len__(self):
        return len(self.t)


def _uniform_grid(path, t):
    """(uniform times, sample_time) for the recorded times t; refuses gaps."""
    if len(t) < 3:
        raise InputError(f"{path}: a trace needs at least 3 samples, got {len(t)}")
    steps = np.diff(t)
    sample_time = float(np.median(steps))
    if np.max(steps) > 10.0 * sample_time:
        at = int(np.argmax(steps))
        raise InputError(f"{path}: a gap of {steps[at]:g} s after t = {t[at]:g} s (the median "
                         f"interval is {sample_time:g} s); split the trace at its gaps")
    n = int(np.floor((t[-1] - t[0]) / sample_time + 1e-9)) + 1
    return t[0] + sample_time * np.arange(n), sample_time


def load_trace(path, need_commands=False):
    """Read and check a recorded trace; returns a `RecordedTrace` on a uniform grid.

    Example (without the commands the valve identification cannot use it):

    >>> import pathlib, tempfile
    >>> from servopneu_jax.io.trace_csv import write_trace_csv
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "rig.csv"
    >>> t = np.arange(100) * 1e-3
    >>> write_trace_csv(path, {"t_s": t, "x_m": 0.01 * t, "pA_bar": np.full(100, 3.0),
    ...                        "pB_bar": np.full(100, 3.0)}, {"mass_kg": 4.0})
    >>> load_trace(path).metadata
    {'mass_kg': '4.0'}
    >>> load_trace(path, need_commands=True)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: ...rig.csv: ...
    """
    columns, metadata = read_trace_csv(
        path, required=("t", "x") + (("uA", "uB") if need_commands else ()),
        optional=TRACE_SIGNALS + IGNORED_SIGNALS)
    has_pressures = "pA" in columns and "pB" in columns
    if ("pA" in columns) != ("pB" in columns):
        raise InputError(f"{path}: give both chamber pressures (pA and pB) or neither")
    if not has_pressures and "F" not in columns:
        raise InputError(f"{path}: the driving force is unknown: give the chamber pressures "
                         "(pA_Pa, pB_Pa or in bar) or a measured force column F_N")
    t = np.asarray(columns["t"])
    grid, sample_time = _uniform_grid(path, t)
    uniform = np.max(np.abs(np.diff(t) - sample_time)) <= 0.01 * sample_time

    def signal(name):
        if name not in columns:
            return None
        values = np.asarray(columns[name])
        return values if uniform else np.interp(grid, t, values)

    return RecordedTrace(
        t=t if uniform else grid, x=signal("x"), p_A=signal("pA"), p_B=signal("pB"),
        F=signal("F"), u_A=signal("uA"), u_B=signal("uB"), sample_time=sample_time,
        metadata=metadata, path=str(path))


def metadata_float(trace, key, default=None, low=None, high=None):
    """A numeric metadata value, checked; `default` if the trace does not give it.

    Example:

    >>> import pathlib, tempfile
    >>> from servopneu_jax.io.trace_csv import write_trace_csv
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "rig.csv"
    >>> t = np.arange(100) * 1e-3
    >>> write_trace_csv(path, {"t_s": t, "x_m": 0.01 * t, "pA_bar": np.full(100, 3.0),
    ...                        "pB_bar": np.full(100, 3.0)}, {"mass_kg": 4.0})
    >>> trace = load_trace(path)
    >>> metadata_float(trace, "mass_kg", low=0.1), metadata_float(trace, "supply_bar", 7.0)
    (4.0, 7.0)
    """
    if key not in trace.metadata:
        return default
    raw = trace.metadata[key]
    try:
        value = float(raw)
    except ValueError:
        raise InputError(f"{trace.path}: metadata {key} = {raw!r} is not a number") from None
    if not np.isfinite(value) or (low is not None and value < low) or (
            high is not None and value > high):
        raise InputError(f"{trace.path}: metadata {key} = {raw} lies outside [{low}, {high}]")
    return value


def undo_pressure_lowpass(p, cutoff_hz, sample_time):
    """Undo a first-order low-pass applied to sampled pressures, exactly for its ZOH form.

    The sensor chain of eq 2.125 (`servopneu_jax.sensors.measurement`) reads
    y_k+1 = a y_k + (1 - a) p_k, a = exp(-2 pi f_c T), so p_k = (y_k+1 - a y_k) / (1 - a):
    the raw (noisy, white) samples without the filter's 1.6 ms lag, which would otherwise bias
    the force exactly where it changes fastest. The last sample is held.

    Example (a 1-bar step through the 100 Hz filter, then undone):

    >>> from servopneu_jax.sensors.measurement import Sensors
    >>> raw = np.r_[np.full(5, 3e5), np.full(5, 4e5)]
    >>> filtered = np.zeros(10)
    >>> filtered[0] = raw[0]
    >>> for k in range(9):
    ...     filtered[k + 1] = Sensors().filter_step(filtered[k], raw[k], 1e-3)
    >>> undo_pressure_lowpass(filtered, 100.0, 1e-3).round(6).tolist() == raw.tolist()
    True
    """
    a = np.exp(-2.0 * np.pi * cutoff_hz * sample_time)
    raw = (p[1:] - a * p[:-1]) / (1.0 - a)
    return np.concatenate([raw, raw[-1:]])


def driving_force(trace, params, pressure_lowpass_hz=None):
    """The driving force [N] per sample: the `F_N` column, or p_A A_A - p_B A_B - p_atm A_h
    (eqs 2.2-2.4 with the plant geometry) from the pressures, low-pass undone if given.

    Example (3 bar in both chambers: 22.6 N forward, `plant.models.pneumatic_force`):

    >>> import pathlib, tempfile
    >>> from servopneu_jax.io.trace_csv import write_trace_csv
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "rig.csv"
    >>> t = np.arange(100) * 1e-3
    >>> write_trace_csv(path, {"t_s": t, "x_m": 0.01 * t, "pA_bar": np.full(100, 3.0),
    ...                        "pB_bar": np.full(100, 3.0)}, {"mass_kg": 4.0})
    >>> from servopneu_jax.plant.params import thesis_params
    >>> round(float(driving_force(load_trace(path), thesis_params())[0]), 2)
    22.62
    """
    if trace.p_A is None:
        return np.asarray(trace.F)
    p_A, p_B = trace.p_A, trace.p_B
    if pressure_lowpass_hz:
        p_A = undo_pressure_lowpass(p_A, pressure_lowpass_hz, trace.sample_time)
        p_B = undo_pressure_lowpass(p_B, pressure_lowpass_hz, trace.sample_time)
    g = params.geometry
    return (p_A * float(g.A_A) - p_B * float(g.A_B)
            - float(params.air.p_atm) * float(g.A_h))


def local_quadratic_fit(x, sample_time, half_width=10):
    """Smoothed position [m], velocity [m/s] and acceleration [m/s^2] per sample from a local
    quadratic least-squares fit of x over +-half_width samples (Savitzky-Golay; the edges by
    odd reflection).

    Example (x = t^2 + 0.01 t sampled at 1 kHz: at t = 25 ms, v = 0.06 m/s and a = 2 m/s^2):

    >>> import numpy as np
    >>> t = np.arange(50) * 1e-3
    >>> _, v, a = local_quadratic_fit(t**2 + 0.01 * t, 1e-3, half_width=5)
    >>> round(float(v[25]), 6), round(float(a[25]), 6)
    (0.06, 2.0)
    """
    offsets = np.arange(-half_width, half_width + 1) * sample_time
    design = np.stack([np.ones_like(offsets), offsets, offsets**2], axis=1)
    weights = np.linalg.pinv(design)  # rows: the coefficients' weights over the window
    padded = np.pad(x, half_width, mode="reflect", reflect_type="odd")
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * half_width + 1)
    return windows @ weights[0], windows @ weights[1], 2.0 * (windows @ weights[2])


def estimate_resolution(x):
    """The position quantum [m]: the smallest step the position makes (0 if none).

    Example (a 5-um encoder):

    >>> import numpy as np
    >>> estimate_resolution(np.array([0.0, 5e-6, 5e-6, 1.5e-5]))
    5e-06
    """
    steps = np.abs(np.diff(x))
    steps = steps[steps > 1e-12]
    return float(np.min(steps)) if steps.size else 0.0


def validation_mask(n_samples, sample_time, block=1.0, validation_every=4):
    """True for the samples of held-out blocks: the trace is cut into blocks of `block` [s] and
    every `validation_every`-th one (the 4th, 8th, ...) is held out; 0 holds none out.

    Example (8 s at 1 kHz: the 4th and the 8th second are held out):

    >>> import numpy as np
    >>> mask = validation_mask(8000, 1e-3)
    >>> int(mask.sum()), [int(k) for k in np.nonzero(mask)[0][[0, 999, 1000]]]
    (2000, [3000, 3999, 7000])
    """
    if validation_every < 0 or validation_every == 1:
        raise InputError("--validation-every must be 0 (no validation) or at least 2")
    if not block > 0:
        raise InputError(f"the validation block must be positive, got {block}")
    index = (np.arange(n_samples) * sample_time / block).astype(int)
    if not validation_every:
        return np.zeros(n_samples, bool)
    return index % validation_every == validation_every - 1


def window_starts(in_set, length):
    """Starts of consecutive windows of `length` + 1 samples lying wholly where `in_set`.

    Example (windows of 4 samples; sample 10 is not in the set):

    >>> import numpy as np
    >>> window_starts(np.array([True] * 10 + [False] + [True] * 10), 3).tolist()
    [0, 3, 6, 12, 15]
    """
    outside = np.concatenate([[0], np.cumsum(~np.asarray(in_set))])
    starts = np.arange(0, len(in_set) - length, length)
    return starts[outside[starts + length + 1] - outside[starts] == 0]


def window_length(window, sample_time):
    """Samples per shooting window of `window` [s] (at least 5).

    Example:

    >>> window_length(0.02, 1e-3)
    20
    """
    length = int(round(window / sample_time))
    if length < 5:
        raise InputError(f"--window {window:g} s is under 5 samples of {sample_time:g} s")
    return length


def split_windows(trace, settings, build):
    """(held-out mask, training windows, validation windows or None) of a trace.

    The trace is split by `validation_mask` (`settings.validation_block`,
    `settings.validation_every`), windows of `settings.window` seconds are cut in each part
    (`window_starts`) and `build(starts, length)` makes a part's window data; at least 10
    training windows are required.

    Example (8 s at 1 kHz in 0.5-s windows: the 4th and 8th seconds are held out):

    >>> import types
    >>> class Trace(types.SimpleNamespace):  # what split_windows reads of a trace
    ...     def __len__(self):
    ...         return 8000
    >>> settings = types.SimpleNamespace(window=0.5, validation_block=1.0, validation_every=4)
    >>> def build(starts, length):
    ...     return types.SimpleNamespace(starts=starts, length=length)
    >>> held_out, train, validation = split_windows(Trace(sample_time=1e-3, path="rig.csv"),
    ...                                             settings, build)
    >>> int(held_out.sum()), len(train.starts), len(validation.starts), train.length
    (2000, 10, 2, 500)
    """
    held_out = validation_mask(len(trace), trace.sample_time, settings.validation_block,
                               settings.validation_every)
    length = window_length(settings.window, trace.sample_time)
    parts = []
    for in_set in (~held_out, held_out):
        starts = window_starts(in_set, length)
        parts.append(build(starts, length) if starts.size else None)
    train, validation = parts
    if train is None or len(train.starts) < 10:
        raise InputError(f"{trace.path}: fewer than 10 training windows of {settings.window:g} "
                         "s; use a longer trace or a shorter --window")
    return held_out, train, validation

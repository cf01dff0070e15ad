"""Reference routes: steps and S-curves between set-points, sampled at 1 kHz.

A `Route` is a start position and a list of moves, each (start time [s], target [m]). It is
sampled into x_ref and its analytic derivative v_ref:
- `scurve`: the minimum-jerk quintic s(r) = 10 r^3 - 15 r^4 + 6 r^5, r = (t - t0) / D, with
  D = `move_time` (0.6 s by default: the thesis's "a movement never takes more than 0.6 s");
  smooth (continuous acceleration), peak velocity 1.875 A / D;
- `step`: the set-point jumps at t0; its v_ref is 0 (the derivative of a step is a Dirac,
  which no feed-forward can use).

Named routes (targets in mm; the thesis does not print its own, FACTS.md):
- `thesis`: 12 moves of 2-150 mm in both directions, around mid-stroke, 2 s apart;
- `sweep`: the full stroke, out to +-195 mm (5 mm from the end stops) and back, with moves
  of 1, 2, 5, 10, 20, 50, 100 and 150 mm in each direction;
- `random`: `count` moves with amplitudes log-uniform in 1-150 mm, random direction, kept
  inside +-195 mm, from a seed.
Routes save to and load from CSV with columns `t_s,xref_m` (plus `vref_m_s` when saved).
"""

import dataclasses
import math

import numpy as np

from servopneu_jax.io.errors import InputError
from servopneu_jax.io.trace_csv import read_trace_csv, write_trace_csv

SAMPLE_TIME = 1e-3
MOVE_TIME = 0.6  # [s]
STROKE_MARGIN = 0.005  # [m] routes keep 5 mm from the end stops
ROUTE_LIMIT = 0.2 - STROKE_MARGIN

THESIS_TARGETS_MM = (50.0, 150.0, 148.0, -2.0, -102.0, -97.0, -77.0, -125.0, 0.0, 10.0, 7.0, 87.0)


def _sweep_targets_mm():
    amplitudes = (1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 150.0, 2.0)
    targets = [-195.0]
    for sign in (1.0, -1.0):
        for amplitude in amplitudes:
            targets.append(targets[-1] + sign * amplitude)
        targets.append(sign * 195.0)
    return tuple(targets)


SWEEP_TARGETS_MM = _sweep_targets_mm()


@dataclasses.dataclass(frozen=True)
class Route:
    """A start position `x0` [m], moves (`times` [s], `targets` [m]) and their `shape`.

    `duration` [s] is the simulated time; `move_time` [s] the S-curve duration; `name` a label.

    Example (one 50 mm S-curve at 0.2 s, sampled at 1 kHz; the minimum-jerk profile's peak
    speed is 1.875 A / move_time):

    >>> route = Route(x0=0.0, times=(0.2,), targets=(0.05,), shape="scurve", duration=1.0)
    >>> sampled = route.sampled()
    >>> len(sampled.x_ref), float(sampled.x_ref[-1]), round(float(max(sampled.v_ref)), 4)
    (1000, 0.05, 0.1562)
    """

    x0: float
    times: tuple
    targets: tuple
    shape: str = "scurve"
    move_time: float = MOVE_TIME
    duration: float = 0.0
    name: str = "route"

    def __post_init__(self):
        if self.shape not in ("scurve", "step"):
            raise InputError(f"route shape must be 'scurve' or 'step', got {self.shape!r}")
        if len(self.times) != len(self.targets):
            raise InputError("a route needs one start time per target")
        if any(b - a < self.move_time - 1e-9 for a, b in zip(self.times, self.times[1:])):
            raise InputError("route moves overlap: start times must be at least "
                             f"move_time = {self.move_time:g} s apart")
        for x in (self.x0, *self.targets):
            check_inside_stroke(x)

    @property
    def n_samples(self):
        return int(round(self.duration / SAMPLE_TIME))

    def with_shape(self, shape):
        """The same route with another move shape ('scurve' or 'step').

        Example:

        >>> thesis_route().with_shape("step").shape
        'step'
        """
        return dataclasses.replace(self, shape=shape)

    def sampled(self):
        """The route as a `SampledRoute` at 1 kHz.

        Example (a step's velocity reference is zero):

        >>> sampled = step_route(0.01).sampled()
        >>> sampled.duration, float(max(abs(sampled.v_ref)))
        (2.0, 0.0)
        """
        x_ref, v_ref = self.sample()
        return SampledRoute(x_ref=x_ref, v_ref=v_ref, name=self.name)

    def sample(self):
        """(x_ref, v_ref) numpy arrays of length `n_samples` at 1 kHz.

        Example (half-way through a 0.6-s minimum-jerk S-curve of 10 mm: half the move, at
        the peak speed 1.875 A / move_time):

        >>> route = Route(x0=0.0, times=(0.0,), targets=(0.01,), duration=1.0)
        >>> x_ref, v_ref = route.sample()
        >>> round(float(x_ref[300]), 6), round(float(v_ref[300]), 6)
        (0.005, 0.03125)
        """
        t = np.arange(self.n_samples) * SAMPLE_TIME
        x = np.full_like(t, self.x0)
        v = np.zeros_like(t)
        previous = self.x0
        for t0, target in zip(self.times, self.targets):
            amplitude = target - previous
            if self.shape == "step":
                x = np.where(t >= t0 - 1e-12, target, x)
            else:
                r = np.clip((t - t0) / self.move_time, 0.0, 1.0)
                s = r**3 * (10.0 - 15.0 * r + 6.0 * r * r)
                ds = 30.0 * r**2 * (1.0 - r) ** 2 / self.move_time
                moving = t >= t0 - 1e-12
                position = np.where(r >= 1.0, target, previous + amplitude * s)
                x = np.where(moving, position, x)
                v = np.where(moving, amplitude * ds, v)
            previous = target
        return x, v


@dataclasses.dataclass(frozen=True, eq=False)
class SampledRoute:
    """A reference sampled at 1 kHz: `x_ref` [m], `v_ref` [m/s] (numpy arrays), `name`.

    Example:

    >>> import numpy as np
    >>> SampledRoute(x_ref=np.zeros(1500), v_ref=np.zeros(1500)).duration
    1.5
    """

    x_ref: np.ndarray
    v_ref: np.ndarray
    name: str = "route"

    @property
    def duration(self):
        return len(self.x_ref) * SAMPLE_TIME


def check_inside_stroke(x, limit=ROUTE_LIMIT):
    """InputError if a position [m] lies outside +-`limit` (the usable stroke).

    Example:

    >>> check_inside_stroke(0.19)
    >>> check_inside_stroke(0.199)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: route position 0.199 m leaves the usable stroke ...
    """
    if not math.isfinite(x) or abs(x) > limit + 1e-12:
        raise InputError(f"route position {x:g} m leaves the usable stroke "
                         f"[{-limit:g}, {limit:g}] m (5 mm from each end stop)")


def route_from_targets(targets_m, x0=0.0, period=2.0, lead=0.5, shape="scurve", name="route",
                       tail=None):
    """A `Route` from rest at `x0` [m] through `targets_m` [m]: moves `period` [s] apart, the
    first at `lead` [s], each a 0.6-s minimum-jerk S-curve or a step (`shape`); the run ends
    `tail` (= period) after the last move starts.

    Example (out 20 mm and back, sampled at 1 kHz):

    >>> route = route_from_targets([0.02, 0.0], period=1.0).sampled()
    >>> len(route.x_ref), float(max(route.x_ref)), float(route.x_ref[-1])
    (2500, 0.02, 0.0)
    """
    times = tuple(lead + period * i for i in range(len(targets_m)))
    tail = period if tail is None else tail
    return Route(x0=x0, times=times, targets=tuple(targets_m), shape=shape,
                 duration=times[-1] + tail if times else lead + tail, name=name)


def thesis_route(shape="scurve"):
    """12 moves of 2-150 mm around mid-stroke (THESIS_TARGETS_MM), 2 s apart: 24.5 s.

    Example:

    >>> route = thesis_route()
    >>> len(route.targets), route.duration, route.targets[:3]
    (12, 24.5, (0.05, 0.15, 0.148))
    """
    return route_from_targets([t * 1e-3 for t in THESIS_TARGETS_MM], shape=shape,
                              name=f"thesis-{shape}")


def sweep_route(shape="scurve"):
    """Full-stroke sweep (SWEEP_TARGETS_MM) from mid-stroke: 21 moves, 42.5 s.

    Example (to the usable stroke's end, -195 mm, first):

    >>> route = sweep_route()
    >>> len(route.targets), route.duration, route.targets[0]
    (21, 42.5, -0.195)
    """
    return route_from_targets([t * 1e-3 for t in SWEEP_TARGETS_MM], shape=shape,
                              name=f"sweep-{shape}")


def random_route(seed, count=10, shape="scurve", smallest=1e-3, largest=0.15):
    """`count` moves, amplitudes log-uniform in [smallest, largest] [m], kept inside the stroke.

    Example (the same seed, the same route):

    >>> route = random_route(3)
    >>> route.name, len(route.targets), route.targets == random_route(3).targets
    ('random-3', 10, True)
    """
    rng = np.random.default_rng(seed)
    x, targets = 0.0, []
    for _ in range(count):
        amplitude = math.exp(rng.uniform(math.log(smallest), math.log(largest)))
        sign = 1.0 if rng.uniform() < 0.5 else -1.0
        if abs(x + sign * amplitude) > ROUTE_LIMIT:
            sign = -sign
        x = round(x + sign * amplitude, 6)
        targets.append(x)
    return route_from_targets(targets, shape=shape, name=f"random-{seed}")


def step_route(amplitude, x0=0.0, duration=2.0, start=0.2, shape="step"):
    """One move of `amplitude` [m] from x0 at `start` [s].

    Example (sampled at 1 kHz: the set-point jumps at sample 200):

    >>> sampled = step_route(0.01).sampled()
    >>> len(sampled.x_ref), float(sampled.x_ref[199]), float(sampled.x_ref[200])
    (2000, 0.0, 0.01)
    """
    return Route(x0=x0, times=(start,), targets=(x0 + amplitude,), shape=shape,
                 duration=duration, name=f"{shape}-{amplitude * 1e3:g}mm")


NAMED_ROUTES = {"thesis": thesis_route, "sweep": sweep_route}


def named_route(name, shape="scurve", seed=0):
    """`thesis`, `sweep` or `random` (from `seed`), as a `Route`.

    Example:

    >>> named_route("thesis", shape="step").shape
    'step'
    >>> named_route("zigzag")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: unknown route 'zigzag': use one of thesis, sweep, ...
    """
    if name == "random":
        return random_route(seed, shape=shape)
    if name not in NAMED_ROUTES:
        raise InputError(f"unknown route {name!r}: use one of thesis, sweep, random or a CSV file")
    return NAMED_ROUTES[name](shape)


def write_route_csv(path, route):
    """Save a `Route` or `SampledRoute` as `t_s,xref_m,vref_m_s` at 1 kHz (atomically).

    Example (a metadata line with the route's name, then the header):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "route.csv"
    >>> write_route_csv(path, step_route(0.01))
    >>> path.read_text().splitlines()[:3]
    ['# route = step-10mm', 't_s,xref_m,vref_m_s', '0,0,0']
    """
    sampled = route.sampled() if isinstance(route, Route) else route
    t = np.arange(len(sampled.x_ref)) * SAMPLE_TIME
    write_trace_csv(path, {"t_s": t, "xref_m": sampled.x_ref, "vref_m_s": sampled.v_ref},
                    metadata={"route": sampled.name})


STEP_JUMP = 1e-3  # [m] a change larger than this within one sample is a step (v_ref = 0)


def read_route_csv(path):
    """Load a route CSV (`t_s`, `xref_m` or `xref_mm`, optional `vref_m_s`) as a `SampledRoute`.

    Times must start at 0; the reference is resampled to 1 kHz by linear interpolation. Without
    a `vref` column the velocity reference is the central difference of x_ref, set to 0 across
    jumps larger than 1 mm in one sample (steps).

    Example (a round trip through `write_route_csv`; the name is the file's):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "route.csv"
    >>> write_route_csv(path, step_route(0.01))
    >>> sampled = read_route_csv(path)
    >>> len(sampled.x_ref), float(sampled.x_ref[200]), sampled.name
    (2000, 0.01, 'route.csv')
    """
    columns, _ = read_trace_csv(path, required=("t", "xref"), optional=("vref",))
    t = np.asarray(columns["t"])
    x = np.asarray(columns["xref"])
    if len(t) < 2:
        raise InputError(f"{path}: a route needs at least two rows")
    if abs(t[0]) > 1e-9:
        raise InputError(f"{path}: the route must start at t_s = 0 (got {t[0]:g})")
    for row, value in enumerate(x, start=1):
        if not math.isfinite(value) or abs(value) > ROUTE_LIMIT + 1e-12:
            raise InputError(f"{path}, data row {row}, column xref: {value:g} m leaves the usable "
                             f"stroke [{-ROUTE_LIMIT:g}, {ROUTE_LIMIT:g}] m")
    n = int(math.floor(t[-1] / SAMPLE_TIME + 1e-9)) + 1
    grid = np.arange(n) * SAMPLE_TIME
    x_ref = np.interp(grid, t, x)
    if "vref" in columns:
        v_ref = np.interp(grid, t, np.asarray(columns["vref"]))
    else:
        v_ref = np.gradient(x_ref, SAMPLE_TIME) if n > 1 else np.zeros(n)
        jumps = np.abs(np.diff(x_ref)) > STEP_JUMP
        near_jump = np.zeros(n, dtype=bool)
        near_jump[:-1] |= jumps
        near_jump[1:] |= jumps
        v_ref = np.where(near_jump, 0.0, v_ref)
    name = str(path).rsplit("/", 1)[-1]
    return SampledRoute(x_ref=x_ref, v_ref=v_ref, name=name)

"""Sweep scenarios: a payload, a start position and a move amplitude, on one shared profile.

A scenario (mass m [kg], start x0 [m], amplitude A [m]) starts at rest at x0, moves to x0 + A
at `lead` (0.5 s), dwells `period` (2 s, as on the thesis route), returns to x0 and dwells
`period` again: 4.5 s and two moves by default. Its reference is x0 + A s(t), v_ref = A s'(t),
with s the unit profile (0 -> 1 -> 0) of `routes.Route` (S-curves of 0.6 s, or steps), so a
whole grid shares one profile, one set of move windows and one compiled simulation.

Grids are the Cartesian product masses x positions x amplitudes, in that order (mass slowest);
a scenario's index in that order chooses its noise key, so a result never depends on how the
grid is chunked or spread over devices.
"""

import dataclasses
import math

import numpy as np

from servopneu_jax.io.errors import InputError
from servopneu_jax.metrics import find_moves
from servopneu_jax.routes import MOVE_TIME, ROUTE_LIMIT, SAMPLE_TIME, Route

#: Payloads the plant is defined for [kg]: the thesis tests 2-8 kg; beyond 0.1-100 kg the
#: LuGre parameters identified at 2-8 kg have no meaning.
MASS_RANGE = (0.1, 100.0)

#: The largest grid one call accepts (its rows alone would be ~1 GB beyond this).
MAX_SCENARIOS = 10_000_000


def parse_values(text, name):
    """Parse `a,b,c` or `start:stop:count` (inclusive, evenly spaced) into a float array;
    `name` names the option in the InputError of a malformed list.

    Example:

    >>> parse_values("2:8:4", "masses"), parse_values("0.01,-0.02", "amplitudes")
    (array([2., 4., 6., 8.]), array([ 0.01, -0.02]))
    """
    text = str(text).strip()
    if not text:
        raise InputError(f"--{name} is empty")
    expected = f"--{name} {text!r}: expected comma-separated numbers or start:stop:count"
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise InputError(expected)
            start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
        else:
            values = np.array([float(part) for part in text.split(",")])
    except ValueError:
        raise InputError(expected) from None
    if ":" in text:
        if not 1 <= count <= MAX_SCENARIOS:
            raise InputError(f"--{name} {text}: the count must lie in 1..{MAX_SCENARIOS}")
        values = np.linspace(start, stop, count)
    if not np.all(np.isfinite(values)):
        raise InputError(f"--{name} {text!r}: values must be finite")
    return values


@dataclasses.dataclass(frozen=True)
class ScenarioProfile:
    """The shared unit reference: `shape` ('scurve' | 'step'), `lead` [s] before the first
    move, `period` [s] from one move to the next and after the last.

    Example (the default: a move at 0.5 s, the return 2 s later; each move's (start, end,
    next start) sample indices):

    >>> profile = ScenarioProfile()
    >>> profile.duration, profile.windows()
    (4.5, ((501, 1100, 2501), (2501, 3100, 4500)))
    """

    shape: str = "scurve"
    lead: float = 0.5
    period: float = 2.0

    def __post_init__(self):
        if self.shape not in ("scurve", "step"):
            raise InputError(f"scenario shape must be 'scurve' or 'step', got {self.shape!r}")
        if not (math.isfinite(self.lead) and self.lead >= 2 * SAMPLE_TIME):
            raise InputError(f"the lead must be at least 2 ms, got {self.lead:g} s")
        if not (math.isfinite(self.period) and MOVE_TIME + 0.1 <= self.period <= 60.0):
            raise InputError(f"the dwell period must lie in {MOVE_TIME + 0.1:g}..60 s "
                             f"(a 0.6 s move and the 0.1 s e_ss window), got {self.period:g} s")

    @property
    def duration(self):
        return self.lead + 2 * self.period

    def unit(self):
        """(s, ds) numpy arrays (N,) of the unit profile and its derivative [1/s].

        Example (0 before the move, 1/2 half-way through it, 1 at its end):

        >>> s, ds = ScenarioProfile().unit()
        >>> [round(float(v), 12) for v in s[[500, 800, 1100]]]
        [0.0, 0.5, 1.0]
        """
        amplitude = 0.1  # the profile is linear in the amplitude: sample one, divide
        route = Route(x0=0.0, times=(self.lead, self.lead + self.period),
                      targets=(amplitude, 0.0), shape=self.shape, duration=self.duration)
        x, v = route.sample()
        return x / amplitude, v / amplitude

    def windows(self):
        """The two moves' static (start, end, next_start) sample indices.

        Example (steps: each move lasts one sample):

        >>> ScenarioProfile(shape="step", period=1.5).windows()
        ((500, 500, 2000), (2000, 2000, 3500))
        """
        return tuple(find_moves(self.unit()[0]))


@dataclasses.dataclass(frozen=True)
class ScenarioGrid:
    """Scenario columns `mass` [kg], `x0` [m], `amplitude` [m] (the signed move made) and
    `mirrored` (bool: the requested amplitude was reversed to stay inside the stroke), numpy
    arrays with one entry per scenario, and the `profile` they share.

    Example (the +10 mm move from +190 mm is mirrored to -10 mm):

    >>> grid = scenario_grid([2.0, 8.0], [0.0, 0.19], [0.01])
    >>> len(grid), grid.mirrored.tolist()
    (4, [False, True, False, True])
    """

    mass: np.ndarray
    x0: np.ndarray
    amplitude: np.ndarray
    mirrored: np.ndarray
    profile: ScenarioProfile = ScenarioProfile()

    def __len__(self):
        return len(self.mass)


def scenario_grid(masses, positions, amplitudes, profile=ScenarioProfile(), outside="mirror"):
    """The product grid masses x positions x amplitudes, validated.

    A move x0 + A that would leave the usable stroke (5 mm from each end stop) is handled by
    `outside`: "mirror" (default) makes it x0 - A instead, so the grid stays whole (the
    returned `amplitude` column holds the signed move made, `mirrored` says which); "refuse"
    raises. Refused with an `InputError`: empty lists, masses outside MASS_RANGE, zero
    amplitudes, positions outside the usable stroke, and moves that leave it both ways.

    Example (the +10 mm move from +190 mm would leave the stroke: mirrored):

    >>> grid = scenario_grid([2.0, 8.0], [0.0, 0.19], [0.01])
    >>> len(grid), [float(a) for a in grid.amplitude]
    (4, [0.01, -0.01, 0.01, -0.01])
    """
    if outside not in ("mirror", "refuse"):
        raise InputError(f"outside must be 'mirror' or 'refuse', got {outside!r}")
    masses, positions, amplitudes = (np.atleast_1d(np.asarray(values, dtype=float))
                                     for values in (masses, positions, amplitudes))
    for name, values in (("masses", masses), ("positions", positions),
                         ("amplitudes", amplitudes)):
        if values.size == 0:
            raise InputError(f"the {name} list is empty")
        if not np.all(np.isfinite(values)):
            raise InputError(f"the {name} must be finite")
    low, high = MASS_RANGE
    if np.any((masses < low) | (masses > high)):
        raise InputError(f"masses must lie in {low:g}..{high:g} kg, got "
                         f"{', '.join(f'{m:g}' for m in masses if not low <= m <= high)}")
    if np.any(np.abs(amplitudes) < 1e-6):
        raise InputError("amplitudes must be nonzero (at least 1 um)")
    limit = ROUTE_LIMIT + 1e-12
    stroke = f"the usable stroke [{-ROUTE_LIMIT:g}, {ROUTE_LIMIT:g}] m (5 mm from each end stop)"
    for x0 in positions:
        if abs(x0) > limit:
            raise InputError(f"position {x0:g} m leaves {stroke}")
    count = masses.size * positions.size * amplitudes.size
    if count > MAX_SCENARIOS:
        raise InputError(f"the grid has {count} scenarios, more than {MAX_SCENARIOS}; split it")
    m, x, a = np.meshgrid(masses, positions, amplitudes, indexing="ij")
    m, x, a = m.ravel(), x.ravel(), a.ravel()
    leaves = np.abs(x + a) > limit
    for x0, amplitude in zip(x[leaves], a[leaves]):
        if outside == "refuse":
            raise InputError(f"position {x0:g} m with amplitude {amplitude:g} m moves to "
                             f"{x0 + amplitude:g} m, outside {stroke}")
        if abs(x0 - amplitude) > limit:
            raise InputError(f"position {x0:g} m with amplitude {amplitude:g} m leaves {stroke} "
                             "in both directions")
    return ScenarioGrid(mass=m, x0=x, amplitude=np.where(leaves, -a, a), mirrored=leaves,
                        profile=profile)

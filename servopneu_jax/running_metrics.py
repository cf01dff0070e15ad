"""The per-move metrics of `metrics.py`, accumulated sample by sample inside the scan.

A sweep keeps only each scenario's summary, so it need not keep its trajectory: this reducer
carries, per move window, the running maxima, sums and counters from which `metrics.py`'s
definitions follow, and the closed loop (`sim.closed_loop.closed_loop_summary`) updates it
at every sample instead of emitting the sample. Memory is then independent of the simulated
duration (measured in `benchmarks/sweep_memory.py`).

The definitions are those of `metrics.window_metrics` (the reference implementation, used on
stored trajectories); `tests/test_sweep.py` checks that both give the same numbers on the
same run: maxima, indices and counts exactly, the two sums (tracking r.m.s., command total
variation) to round-off, since they add in another order. `jerk_rms` is not accumulated (no
summary uses it).

Sample k of the scan holds x_ref[k], the commands u_A[k], u_B[k] and the true position x
after their hold, x = states.x[k + 1], as `metrics.move_metrics` aligns them.
"""

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from servopneu_jax.metrics import MetricSettings
from servopneu_jax.routes import SAMPLE_TIME


class RunningMoveMetrics(eqx.Module):
    """The metrics of the static move `windows` ((start, end, next_start) sample indices,
    `metrics.find_moves`), each from set-point `origin` to `target` [m] (arrays (moves,):
    x_ref at sample start - 1 and at sample end, see `along`), accumulated by `update`.

    `init()` gives the accumulator, `update(acc, k, x, x_prev, x_ref_k, u)` adds sample k
    (x the position after the sample's hold, x_prev the one before, u = (u_A, u_B) [V]),
    `finish(acc)` returns per-move arrays of shape (moves,) under `window_metrics`' keys
    `ess_m`, `overshoot_pct`, `settling_time_s` (NaN when unsettled), `tracking_rms_m`,
    `command_tv_V`, `hunting`, `unstable`.

    Example (the step of `metrics.move_metrics`' example, accumulated in a scan: the same
    numbers):

    >>> import jax
    >>> from servopneu_jax.metrics import find_moves
    >>> x_ref = jnp.concatenate([jnp.zeros(100), jnp.full(900, 0.01)])
    >>> x = jnp.concatenate([jnp.zeros(100), jnp.full(100, 0.0105), jnp.full(800, 0.0101)])
    >>> running = RunningMoveMetrics.along(x_ref, find_moves(np.asarray(x_ref)))
    >>> def sample(acc, k):
    ...     x_prev = x[jnp.maximum(k - 1, 0)]
    ...     return running.update(acc, k, x[k], x_prev, x_ref[k], jnp.zeros(2)), None
    >>> acc, _ = jax.lax.scan(sample, running.init(), jnp.arange(1000))
    >>> moves = running.finish(acc)
    >>> round(float(moves["overshoot_pct"][0]), 3), round(1e3 * float(moves["ess_m"][0]), 3)
    (5.0, 0.1)
    """

    windows: tuple = eqx.field(static=True)
    ss_window: int = eqx.field(static=True)
    target: jnp.ndarray
    direction: jnp.ndarray
    band: jnp.ndarray
    amplitude: jnp.ndarray
    settings: MetricSettings = eqx.field(static=True)

    def __init__(self, windows, origin, target, settings=MetricSettings()):
        self.windows = tuple(tuple(int(i) for i in window) for window in windows)
        self.ss_window = max(1, int(round(settings.ss_window / SAMPLE_TIME)))
        self.target = jnp.asarray(target)
        self.amplitude = self.target - origin
        self.direction = jnp.sign(self.amplitude)
        self.band = jnp.maximum(settings.settle_fraction * jnp.abs(self.amplitude),
                                settings.settle_floor)
        self.settings = settings

    @staticmethod
    def set_point_samples(windows):
        """The samples (start - 1, end) of each window at which x_ref holds its move's origin
        and target: index arrays (moves,) each."""
        windows = np.asarray(windows, dtype=int).reshape(-1, 3)
        return windows[:, 0] - 1, windows[:, 1]

    @classmethod
    def along(cls, x_ref, windows, settings=MetricSettings()):
        """The accumulator of the moves of a stored reference `x_ref` [m], shape (N,)."""
        before, end = cls.set_point_samples(windows)
        return cls(windows, x_ref[before], x_ref[end], settings)

    @property
    def start(self):
        """First sample of each move window (moves,)."""
        return np.array([window[0] for window in self.windows], dtype=int)

    @property
    def end(self):
        """Last sample of each move's reference motion (moves,)."""
        return np.array([window[1] for window in self.windows], dtype=int)

    @property
    def next_start(self):
        """One past each window's last sample (moves,)."""
        return np.array([window[2] for window in self.windows], dtype=int)

    @property
    def ss_start(self):
        """First sample of each window's e_ss stretch (the last `ss_window` samples)."""
        return np.maximum(self.start, self.next_start - self.ss_window)

    @property
    def dwell_start(self):
        """First sample of each dwell's second half (hunting and instability checks)."""
        return self.end + (self.next_start - self.end) // 2

    @property
    def has_tail(self):
        """Whether that second half has at least two samples (else no hunting, ptp 0)."""
        return self.next_start - self.dwell_start >= 2

    def init(self):
        """The accumulator before the first sample.

        Example (one move: per-move maxima start at -inf):

        >>> running = RunningMoveMetrics(((1, 2, 4),), jnp.zeros(1), jnp.full(1, 0.01))
        >>> acc = running.init()
        >>> float(acc["ess"][0]), int(acc["crossings"][0])
        (-inf, 0)
        """
        moves = len(self.windows)
        zeros = jnp.zeros(moves, dtype=self.target.dtype)
        return {
            "overshoot": jnp.full(moves, -jnp.inf, dtype=self.target.dtype),
            "ess": jnp.full(moves, -jnp.inf, dtype=self.target.dtype),
            "last_outside": jnp.full(moves, -1), "tracking_sq": zeros, "tv": zeros,
            "u_prev": jnp.zeros(2, dtype=self.target.dtype), "travel": zeros,
            "tail_max": jnp.full(moves, -jnp.inf, dtype=self.target.dtype),
            "tail_min": jnp.full(moves, jnp.inf, dtype=self.target.dtype),
            "last_sign": zeros, "crossings": jnp.zeros(moves, dtype=int), "end_error": zeros,
        }

    def update(self, acc, k, x, x_prev, x_ref_k, u):
        """The accumulator after sample `k` (module docstring).

        Example (a sample 2 mm past a 10-mm target inside the window: overshoot 20 %):

        >>> running = RunningMoveMetrics(((1, 2, 4),), jnp.zeros(1), jnp.full(1, 0.01))
        >>> acc = running.update(running.init(), 2, 0.012, 0.0, 0.01, jnp.zeros(2))
        >>> round(float(acc["overshoot"][0]) / 0.01 * 100, 3)
        20.0
        """
        s = self.settings
        error = x - self.target
        inside = (k >= self.start) & (k < self.next_start)
        size = jnp.abs(error)
        after_first = inside & (k > self.start)
        du = jnp.sum(jnp.abs(u - acc["u_prev"]))
        in_tail = inside & (k >= self.dwell_start) & self.has_tail
        sign = jnp.where(size > s.resolution, jnp.sign(error), 0.0)
        changed = in_tail & (sign != 0.0) & (acc["last_sign"] != 0.0) & (sign != acc["last_sign"])
        return {
            "overshoot": jnp.where(inside, jnp.maximum(acc["overshoot"], self.direction * error),
                                   acc["overshoot"]),
            "ess": jnp.where(inside & (k >= self.ss_start), jnp.maximum(acc["ess"], size),
                             acc["ess"]),
            "last_outside": jnp.where(inside & (size > self.band), k - self.start,
                                      acc["last_outside"]),
            "tracking_sq": acc["tracking_sq"] + jnp.where(
                (k >= self.start) & (k <= self.end), (x_ref_k - x) ** 2, 0.0),
            "tv": acc["tv"] + jnp.where(after_first, du, 0.0),
            "u_prev": u,
            "travel": acc["travel"] + jnp.where(in_tail & (k > self.dwell_start),
                                                jnp.abs(x - x_prev), 0.0),
            "tail_max": jnp.where(in_tail, jnp.maximum(acc["tail_max"], x), acc["tail_max"]),
            "tail_min": jnp.where(in_tail, jnp.minimum(acc["tail_min"], x), acc["tail_min"]),
            "last_sign": jnp.where(in_tail & (sign != 0.0), sign, acc["last_sign"]),
            "crossings": acc["crossings"] + changed,
            "end_error": jnp.where(k == self.next_start - 1, size, acc["end_error"]),
        }

    def finish(self, acc):
        """Per-move metrics (class docstring) from the accumulator after the last sample.

        Example (the keys, one array entry per move):

        >>> running = RunningMoveMetrics(((1, 2, 4),), jnp.zeros(1), jnp.full(1, 0.01))
        >>> sorted(running.finish(running.init()))[:4]
        ['command_tv_V', 'ess_m', 'hunting', 'overshoot_pct']
        """
        s = self.settings
        length = self.next_start - self.start
        ptp = jnp.where(self.has_tail, acc["tail_max"] - acc["tail_min"], 0.0)
        travel = jnp.where(self.has_tail, acc["travel"], 0.0)
        return {
            "ess_m": acc["ess"],
            "overshoot_pct": 100.0 * jnp.maximum(0.0, acc["overshoot"]) / jnp.abs(self.amplitude),
            "settling_time_s": jnp.where(acc["last_outside"] == length - 1, jnp.nan,
                                         (acc["last_outside"] + 1) * SAMPLE_TIME),
            "tracking_rms_m": jnp.sqrt(acc["tracking_sq"] / (self.end - self.start + 1)),
            "command_tv_V": acc["tv"],
            "hunting": (travel > s.hunting_travel) & (acc["crossings"] >= 2),
            "unstable": (ptp > s.unstable_ptp) | (acc["end_error"] > s.unstable_error),
        }

"""Performance measures of a closed-loop run, per move and per route (exact, unrelaxed).

Moves are found from the sampled reference alone (so a route loaded from CSV is measured like
a built-in one): a move starts at the first sample where x_ref changes after standing still
and ends where it stands still again; its *window* runs from its start to the next move's
start (or the end of the run). Amplitude A = target - start set-point, d = sign(A). All
errors use the true position x (the simulator has it; the encoder would add +-2.5 um).

Per move:
- `overshoot_pct` = 100 max(0, max over the window of d (x - target)) / |A|;
- `ess_m` (steady-state error) = max |x - target| over the last `ss_window` (0.1 s) of the
  window, i.e. just before the next move starts;
- `settling_time_s`: from the move's start to the last time |x - target| exceeds
  max(2 % |A|, `settle_floor` = 0.5 mm, the freeze zone); None if it is still outside at the
  window's end;
- `tracking_rms_m`: r.m.s. of x_ref - x over the move itself (start to end of the reference);
- `jerk_rms`: r.m.s. of the third difference of x / T^3 over the window [m/s^3];
- `command_tv_V`: total variation sum |du_A| + |du_B| over the window [V];
- `hunting`: in the dwell's second half, the piston travels more than `hunting_travel`
  (20 um, four encoder counts) and x - target changes sign at least twice, counting only
  errors larger than one encoder count (a stick-slip limit cycle around the target);
- `unstable`: in the dwell's second half the position's peak-to-peak exceeds
  `unstable_ptp` (1 mm: a sustained oscillation larger than any acceptable error), or the
  error at the window's end exceeds `unstable_error` (5 mm).
A run is unstable if any move is, or if its state went non-finite.
Route summaries: max and mean over moves (`avg_overshoot_pct` is the mean over all moves,
zeros included).
"""

import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax.routes import SAMPLE_TIME


@dataclasses.dataclass(frozen=True)
class MetricSettings:
    """Windows and thresholds of the metric definitions (module docstring), SI units.

    Example (e_ss over the last 0.1 s; hunting needs 20 um of travel):

    >>> settings = MetricSettings()
    >>> settings.ss_window, settings.hunting_travel, settings.unstable_ptp
    (0.1, 2e-05, 0.001)
    """

    ss_window: float = 0.1
    settle_fraction: float = 0.02
    settle_floor: float = 5e-4
    hunting_travel: float = 2e-5
    resolution: float = 5e-6
    unstable_ptp: float = 1e-3
    unstable_error: float = 5e-3


def find_moves(x_ref, tolerance=1e-12):
    """List of (start, end, next_start) sample indices of the moves in x_ref [m], shape (N,)
    (module docstring: a move runs from the first changing sample to the last; its window
    to the next move's start or the end).

    Example (a ramp up over samples 2-3, a step back at sample 6):

    >>> find_moves([0.0, 0.0, 0.01, 0.02, 0.02, 0.02, 0.0, 0.0])
    [(2, 3, 6), (6, 6, 8)]
    """
    x_ref = np.asarray(x_ref)
    changing = np.abs(np.diff(x_ref)) > tolerance  # changing[k]: x_ref[k+1] != x_ref[k]
    moves, k, n = [], 0, len(x_ref)
    while k < n - 1:
        if changing[k]:
            start = k + 1
            end = start
            while end < n - 1 and changing[end]:
                end += 1
            moves.append([start, end])
            k = end
        else:
            k += 1
    windows = []
    for i, (start, end) in enumerate(moves):
        next_start = moves[i + 1][0] if i + 1 < len(moves) else n
        windows.append((start, end, next_start))
    return windows


def window_metrics(x, x_ref, u_A, u_B, window, settings=MetricSettings(), xp=jnp):
    """The metrics of one move (module docstring) as scalars of the array module `xp`.

    `x`, `x_ref`, `u_A`, `u_B` as in `move_metrics`, shape (N,); `window` the move's static
    (start, end, next_start) sample indices from `find_moves`; `xp` = `jax.numpy` (jit- and
    vmap-safe: the batched sweeps) or `numpy` (fast on one trace: `move_metrics`). An
    unsettled move has `settling_time_s` = NaN. This is the one implementation of the
    definitions.

    Example (the step of `move_metrics`' example, in `jax.numpy`):

    >>> x_ref = jnp.concatenate([jnp.zeros(100), jnp.full(900, 0.01)])
    >>> x = jnp.concatenate([jnp.zeros(100), jnp.full(100, 0.0105), jnp.full(800, 0.0101)])
    >>> window = find_moves(np.asarray(x_ref))[0]
    >>> values = window_metrics(x, x_ref, jnp.zeros(1000), jnp.zeros(1000), window)
    >>> window, round(float(values["overshoot_pct"]), 3), float(values["settling_time_s"])
    ((100, 100, 1000), 5.0, 0.1)
    """
    start, end, next_start = window
    x, x_ref = xp.asarray(x), xp.asarray(x_ref)
    u_A, u_B = xp.asarray(u_A), xp.asarray(u_B)
    origin = x_ref[start - 1]
    target = x_ref[min(end, x_ref.shape[0] - 1)]
    amplitude = target - origin
    d = xp.sign(amplitude)
    error = x[start:next_start] - target
    overshoot = 100.0 * xp.maximum(0.0, xp.max(d * error)) / xp.abs(amplitude)
    n_ss = max(1, int(round(settings.ss_window / SAMPLE_TIME)))
    ess = xp.max(xp.abs(error[-n_ss:]))
    band = xp.maximum(settings.settle_fraction * xp.abs(amplitude), settings.settle_floor)
    index = xp.arange(error.shape[0])
    last_outside = xp.max(xp.where(xp.abs(error) > band, index, -1))
    settling = xp.where(last_outside == error.shape[0] - 1, xp.nan,
                        (last_outside + 1) * SAMPLE_TIME)
    tracking = xp.sqrt(xp.mean((x_ref[start:end + 1] - x[start:end + 1]) ** 2))
    if next_start - start > 3:
        jerk_rms = xp.sqrt(xp.mean((xp.diff(x[start:next_start], 3) / SAMPLE_TIME**3) ** 2))
    else:
        jerk_rms = xp.zeros_like(ess)
    tv = (xp.sum(xp.abs(xp.diff(u_A[start:next_start])))
          + xp.sum(xp.abs(xp.diff(u_B[start:next_start]))))
    dwell_start = end + (next_start - end) // 2
    if next_start - dwell_start >= 2:
        tail = x[dwell_start:next_start]
        travel = xp.sum(xp.abs(xp.diff(tail)))
        ptp = xp.max(tail) - xp.min(tail)
        crossings = _sign_changes(tail - target, settings.resolution, xp)
    else:
        travel = ptp = xp.zeros_like(ess)
        crossings = xp.asarray(0)
    hunting = (travel > settings.hunting_travel) & (crossings >= 2)
    unstable = (ptp > settings.unstable_ptp) | (xp.abs(error[-1]) > settings.unstable_error)
    return {
        "from_m": origin, "to_m": target, "amplitude_m": amplitude, "overshoot_pct": overshoot,
        "ess_m": ess, "settling_time_s": settling, "tracking_rms_m": tracking,
        "jerk_rms": jerk_rms, "command_tv_V": tv, "hunting": hunting, "tail_ptp_m": ptp,
        "unstable": unstable,
    }


def _sign_changes(error, resolution, xp):
    """How often the sign of `error` changes, counting only entries with |error| > resolution."""
    sign = xp.where(xp.abs(error) > resolution, xp.sign(error), 0.0)
    index = xp.arange(error.shape[0])
    signed_index = xp.where(sign != 0.0, index, -1)
    last_signed = (jax.lax.cummax(signed_index) if xp is jnp
                   else np.maximum.accumulate(signed_index))
    previous = xp.concatenate([xp.array([-1]), last_signed[:-1]])
    changed = (sign != 0.0) & (previous >= 0) & (sign[xp.maximum(previous, 0)] != sign)
    return xp.sum(changed)


def move_metrics(x, x_ref, u_A, u_B, settings=MetricSettings()):
    """Per-move metrics (list of dicts of Python numbers, see the module docstring).

    `x` true positions at the samples (N,) (states[1:] of a result: the position after each
    held command, aligned with x_ref), `x_ref` (N,), `u_A`, `u_B` (N,).

    Example (a 10 mm step at 0.1 s; the piston jumps 0.5 mm past and settles 0.1 mm past):

    >>> import numpy as np
    >>> x_ref = np.r_[np.zeros(100), np.full(900, 0.01)]
    >>> x = np.r_[np.zeros(100), np.full(100, 0.0105), np.full(800, 0.0101)]
    >>> move = move_metrics(x, x_ref, np.zeros(1000), np.zeros(1000))[0]
    >>> round(move["overshoot_pct"], 3), round(1e3 * move["ess_m"], 3), move["hunting"]
    (5.0, 0.1, False)
    """
    results = []
    for window in find_moves(x_ref):
        values = window_metrics(x, x_ref, u_A, u_B, window, settings, xp=np)
        move = {"start_s": window[0] * SAMPLE_TIME}
        for key, value in values.items():
            value = value.item()
            move[key] = bool(value) if key in ("hunting", "unstable") else float(value)
        if math.isnan(move["settling_time_s"]):
            move["settling_time_s"] = None
        results.append(move)
    return results


def route_summary(moves, nonfinite=False):
    """Max and mean over moves, plus the instability and hunting verdicts of the route.

    Example (the step of `move_metrics`' example):

    >>> import numpy as np
    >>> x_ref = np.r_[np.zeros(100), np.full(900, 0.01)]
    >>> x = np.r_[np.zeros(100), np.full(100, 0.0105), np.full(800, 0.0101)]
    >>> summary = route_summary(move_metrics(x, x_ref, np.zeros(1000), np.zeros(1000)))
    >>> summary["moves"], round(1e3 * summary["max_ess_m"], 3), summary["unstable"]
    (1, 0.1, False)
    """
    if not moves:
        return {"moves": 0, "unstable": bool(nonfinite)}

    def values(key):
        return np.array([m[key] for m in moves], dtype=float)

    overshoot, ess = values("overshoot_pct"), values("ess_m")
    settled = [m["settling_time_s"] for m in moves if m["settling_time_s"] is not None]
    return {
        "moves": len(moves),
        "max_ess_m": float(ess.max()), "mean_ess_m": float(ess.mean()),
        "max_overshoot_pct": float(overshoot.max()), "avg_overshoot_pct": float(overshoot.mean()),
        "max_settling_time_s": float(max(settled)) if settled else None,
        "unsettled_moves": len(moves) - len(settled),
        "max_tracking_rms_m": float(values("tracking_rms_m").max()),
        "mean_jerk_rms": float(values("jerk_rms").mean()),
        "command_tv_V": float(values("command_tv_V").sum()),
        "hunting_count": int(sum(m["hunting"] for m in moves)),
        "unstable": bool(nonfinite or any(m["unstable"] for m in moves)),
    }


def result_metrics(result, settings=MetricSettings()):
    """(per-move list, summary) of one `ClosedLoopResult` (unbatched); the definitions are in
    the module docstring.

    Example (a 20 mm S-curve with the thesis's two-valve controller at 4 kg):

    >>> from servopneu_jax.control.presets import build_controller, preset_gains
    >>> from servopneu_jax.plant.models import FullModel
    >>> from servopneu_jax.plant.params import thesis_params
    >>> from servopneu_jax.routes import route_from_targets
    >>> from servopneu_jax.sim.closed_loop import simulate_closed_loop
    >>> route = route_from_targets([0.02], period=1.0).sampled()
    >>> result = simulate_closed_loop(FullModel(), thesis_params(), build_controller("two-valve"),
    ...                               preset_gains("two-valve"), route.x_ref, route.v_ref,
    ...                               jax.random.key(0))
    >>> moves, summary = result_metrics(result)
    >>> len(moves), summary["max_ess_m"] < 1e-3, summary["unstable"]
    (1, True, False)
    """
    x = np.asarray(result.states.x)[1:]
    moves = move_metrics(x, result.x_ref, result.u_A, result.u_B, settings)
    return moves, route_summary(moves, nonfinite=int(result.nonfinite_sample) >= 0)

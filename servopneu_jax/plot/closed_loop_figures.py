"""Closed-loop figures of the kind of the thesis's Figs 3.3-3.20 and 4.1-4.14.

Inputs are plain numpy arrays (SI); traces are dicts with keys t, x, x_ref, p_A, p_B, u_A,
u_B, direction (one value per 1 ms sample).
"""

import numpy as np

from servopneu_jax.plot.figures import _save, plt


def route_response_figure(path, traces, title):
    """Position against reference (top) and positioning error (bottom), one line per trace.

    `traces` maps a label (e.g. "two-valve") to a trace dict (Figs 4.1/4.2, 4.3/4.4, ...).

    Example (a hand-made trace: a 10 mm step at 0.2 s that stops 0.2 mm short):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "figure.png"
    >>> t = np.arange(1000) * 1e-3
    >>> x_ref = np.where(t >= 0.2, 0.01, 0.0)
    >>> trace = {"t": t, "x_ref": x_ref, "x": 0.98 * x_ref, "p_A": np.full(1000, 2.8e5),
    ...          "p_B": np.full(1000, 3e5), "u_A": np.full(1000, 4.4), "u_B": np.full(1000, 4.428),
    ...          "direction": np.ones(1000)}
    >>> route_response_figure(path, {"made up": trace}, "a 10 mm step")
    >>> path.read_bytes()[:4]
    b'\\x89PNG'
    """
    figure, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    first = next(iter(traces.values()))
    axes[0].plot(first["t"], 1e3 * first["x_ref"], "k--", lw=1, label="reference")
    for label, trace in traces.items():
        axes[0].plot(trace["t"], 1e3 * trace["x"], lw=1.2, label=label)
        axes[1].plot(trace["t"], 1e3 * (trace["x_ref"] - trace["x"]), lw=1, label=label)
    axes[0].set_ylabel("position x [mm]")
    axes[1].set_ylabel("error x_ref - x [mm]")
    axes[1].set_xlabel("time t [s]")
    axes[1].set_ylim(-3.5, 3.5)
    for axis in axes:
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right", fontsize=8)
    axes[0].set_title(title)
    _save(figure, path)


def controller_signals_figure(path, trace, title, window=None):
    """Position, pressures, commands and the active direction of one run (Figs 3.4-3.11, 3.18-3.20).

    Example (the trace of `route_response_figure`'s example, 0.1-0.5 s only):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "figure.png"
    >>> t = np.arange(1000) * 1e-3
    >>> x_ref = np.where(t >= 0.2, 0.01, 0.0)
    >>> trace = {"t": t, "x_ref": x_ref, "x": 0.98 * x_ref, "p_A": np.full(1000, 2.8e5),
    ...          "p_B": np.full(1000, 3e5), "u_A": np.full(1000, 4.4), "u_B": np.full(1000, 4.428),
    ...          "direction": np.ones(1000)}
    >>> controller_signals_figure(path, trace, "a 10 mm step", window=(0.1, 0.5))
    >>> path.read_bytes()[:4]
    b'\\x89PNG'
    """
    t = trace["t"]
    keep = slice(None) if window is None else (t >= window[0]) & (t <= window[1])
    figure, axes = plt.subplots(4, 1, figsize=(10, 9), sharex=True)
    axes[0].plot(t[keep], 1e3 * trace["x_ref"][keep], "k--", lw=1, label="reference")
    axes[0].plot(t[keep], 1e3 * trace["x"][keep], lw=1.2, label="x")
    axes[0].set_ylabel("position [mm]")
    axes[1].plot(t[keep], 1e-5 * trace["p_A"][keep], label="p_A")
    axes[1].plot(t[keep], 1e-5 * trace["p_B"][keep], label="p_B")
    axes[1].axhline(3.0, color="grey", lw=0.8, ls=":")
    axes[1].set_ylabel("pressure [bar abs]")
    axes[2].plot(t[keep], trace["u_A"][keep], lw=0.8, label="u_A")
    axes[2].plot(t[keep], trace["u_B"][keep], lw=0.8, label="u_B")
    axes[2].set_ylabel("valve command [V]")
    axes[3].step(t[keep], trace["direction"][keep], where="post")
    axes[3].set_yticks([-1, 1], ["backward", "forward"])
    axes[3].set_ylabel("active pair")
    axes[3].set_xlabel("time t [s]")
    for axis in axes:
        axis.grid(True, alpha=0.3)
    for axis in axes[:3]:
        axis.legend(loc="upper right", fontsize=8)
    axes[0].set_title(title)
    _save(figure, path)


def mass_robustness_figure(path, traces_by_mass, title):
    """Positioning error of one controller at several payloads (Figs 4.6, 4.8, 4.10).

    Example:

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "figure.png"
    >>> t = np.arange(1000) * 1e-3
    >>> x_ref = np.where(t >= 0.2, 0.01, 0.0)
    >>> trace = {"t": t, "x_ref": x_ref, "x": 0.98 * x_ref, "p_A": np.full(1000, 2.8e5),
    ...          "p_B": np.full(1000, 3e5), "u_A": np.full(1000, 4.4), "u_B": np.full(1000, 4.428),
    ...          "direction": np.ones(1000)}
    >>> mass_robustness_figure(path, {2.0: trace, 8.0: trace}, "made-up traces")
    >>> path.read_bytes()[:4]
    b'\\x89PNG'
    """
    figure, axis = plt.subplots(1, 1, figsize=(10, 4))
    for mass, trace in traces_by_mass.items():
        axis.plot(trace["t"], 1e3 * (trace["x_ref"] - trace["x"]), lw=1, label=f"{mass:g} kg")
    axis.set_ylim(-1.5, 1.5)
    axis.set_ylabel("error x_ref - x [mm]")
    axis.set_xlabel("time t [s]")
    axis.grid(True, alpha=0.3)
    axis.legend(loc="upper right", fontsize=8)
    axis.set_title(title)
    _save(figure, path)


def trace_from_result(result, length=None):
    """Trace dict (numpy) of an unbatched `ClosedLoopResult`, cut to `length` samples.

    Example (0.2 s at rest with the thesis's two-valve controller):

    >>> import jax
    >>> import jax.numpy as jnp
    >>> from servopneu_jax.control.presets import build_controller, preset_gains
    >>> from servopneu_jax.plant.models import FullModel
    >>> from servopneu_jax.plant.params import thesis_params
    >>> from servopneu_jax.sim.closed_loop import simulate_closed_loop
    >>> result = simulate_closed_loop(FullModel(), thesis_params(), build_controller("two-valve"),
    ...                               preset_gains("two-valve"), jnp.zeros(200), jnp.zeros(200),
    ...                               jax.random.key(0))
    >>> trace = trace_from_result(result, length=100)
    >>> sorted(trace), len(trace["x"])
    (['direction', 'p_A', 'p_B', 't', 'u_A', 'u_B', 'x', 'x_ref'], 100)
    """
    n = len(np.asarray(result.x_ref)) if length is None else length
    return {
        "t": np.arange(n) * 1e-3,
        "x": np.asarray(result.states.x)[1:n + 1],
        "x_ref": np.asarray(result.x_ref)[:n],
        "p_A": np.asarray(result.states.p_A)[1:n + 1],
        "p_B": np.asarray(result.states.p_B)[1:n + 1],
        "u_A": np.asarray(result.u_A)[:n],
        "u_B": np.asarray(result.u_B)[:n],
        "direction": np.asarray(result.controller_states.direction)[:n],
    }

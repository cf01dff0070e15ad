"""Figures of a friction identification: residuals, and the identified friction map."""

import numpy as np

from servopneu_jax.plot.figures import _save, plt


def _residual_samples(data, simulated, sample_time):
    """(time [s], residual [m]) of every window sample after its start; `simulated` (windows,
    length) holds the predictions after each start."""
    times = (data.starts[:, None] + np.arange(1, data.x.shape[1])[None, :]) * sample_time
    return times.ravel(), (np.asarray(simulated) - data.x[:, 1:]).ravel()


def residual_figure(path, fit, resolution):
    """Residual (simulated - measured position) over time, against velocity, and its histogram,
    for the training and the held-out windows; the encoder's +-q/2 is marked.

    Example (a friction fit of 4 s of a simulated Coulomb-viscous actuator):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "figure.png"
    >>> from servopneu_jax.identify.excitation import force_driven_trace
    >>> from servopneu_jax.identify.friction_fit import FrictionSettings, fit_friction
    >>> from servopneu_jax.identify.traces import load_trace
    >>> from servopneu_jax.io.trace_csv import write_trace_csv
    >>> from servopneu_jax.plant.params import thesis_params
    >>> columns, metadata = force_driven_trace({"alpha0": 20.0, "sigma2": 60.0}, 4.0,
    ...                                        duration=4.0, model="coulomb-viscous")
    >>> write_trace_csv(path.with_suffix(".csv"), columns, metadata)
    >>> fit = fit_friction(load_trace(path.with_suffix(".csv")), thesis_params(),
    ...                    FrictionSettings(model="coulomb-viscous", mass=4.0, check_held=False))
    >>> residual_figure(path, fit, 1e-6)
    >>> path.read_bytes()[:4]
    b'\\x89PNG'
    """
    T = fit.details["sample_time_s"]
    samples = fit.samples
    figure, axes = plt.subplots(1, 3, figsize=(13, 3.8), layout="constrained")
    sets = [("training", fit.train, fit.result.train_outputs, "C0")]
    if fit.validation is not None:
        sets.append(("validation", fit.validation, fit.result.validation_outputs, "C3"))
    for label, data, simulated, colour in sets:
        t, r = _residual_samples(data, simulated, T)
        index = np.clip(np.round((t - samples["t"][0]) / T).astype(int), 0, len(samples["v"]) - 1)
        axes[0].plot(t, 1e6 * r, ".", ms=1, color=colour, label=label)
        axes[1].plot(1e3 * samples["v"][index], 1e6 * r, ".", ms=1, color=colour)
        axes[2].hist(1e6 * r, bins=80, histtype="step", color=colour, density=True, label=label)
    for axis in axes[:2]:
        for sign in (-1, 1):
            axis.axhline(sign * 0.5e6 * resolution, color="k", lw=0.6, ls="--")
        axis.set_ylabel("residual [um]")
    axes[0].set_xlabel("t [s]")
    axes[0].legend(markerscale=8, fontsize=8)
    axes[1].set_xlabel("velocity (local fit) [mm/s]")
    axes[2].set_xlabel("residual [um]")
    axes[2].set_ylabel("density")
    figure.suptitle(f"Friction fit ({fit.settings.model}): position residuals per shooting window "
                    f"(dashed: +-half an encoder count)")
    _save(figure, path)


def friction_map_figure(path, fit, steady_force, initial_force):
    """F - m a - offset against v on the training samples (what the friction must have been),
    the identified steady-state friction map and the initial guess's map.

    Example (the fit of `residual_figure`'s example, with made-up maps):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "figure.png"
    >>> from servopneu_jax.identify.excitation import force_driven_trace
    >>> from servopneu_jax.identify.friction_fit import FrictionSettings, fit_friction
    >>> from servopneu_jax.identify.traces import load_trace
    >>> from servopneu_jax.io.trace_csv import write_trace_csv
    >>> from servopneu_jax.plant.params import thesis_params
    >>> columns, metadata = force_driven_trace({"alpha0": 20.0, "sigma2": 60.0}, 4.0,
    ...                                        duration=4.0, model="coulomb-viscous")
    >>> write_trace_csv(path.with_suffix(".csv"), columns, metadata)
    >>> fit = fit_friction(load_trace(path.with_suffix(".csv")), thesis_params(),
    ...                    FrictionSettings(model="coulomb-viscous", mass=4.0, check_held=False))
    >>> friction_map_figure(path, fit, lambda v: 20 * np.sign(v) + 60 * v,
    ...                     lambda v: 19 * np.sign(v) + 50 * v)
    >>> path.read_bytes()[:4]
    b'\\x89PNG'
    """
    samples = fit.samples
    values = fit.result.values
    m, offset = values["mass"], values.get("offset", 0.0)
    use = ~samples["held_out"]
    v = samples["v"][use]
    friction = (samples["force"] - m * samples["a"] - offset)[use]
    figure, axes = plt.subplots(1, 2, figsize=(11, 4), layout="constrained")
    for axis, limit in zip(axes, (None, 0.05)):
        shown = slice(None) if limit is None else np.abs(v) < limit
        axis.plot(1e3 * v[shown], friction[shown], ".", ms=1, color="0.6",
                  label="F - m a - offset (local-fit a)")
        top = np.max(np.abs(v)) if limit is None else limit
        grid = np.linspace(-top, top, 801)
        grid = grid[grid != 0.0]
        axis.plot(1e3 * grid, steady_force(grid), color="C0", label="identified (steady state)")
        axis.plot(1e3 * grid, initial_force(grid), color="C1", ls="--", label="initial guess")
        axis.set_xlabel("v [mm/s]")
        axis.set_ylabel("friction force [N]")
    axes[0].legend(fontsize=8, markerscale=8)
    axes[1].set_title("low speeds")
    _save(figure, path)


def characteristic_figure(path, fitted, initial, commands=None):
    """Conductances C1(u) (supply) and C2(u) (exhaust) of the identified and the initial
    characteristic over 0-10 V; below, if `commands` (a sequence of command arrays [V], e.g.
    (u_A, u_B) of the trace) is given, their histogram.

    Example (the shipped characteristic against itself, with a command histogram):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "figure.png"
    >>> from servopneu_jax.plant.params import thesis_params
    >>> valve = thesis_params().valve
    >>> rng = np.random.default_rng(0)
    >>> characteristic_figure(path, valve, valve, commands=(rng.uniform(3, 6, 500),
    ...                                                     rng.uniform(3, 6, 500)))
    >>> path.read_bytes()[:4]
    b'\\x89PNG'
    """
    from servopneu_jax.plant.valve import restriction_conductance

    u = np.linspace(0.0, 10.0, 1001)
    rows = 2 if commands is not None else 1
    figure, axes = plt.subplots(rows, 1, figsize=(8, 3.2 * rows + 0.6), sharex=True,
                                layout="constrained", squeeze=False)
    axis = axes[0, 0]
    for valve, style, label in ((fitted, "-", "identified"), (initial, "--", "initial guess")):
        for restriction, colour, name in ((valve.supply, "C0", "C1 (supply)"),
                                          (valve.exhaust, "C3", "C2 (exhaust)")):
            C = np.asarray(restriction_conductance(u, restriction))
            axis.semilogy(u, C, style, color=colour, label=f"{name}, {label}")
    axis.set_ylabel("conductance [m^3/(Pa s)]")
    axis.legend(fontsize=8)
    if commands is not None:
        axes[1, 0].hist(np.concatenate(commands), bins=200, range=(0, 10), color="0.5")
        axes[1, 0].set_ylabel("samples")
        axes[1, 0].set_yscale("log")
    axes[-1, 0].set_xlabel("command u [V]")
    _save(figure, path)

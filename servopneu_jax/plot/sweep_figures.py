"""Heatmaps of a sweep: steady-state error over payload and start position, per amplitude."""

import numpy as np

from servopneu_jax.plot.figures import _save, plt


def ess_heatmaps(path, rows, title):
    """One panel per requested amplitude: max e_ss [mm] over mass (rows) and x0 (columns).

    `rows`: the columns of `SweepResult.rows()`. Cells are annotated with the value; "U" marks
    an unstable scenario, "H" hunting, and "m" a move mirrored to stay inside the stroke.

    Example (hand-made rows: two payloads x two positions, one move size):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "figure.png"
    >>> rows = {"mass_kg": np.array([2.0, 2.0, 8.0, 8.0]), "x0_m": np.array([0.0, 0.1, 0.0, 0.1]),
    ...         "amplitude_m": np.full(4, 0.01), "max_ess_m": np.array([1e-4, 2e-4, 3e-4, 4e-4]),
    ...         "unstable": np.zeros(4, bool), "hunting_count": np.array([0, 0, 1, 0]),
    ...         "mirrored": np.zeros(4, bool)}
    >>> ess_heatmaps(path, rows, "made-up sweep")
    >>> path.read_bytes()[:4]
    b'\\x89PNG'
    """
    mass, x0 = np.asarray(rows["mass_kg"]), np.asarray(rows["x0_m"])
    requested = np.abs(np.asarray(rows["amplitude_m"]))
    ess = 1e3 * np.asarray(rows["max_ess_m"], dtype=float)
    masses, positions, amplitudes = np.unique(mass), np.unique(x0), np.unique(requested)
    figure, axes = plt.subplots(1, len(amplitudes), squeeze=False, layout="constrained",
                                figsize=(1.0 + 0.9 * len(positions) * len(amplitudes) + 1.5,
                                         1.6 + 0.45 * len(masses)))
    finite = ess[np.isfinite(ess)]
    top = float(finite.max()) if finite.size else 1.0
    image = None
    for axis, amplitude in zip(axes[0], amplitudes):
        table = np.full((len(masses), len(positions)), np.nan)
        marks = np.full(table.shape, "", dtype=object)
        for i in np.nonzero(np.isclose(requested, amplitude))[0]:
            r, c = np.searchsorted(masses, mass[i]), np.searchsorted(positions, x0[i])
            table[r, c] = ess[i]
            marks[r, c] = ("U" if rows["unstable"][i] else "") + \
                ("H" if rows["hunting_count"][i] else "") + ("m" if rows["mirrored"][i] else "")
        image = axis.imshow(table, origin="lower", aspect="auto", cmap="viridis", vmin=0.0,
                            vmax=top)
        for r in range(len(masses)):
            for c in range(len(positions)):
                axis.text(c, r, f"{table[r, c]:.2f}{(' ' + marks[r, c]) if marks[r, c] else ''}",
                          ha="center", va="center", fontsize=7,
                          color="black" if table[r, c] > 0.6 * top else "white")
        axis.set_xticks(range(len(positions)), [f"{1e3 * p:g}" for p in positions])
        axis.set_yticks(range(len(masses)), [f"{m:g}" for m in masses])
        axis.set_xlabel("start position x0 [mm]")
        axis.set_ylabel("payload [kg]")
        axis.set_title(f"|amplitude| {1e3 * amplitude:g} mm")
    figure.colorbar(image, ax=axes[0].tolist(), label="max e_ss [mm]")
    figure.suptitle(title, fontsize=9)
    _save(figure, path)

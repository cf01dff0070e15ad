"""Matplotlib figures (PNG, SI inputs; axes in the units an engineer reads: mm, bar, V, K)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from servopneu_jax.io.atomic import atomic_write_bytes_via  # noqa: E402


def _save(figure, path):
    if figure.get_layout_engine() is None:
        figure.tight_layout()
    atomic_write_bytes_via(path, lambda temporary: figure.savefig(temporary, dpi=110, format="png"))
    plt.close(figure)


def time_constants_figure(path, x, tau_A, tau_B):
    """Chamber time constants tau_A, tau_B over the stroke (thesis Fig. 2.10).

    Example (x [m], tau [s]; a PNG is written atomically):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "figure.png"
    >>> x = np.linspace(-0.19, 0.19, 5)
    >>> time_constants_figure(path, x, 1.7 + 5 * x, 1.7 - 5 * x)
    >>> path.read_bytes()[:4]
    b'\\x89PNG'
    """
    figure, axis = plt.subplots(figsize=(7, 4))
    axis.semilogy(1e3 * np.asarray(x), np.asarray(tau_A), label="tau_A")
    axis.semilogy(1e3 * np.asarray(x), np.asarray(tau_B), label="tau_B")
    axis.set_xlabel("piston position x [mm]")
    axis.set_ylabel("time constant [s]")
    axis.set_title("Chamber time constants at the forward equilibrium (Fig. 2.10)")
    axis.grid(True, which="both", alpha=0.3)
    axis.legend()
    _save(figure, path)


def velocity_sensitivity_figure(path, v, relative_change_ours, relative_change_thesis):
    """Relative velocity change for p_B 3 -> 4 bar against steady velocity (Fig. 2.13).

    Example (fractions, shown in %):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "figure.png"
    >>> velocity_sensitivity_figure(path, [0.05, 0.1, 0.2], [-0.2, -0.25, -0.3], [-0.21, -0.24, -0.3])
    >>> path.read_bytes()[:4]
    b'\\x89PNG'
    """
    figure, axis = plt.subplots(figsize=(7, 4))
    axis.plot(v, 100 * np.asarray(relative_change_ours), "o-", label="this model (eq 2.123)")
    axis.plot(v, 100 * np.asarray(relative_change_thesis), "s--", label="thesis Table 2.8")
    axis.set_xlabel("steady velocity [m/s]")
    axis.set_ylabel("velocity change for +1 bar in p_B [%]")
    axis.set_title("Sensitivity of velocity to p_B (Fig. 2.13)")
    axis.grid(True, alpha=0.3)
    axis.legend()
    _save(figure, path)



def bode_figure(path, systems, frequencies_hz, title):
    """Bode plot (magnitude in dB of the SI gain, phase in degrees) of transfer functions.

    `systems` {label: (numerator, denominator)}, polynomial coefficients highest power first
    (as `plant.equilibrium.transfer_function` returns them); `frequencies_hz` the grid [Hz].
    The phase is unwrapped along the grid.

    Example (a first-order lag 1 / (s / (2 pi 10 Hz) + 1)):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "figure.png"
    >>> system = (np.array([1.0]), np.array([1.0 / (2 * np.pi * 10.0), 1.0]))
    >>> bode_figure(path, {"lag": system}, np.geomspace(0.1, 1000.0, 200), "a 10 Hz lag")
    >>> path.read_bytes()[:4]
    b'\\x89PNG'
    """
    f = np.asarray(frequencies_hz, dtype=float)
    s = 2j * np.pi * f
    figure, (magnitude, phase) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for label, (numerator, denominator) in systems.items():
        response = np.polyval(numerator, s) / np.polyval(denominator, s)
        magnitude.semilogx(f, 20 * np.log10(np.abs(response)), label=label)
        phase.semilogx(f, np.degrees(np.unwrap(np.angle(response))), label=label)
    magnitude.set_ylabel("magnitude [dB of the SI gain]")
    phase.set_ylabel("phase [deg]")
    phase.set_xlabel("frequency [Hz]")
    magnitude.set_title(title)
    for axis in (magnitude, phase):
        axis.grid(True, which="both", alpha=0.3)
    magnitude.legend(fontsize=8)
    _save(figure, path)

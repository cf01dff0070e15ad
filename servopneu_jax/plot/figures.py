"""Matplotlib figures (PNG, SI inputs; axes in the units an engineer reads: mm, bar, V, K)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from servopneu_jax.io.atomic import atomic_write_bytes_via  # noqa: E402


def _save(figure, path):
    figure.tight_layout()
    atomic_write_bytes_via(path, lambda temporary: figure.savefig(temporary, dpi=110, format="png"))
    plt.close(figure)


def open_loop_figure(path, t, states, u_A, u_B, title):
    """Position, velocity, pressures, temperatures and valve commands of an open-loop run."""
    figure, axes = plt.subplots(5, 1, figsize=(8, 11), sharex=True)
    axes[0].plot(t, 1e3 * np.asarray(states.x))
    axes[0].set_ylabel("position x [mm]")
    axes[1].plot(t, np.asarray(states.v))
    axes[1].set_ylabel("velocity v [m/s]")
    axes[2].plot(t, 1e-5 * np.asarray(states.p_A), label="p_A")
    axes[2].plot(t, 1e-5 * np.asarray(states.p_B), label="p_B")
    axes[2].set_ylabel("pressure [bar abs]")
    axes[2].legend()
    axes[3].plot(t, np.asarray(states.T_A), label="T_A")
    axes[3].plot(t, np.asarray(states.T_B), label="T_B")
    axes[3].set_ylabel("temperature [K]")
    axes[3].legend()
    axes[4].step(t, u_A, where="post", label="u_A")
    axes[4].step(t, u_B, where="post", label="u_B")
    axes[4].set_ylabel("valve command [V]")
    axes[4].set_xlabel("time t [s]")
    axes[4].legend()
    for axis in axes:
        axis.grid(True, alpha=0.3)
    axes[0].set_title(title)
    _save(figure, path)


def time_constants_figure(path, x, tau_A, tau_B):
    """Chamber time constants tau_A, tau_B over the stroke (thesis Fig. 2.10)."""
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
    """Relative velocity change for p_B 3 -> 4 bar against steady velocity (Fig. 2.13)."""
    figure, axis = plt.subplots(figsize=(7, 4))
    axis.plot(v, 100 * np.asarray(relative_change_ours), "o-", label="this model (eq 2.123)")
    axis.plot(v, 100 * np.asarray(relative_change_thesis), "s--", label="thesis Table 2.8")
    axis.set_xlabel("steady velocity [m/s]")
    axis.set_ylabel("velocity change for +1 bar in p_B [%]")
    axis.set_title("Sensitivity of velocity to p_B (Fig. 2.13)")
    axis.grid(True, alpha=0.3)
    axis.legend()
    _save(figure, path)


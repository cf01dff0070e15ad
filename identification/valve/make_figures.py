"""Figures of the calibrated plant: tau_A, tau_B over the stroke (Fig. 2.10) and the velocity
sensitivity to p_B (Table 2.8's last column, Fig. 2.13).

    python identification/valve/make_figures.py
"""

import pathlib

import jax
import jax.numpy as jnp
import numpy as np

import servopneu_jax  # noqa: F401
from servopneu_jax.identify.valve_calibration import steady_motion_point
from servopneu_jax.plant.equilibrium import linearise, velocity_sensitivity_to_pressure
from servopneu_jax.plant.params import thesis_params
from servopneu_jax.plot.figures import time_constants_figure, velocity_sensitivity_figure

HERE = pathlib.Path(__file__).resolve().parent


def main():
    params = thesis_params()
    x = np.linspace(-0.195, 0.195, 79)
    taus = np.array([np.asarray(linearise(params, x=float(xi)).tau) for xi in x])
    time_constants_figure(HERE / "tau_over_stroke.png", x, taus[:, 0], taus[:, 1])
    table = np.loadtxt(HERE / "thesis_table_2_8.csv", delimiter=",", comments="#", skiprows=3)
    v, dv_dp_thesis = table[:, 0], table[:, 4]
    p_B = jnp.asarray(3.0e5)
    u_B = jax.vmap(lambda vi: steady_motion_point(vi, p_B, params)[0])(jnp.asarray(v))
    dv_dp = jax.vmap(lambda u: velocity_sensitivity_to_pressure(u, p_B, params))(u_B)
    velocity_sensitivity_figure(HERE / "velocity_sensitivity.png", v,
                                np.asarray(dv_dp) * 1e5 / v, dv_dp_thesis * 1e5 / v)
    print(f"tau_A from {taus[0, 0]:.3f} s to {taus[-1, 0]:.3f} s; "
          f"tau_B from {taus[0, 1]:.3f} s to {taus[-1, 1]:.3f} s over the stroke")
    for vi, ours, theirs in zip(v, np.asarray(dv_dp), dv_dp_thesis):
        print(f"v = {vi:.2f} m/s: dv/dp_B = {ours:.4e} (thesis {theirs:.4e}) m/(s Pa)")


if __name__ == "__main__":
    main()

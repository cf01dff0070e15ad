"""Interaction between the two valves: the relative gain array of the linearised plant.

    python tuning/state_feedback/interaction.py      # prints the table of design.md

Inputs u_A, u_B [V]; outputs the pneumatic force F = p_A A_A - p_B A_B [N] (what moves the
piston) and the pressure level L = (p_A + p_B) / 2 [Pa] (the stiffness), with the piston held
(x fixed: the pressure subsystem of the linearisation, eqs 2.103-2.110, at the Table 2.4
equilibrium). The RGA (Bristol; Astrom, Johansson and Wang 2002 for its use in 2 x 2
decoupling) lambda_11 = 1 / (1 - g12 g21 / (g11 g22)) is printed at standstill (s = 0) and
over frequency, at three positions: lambda_11 near 1 means u_A -> F, u_B -> L pair well;
near 0.5, every input moves both outputs equally and a decoupler is needed.
"""

import numpy as np

import servopneu_jax  # noqa: F401  (float64)
from servopneu_jax.plant.equilibrium import linearise
from servopneu_jax.plant.params import thesis_params


def pressure_gains(linearisation, params, s):
    """G(s) (2 x 2) from (u_A, u_B) to (F, L) with the piston held."""
    A = np.asarray(linearisation.A)[2:, 2:]
    B = np.asarray(linearisation.B)[2:, :]
    C = np.array([[float(params.geometry.A_A), -float(params.geometry.A_B)], [0.5, 0.5]])
    return C @ np.linalg.solve(s * np.eye(2) - A, B)


def relative_gain(G):
    """lambda_11 of a 2 x 2 gain matrix (complex at s != 0)."""
    return 1.0 / (1.0 - G[0, 1] * G[1, 0] / (G[0, 0] * G[1, 1]))


def main():
    params = thesis_params()
    print("| x [mm] | lambda_11 at s = 0 | |lambda_11| at 1 Hz | 10 Hz | 100 Hz |")
    print("|---|---|---|---|---|")
    for x in (-0.15, 0.0, 0.15):
        lin = linearise(params, x=x)
        cells = [f"{relative_gain(pressure_gains(lin, params, 0.0)).real:.3f}"]
        cells += [f"{abs(relative_gain(pressure_gains(lin, params, 2j * np.pi * f))):.3f}"
                  for f in (1.0, 10.0, 100.0)]
        print(f"| {1e3 * x:+.0f} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()

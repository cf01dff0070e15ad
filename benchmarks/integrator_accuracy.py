"""Error of the fixed-step integrator against SciPy Radau (rtol 1e-10) versus its cost.

    python benchmarks/integrator_accuracy.py

Scenario: tests/test_accuracy.py's 2 s (stick-slip creep, a fast move into the upper end stop,
a return), 2 kg. Prints, per substep count, the max position error, the max relative
pressure error, and the run time relative to the 10-substep default, measured in this run.
"""

import sys
import time

import jax
import numpy as np

sys.path.insert(0, "tests")
from conftest import stick_slip_and_stop_commands  # noqa: E402

from servopneu_jax.plant.equilibrium import rest_state  # noqa: E402
from servopneu_jax.plant.models import FullModel  # noqa: E402
from servopneu_jax.plant.params import thesis_params  # noqa: E402
from servopneu_jax.sim.integrator import FixedStepIntegrator  # noqa: E402
from servopneu_jax.sim.open_loop import simulate_open_loop  # noqa: E402
from servopneu_jax.sim.reference import scipy_reference  # noqa: E402


def main():
    params = thesis_params(m=2.0)
    u_A, u_B = stick_slip_and_stop_commands()
    state0 = rest_state(4.4, 4.45, params, x=0.1).state
    start = time.perf_counter()
    reference = scipy_reference(FullModel(), params, state0, u_A, u_B, rtol=1e-10)
    reference_time = time.perf_counter() - start
    rows = []
    for substeps in (2, 5, 10, 20, 40, 80):
        run = jax.jit(lambda p, s, a, b, n=substeps: simulate_open_loop(
            FullModel(), p, s, a, b, integrator=FixedStepIntegrator(substeps=n)).states)
        jax.block_until_ready(run(params, state0, u_A, u_B))
        times = []
        for _ in range(5):
            start = time.perf_counter()
            states = jax.block_until_ready(run(params, state0, u_A, u_B))
            times.append(time.perf_counter() - start)
        x_error = np.max(np.abs(np.asarray(states.x) - reference.x))
        p_error = max(np.max(np.abs(np.asarray(getattr(states, n)) - getattr(reference, n))
                             / getattr(reference, n)) for n in ("p_A", "p_B"))
        rows.append((substeps, x_error, p_error, min(times)))
    base = dict((r[0], r[3]) for r in rows)[10]
    print(f"SciPy Radau reference: {reference_time:.1f} s for 2 s simulated")
    print("| substeps | max position error [um] | max pressure error [%] | time / time(10) |"
          " Radau time / time |")
    print("|---|---|---|---|---|")
    for substeps, x_error, p_error, t in rows:
        print(f"| {substeps} | {1e6 * x_error:.3f} | {100 * p_error:.4f} | {t / base:.2f} |"
              f" {reference_time / t:.0f} |")


if __name__ == "__main__":
    main()

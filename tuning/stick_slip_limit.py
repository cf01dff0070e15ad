"""The smallest move one breakaway makes: a lower bound on what friction leaves to the controller.

    python tuning/stick_slip_limit.py > tuning/stick_slip_limit.md      # about 1 min

The piston rests at mid-stroke (Table 2.4's forward equilibrium). A force loop on the true
pneumatic force F = p_A A_A - p_B A_B (both valves, +-k (F_target - F) about the equilibrium
commands, k = 0.05 V/N) ramps F_target up at `rate` [N/s] until the piston has moved
`detect` [m] (1 um: an ideal sensor; 5 um: one encoder count); from then on both valves
brake as hard as they can (u_A = 0 V, u_B = 10 V) until the true velocity reaches zero, and
then hold F where it is (the loop on F, F_target = F at that instant). Reported: the travel
from rest to the new standstill, 1.5 s later.

Everything a real controller lacks is given here (the true force, the true velocity, zero
delay), so the travel is a lower bound on the step that one stick-slip cycle makes with
these valves and this friction (Table 2.3: breakaway alpha0 + alpha1 = 38.5 N, Coulomb 20 N;
the Stribeck drop, 18.5 N, is excess force the chambers must remove, at a rate the valves'
flow limits). A position error smaller than this travel is corrected only by luck, by moving
the target of the breakaway (planning the slip), or by dither.
"""

import jax
import jax.numpy as jnp
import numpy as np

import servopneu_jax  # noqa: F401  (float64)
from servopneu_jax.plant.equilibrium import THESIS_FORWARD_COMMANDS, rest_state
from servopneu_jax.plant.models import FullModel, pneumatic_force
from servopneu_jax.plant.params import thesis_params, with_mass
from servopneu_jax.sim.integrator import FixedStepIntegrator

GAIN = 0.05  # [V/N] force loop
SAMPLES = 3000  # 3 s at 1 kHz


def breakaway_travel(params, rate, detect):
    """Travel [m] from rest to the next standstill (module docstring); rate [N/s], detect [m]."""
    u_A0, u_B0 = THESIS_FORWARD_COMMANDS
    start = rest_state(u_A0, u_B0, params, x=0.0).state
    integrator, model = FixedStepIntegrator(), FullModel()
    force0 = pneumatic_force(start.p_A, start.p_B, params)

    def body(carry, k):
        state, mode, held = carry  # mode 0 ramp, 1 brake, 2 hold
        force = pneumatic_force(state.p_A, state.p_B, params)
        target = jnp.where(mode == 0, force0 + rate * k * 1e-3, held)
        du = jnp.clip(GAIN * (target - force), -5.0, 5.0)
        u_A = jnp.where(mode == 1, 0.0, jnp.clip(u_A0 + du, 0.0, 10.0))
        u_B = jnp.where(mode == 1, 10.0, jnp.clip(u_B0 - du, 0.0, 10.0))
        state = integrator.step(model, state, u_A, u_B, 0.0, params)
        moved = jnp.abs(state.x - start.x) >= detect
        stopped = (mode == 1) & (state.v <= 0.0)
        new_mode = jnp.where((mode == 0) & moved, 1, jnp.where(stopped, 2, mode))
        held = jnp.where(stopped, pneumatic_force(state.p_A, state.p_B, params), held)
        return (state, new_mode, held), state.x

    (_, mode, _), x = jax.lax.scan(body, (start, jnp.asarray(0), jnp.asarray(0.0)),
                                   jnp.arange(SAMPLES))
    return x[-1] - start.x, mode


def main():
    params = thesis_params()
    travel = jax.jit(jax.vmap(breakaway_travel, in_axes=(None, 0, 0)))
    rates, detects = (20.0, 100.0, 500.0), (1e-6, 5e-6)
    grid = [(r, d) for r in rates for d in detects]
    print("| mass kg | force ramp N/s | detection um | travel of one breakaway um |")
    print("|---|---|---|---|")
    for mass in (2.0, 4.0, 8.0):
        x, mode = travel(with_mass(params, mass), jnp.asarray([g[0] for g in grid]),
                         jnp.asarray([g[1] for g in grid]))
        for (r, d), dx, m in zip(grid, np.asarray(x), np.asarray(mode)):
            note = "" if m == 2 else " (no standstill reached)"
            print(f"| {mass:g} | {r:g} | {1e6 * d:g} | {1e6 * dx:.1f}{note} |")


if __name__ == "__main__":
    main()

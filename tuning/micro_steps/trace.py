"""Trace one scenario of the micro-step studies sample by sample, as their sweeps ran it.

    python tuning/micro_steps/trace.py light scurve 2.1 -0.06 0.0015 --seed 4 --start 1.0 --stop 1.1
    python tuning/micro_steps/trace.py light scurve 2.1 0.175 -0.015 --seed 6 --set brake_lag=0.00075
    python tuning/micro_steps/trace.py one-mm scurve 2.05 0.11 0.0011 --seed 60

The studies list their outliers by grid, noise seed, shape, mass, start and move; this prints
what the fine-positioning controller (FINE_DEFAULTS on the volume-scaled loop, the random-search
two-valve gains, `--set` to change a setting) saw and did in one of them. The scenario is found
in its grid, and its noise key is the sweep's (`fold_in(key(seed), index)`, index its place in
the grid), so the trace is the scenario the tables count; the sweep's own summary of it is
printed first as the check. Grids: `GRIDS`. Columns: t [s]; x_ref, x (true), e = x_ref - x [mm];
`travel` the encoder's travel since the push started [um]; v (true), v_hat (Kalman) [mm/s]; F
the pneumatic force from the filtered pressure readings (what the controller measures), `target`
its force target and B the breakaway force it keeps [N]; `a` the slip acceleration it keeps
[m/s^2]; the mode (0 move, 1 push, 2 brake, 3 hold). Printed: the samples where the mode
changes, within [--start, --stop] s, and every `--every`-th sample there.
"""

import argparse
import sys

import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax.control.observation import measured_pneumatic_force
from servopneu_jax.control.presets import build_controller
from servopneu_jax.plant.models import get_model
from servopneu_jax.plant.params import thesis_params
from servopneu_jax.routes import SAMPLE_TIME
from servopneu_jax.sweep import scenario_lane, simulate_scenario
from servopneu_jax.tune.held_out import HELD_OUT_GRID, grid_of

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import light_end
import corners
import smallest
import cap_range
import one_mm_moves
import record_speed
import tail_rate_long
import tail_rate_mid


#: name: (masses, positions, amplitudes), as the studies' tables name them
GRIDS = {"development": study.DEVELOPMENT_GRID, "wider": study.WIDE_DEVELOPMENT_GRID,
         "light": light_end.LIGHT_DEVELOPMENT_GRID, "corner": corners.GRIDS["corner"],
         "20-35 mm": corners.GRIDS["20-35 mm"],
         "smallest": smallest.SMALLEST_DEVELOPMENT_GRID, "ratchet": cap_range.RATCHET_GRID,
         "record": record_speed.RECORD_GRID, "one-mm": one_mm_moves.ONE_MM_GRID,
         "long-move": tail_rate_long.GRID, "mid-payload": tail_rate_mid.GRID,
         "held-out": HELD_OUT_GRID}


def scenario_index(grid_name, shape, mass, x0, move, nth=0):
    """(index, grid): the `nth` scenario of `shape` in the grid `grid_name` (`GRIDS`) with
    `mass` [kg], start `x0` [m] and `move` [m] (a move the grid mirrored at a stroke end
    matches twice), and the grid (`tune.held_out.grid_of`). ValueError if there is none."""
    grid = grid_of(shape, study.DWELL, GRIDS[grid_name])
    matches = np.flatnonzero(np.isclose(grid.mass, mass) & np.isclose(grid.x0, x0)
                             & np.isclose(grid.amplitude, move))
    if not 0 <= nth < len(matches):
        raise ValueError(f"{len(matches)} scenarios {mass} kg from {x0} m by {move} m in the "
                         f"{grid_name} grid {GRIDS[grid_name]}, no --nth {nth}")
    return int(matches[nth]), grid


def simulate(grid, index, gains, seed):
    """(summary, result): scenario `index` of `grid` with fine-positioning `gains` on the
    volume-scaled loop and noise `seed`, as the studies' sweeps run it: the sweep's own
    summary (`sweep.scenario_lane`) and the simulated run (`sweep.simulate_scenario`: states,
    readings, controller states). The grid's own values are used, not parsed ones: -0.13875
    parsed and the grid's -0.13874999999999998 differ by 3e-17 m, and that alone changes some
    traced outcomes."""
    mass, x0, move = grid.mass[index], grid.x0[index], grid.amplitude[index]
    lane = scenario_lane("fine", gains, thesis_params(), grid.profile, seed,
                         volume_scaling=True)
    summary = lane(mass, x0, move, index)
    unit, unit_rate = (jnp.asarray(a) for a in grid.profile.unit())
    controller = build_controller("fine", volume_scaling=True)
    result = jax.jit(lambda: simulate_scenario(
        get_model("full"), thesis_params(), controller, gains, mass, x0, move,
        unit, unit_rate, jax.random.fold_in(jax.random.key(seed), index)))()
    return summary, result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("grid", choices=sorted(GRIDS))
    parser.add_argument("shape", choices=("scurve", "step"))
    parser.add_argument("mass", type=float, help="[kg]")
    parser.add_argument("x0", type=float, help="start [m]")
    parser.add_argument("move", type=float, help="amplitude [m]")
    parser.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="a fine-positioning setting on top of FINE_DEFAULTS (repeatable)")
    parser.add_argument("--start", type=float, default=0.0, help="[s]")
    parser.add_argument("--stop", type=float, default=float("inf"), help="[s]")
    parser.add_argument("--every", type=int, default=0, help="also every N-th sample")
    parser.add_argument("--nth", type=int, default=0,
                        help="which of the scenarios that match, in grid order (a move the grid "
                             "mirrored at a stroke end matches twice; default 0)")
    args = parser.parse_args()

    try:
        index, grid = scenario_index(args.grid, args.shape, args.mass, args.x0, args.move,
                                     args.nth)
        gains = study.with_settings(study.TUNED, **study.parse_settings(args.set, "trace.py"))
    except (KeyError, TypeError, ValueError) as error:
        sys.exit(f"trace.py: {error}")
    summary, result = simulate(grid, index, gains, args.seed)
    print(f"{args.grid} grid, scenario {index}, seed {args.seed}: max overshoot "
          f"{float(summary['max_overshoot_pct']):.2f} %, max e_ss "
          f"{1e6 * float(summary['max_ess_m']):.1f} um, hunting moves "
          f"{int(summary['hunting_count'])} (the sweep's summary)")

    states, memory = result.states, result.controller_states
    x, v = np.asarray(states.x[:-1]), np.asarray(states.v[:-1])  # at each sample's reading
    x_ref, encoder = np.asarray(result.x_ref), np.asarray(result.x_measured)
    v_hat = np.asarray(result.estimates[:, 1])
    force = np.asarray(measured_pneumatic_force(result.p_A_measured, result.p_B_measured))
    mode, target = np.asarray(memory.mode), np.asarray(memory.force_target)
    breakaway, acceleration = np.asarray(memory.breakaway), np.asarray(memory.slip_acceleration)
    travel = np.asarray(memory.sense) * (encoder - np.asarray(memory.x_start))
    print("t s | x_ref mm | x mm | e mm | travel um | v mm/s | v_hat mm/s | F N | target N | "
          "B N | a m/s^2 | mode")
    for k in range(len(x_ref)):
        t = k * SAMPLE_TIME
        changed = k > 0 and mode[k] != mode[k - 1]
        periodic = args.every > 0 and k % args.every == 0
        if args.start <= t <= args.stop and (changed or periodic):
            print(f"{t:.3f} | {1e3 * x_ref[k]:+.3f} | {1e3 * x[k]:+.3f} | "
                  f"{1e3 * (x_ref[k] - x[k]):+.3f} | {1e6 * travel[k]:+.0f} | {1e3 * v[k]:+.1f} | "
                  f"{1e3 * v_hat[k]:+.1f} | {force[k]:+.1f} | {target[k]:+.1f} | "
                  f"{breakaway[k]:.1f} | {acceleration[k]:.1f} | {int(mode[k])}"
                  f"{' <-' if changed else ''}")


if __name__ == "__main__":
    main()

"""Fine positioning at standstill: the two-valve controller's moves, finished by planned slips.

Why: through stick-slip the PID family stops where the friction catches the piston, 0.1-1 mm
from the target (tuning/universal, tuning/state_feedback). Yet one breakaway need not move
far: a force ramp that brakes with both valves as soon as the encoder counts moves the piston
8-14 um (tuning/stick_slip_limit.md). So once a move is over, this controller stops
regulating position with the linear law and steers the friction instead:

    mode 0, move:   the two-valve controller (section 3.3) drives the valves.
    enter:          the reference stands still, |v_hat| < `v_rest` and |e| < `band`
                    (e = x_ref - x): hold (mode 3) if |e| <= `tolerance`, else push.
    mode 1, push:   a force loop on both valves about their equilibrium commands,
                    u_A = u_A0 + k (F_t - F), u_B = u_B0 - k (F_t - F), k = `force_gain`,
                    F = p_A A_A - p_B A_B from the pressure readings. F_t starts at the force
                    F_0 that friction held at rest (measured on entry; from hold, the held F_0)
                    and ramps at `ramp` [N/s] towards the error
                    while the piston rests (|v_hat| < `v_rest`), held while it moves. Once the
                    encoder has moved `detect` from the start, the push ends when the remaining
                    error d e (d = sign of e at the start) is at most the predicted stopping
                    distance v_hat^2 / (2 `decel`) + `brake_offset`, or at once if the
                    piston moves `detect` the wrong way.
    mode 2, brake:  the force loop with gain `brake_gain` back to F_0 (friction held the piston
                    at F_0, so it holds it there again), until d v_hat <= 0 or `brake_time`.
    mode 3, hold:   F_t = F_0 with gain k; when |e| > `tolerance`, the piston rests and the
                    force is back within `settled` [N] of F_0, push again (new direction).
    a new move (the reference changes) returns to mode 0 from any mode.

The two-valve controller steps every sample (its state stays current; inside its freeze zone
its integrators are held anyway), its commands are used in mode 0 only. The law switches on
measured quantities: the gradient of anything through it with respect to the thresholds is
zero (tune them by search, not by gradient).
"""

import equinox as eqx
import jax.numpy as jnp

from servopneu_jax.control.extended_gains import extended_gains, two_valve_part
from servopneu_jax.control.observation import saturate
from servopneu_jax.control.two_valve import TwoValveController, TwoValveState
from servopneu_jax.plant.params import THESIS_VALUES

ENCODER_COUNT = 5e-6  # [m]

FINE_DEFAULTS = {
    "band": 3e-3, "tolerance": 10e-6, "v_rest": 5e-3, "ramp": 200.0, "force_gain": 0.05,
    "detect": 0.99 * ENCODER_COUNT, "decel": 5.0, "brake_offset": 5e-6, "brake_gain": 1.0,
    "brake_time": 0.03, "settled": 2.0,
}

FineGains = extended_gains(
    "FineGains", __name__, FINE_DEFAULTS,
    "The two-valve gains (`TwoValveGains`) and the fine-positioning settings: `band`, "
    "`tolerance`, `detect`, `brake_offset` [m]; `v_rest` [m/s]; `ramp` [N/s]; `settled` [N]; "
    "`force_gain` and `brake_gain` [V/N]; `decel` [m/s^2]; `brake_time` [s] (module docstring).")

MOVE, PUSH, BRAKE, HOLD = 0, 1, 2, 3


class FineState(eqx.Module):
    """`two_valve` the move controller's state; `mode` (MOVE .. HOLD); `force_target` F_t and
    `force_start` F_0 [N]; `x_start` the encoder reading at the push's start [m]; `sense` d
    (+1 / -1); `brake_elapsed` [s]."""

    two_valve: TwoValveState
    mode: jnp.ndarray
    force_target: jnp.ndarray
    force_start: jnp.ndarray
    x_start: jnp.ndarray
    sense: jnp.ndarray
    brake_elapsed: jnp.ndarray

    @property
    def direction(self):
        """+1 forward, -1 backward (the two-valve controller's active pair)."""
        return self.two_valve.direction


class FineController(eqx.Module):
    """**Fields:** `two_valve` the `TwoValveController` of the moves; `areas` (A_A, A_B) [m^2]
    and `p_atm` [Pa] (Table 2.2, 2.7); `sample_time` [s]."""

    two_valve: TwoValveController = TwoValveController()
    areas: tuple = (THESIS_VALUES["A_A"], THESIS_VALUES["A_B"])
    sample_time: float = eqx.field(static=True, default=1e-3)

    def init(self):
        zero = jnp.asarray(0.0)
        return FineState(two_valve=self.two_valve.init(), mode=jnp.asarray(MOVE),
                         force_target=zero, force_start=zero, x_start=zero,
                         sense=jnp.asarray(1.0),
                         brake_elapsed=zero)

    def rest_commands(self):
        return self.two_valve.rest_commands()

    def step(self, gains, state, obs):
        """One sample: returns the new state and the valve commands (u_A, u_B) [V]."""
        two_valve, (u_A_move, u_B_move) = self.two_valve.step(two_valve_part(gains),
                                                               state.two_valve, obs)
        A_A, A_B = self.areas
        force = obs.p_A * A_A - obs.p_B * A_B
        error = obs.x_ref - obs.x
        at_rest = jnp.abs(obs.v_hat) < gains.v_rest
        moving_reference = (obs.v_ref != 0.0) | (obs.x_ref != obs.x_ref_prev)
        mode, sense, x_start = state.mode, state.sense, state.x_start
        target, force_start, elapsed = state.force_target, state.force_start, state.brake_elapsed

        # transitions, on this sample's readings
        settled = jnp.abs(force - force_start) < gains.settled
        start = at_rest & (jnp.abs(error) > gains.tolerance) & (
            ((mode == HOLD) & settled) | ((mode == MOVE) & (jnp.abs(error) < gains.band)))
        settle = (mode == MOVE) & at_rest & (jnp.abs(error) <= gains.tolerance)
        travel = sense * (obs.x - x_start)
        stopping = sense * error <= obs.v_hat**2 / (2.0 * gains.decel) + gains.brake_offset
        brake = (mode == PUSH) & (((travel >= gains.detect) & stopping) | (travel <= -gains.detect))
        stopped = (mode == BRAKE) & ((sense * obs.v_hat <= 0.0) | (elapsed >= gains.brake_time))

        sense = jnp.where(start, jnp.sign(error), sense)
        x_start = jnp.where(start, obs.x, x_start)
        force_start = jnp.where((start & (mode == MOVE)) | settle, force, force_start)
        target = jnp.where(start | brake | settle, force_start, target)
        mode = jnp.where(start, PUSH, jnp.where(settle | stopped, HOLD,
                                                jnp.where(brake, BRAKE, mode)))
        mode = jnp.where(moving_reference, MOVE, mode)
        target = jnp.where((mode == PUSH) & at_rest,
                           target + sense * gains.ramp * self.sample_time, target)
        elapsed = jnp.where(mode == BRAKE, elapsed + self.sample_time, 0.0)

        # commands
        u0_A, u0_B = self.two_valve.rest_commands()
        du = jnp.where(mode == BRAKE, gains.brake_gain, gains.force_gain) * (target - force)
        u_A = jnp.where(mode == MOVE, u_A_move, saturate(u0_A + du))
        u_B = jnp.where(mode == MOVE, u_B_move, saturate(u0_B - du))
        new_state = FineState(two_valve=two_valve, mode=mode, force_target=target,
                              force_start=force_start, x_start=x_start, sense=sense,
                              brake_elapsed=elapsed)
        return new_state, (u_A, u_B)

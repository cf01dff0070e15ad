"""Fine positioning at standstill (control/fine_positioning.py): the mode sequence by hand, and
what it does to the steady-state error in the closed loop."""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from servopneu_jax.control.extended_gains import two_valve_part
from servopneu_jax.control.fine_positioning import BRAKE, HOLD, MOVE, PUSH
from servopneu_jax.control.observation import CYLINDER, Observation, measured_pneumatic_force
from servopneu_jax.control.presets import build_controller, preset_gains
from servopneu_jax.metrics import result_metrics
from servopneu_jax.plant.models import get_model
from servopneu_jax.plant.params import with_mass
from servopneu_jax.routes import route_from_targets
from servopneu_jax.sim.closed_loop import simulate_closed_loop


def _p_A_for(force, cylinder=CYLINDER, p_B=3.0e5):
    """The chamber-A reading [Pa] at which the measured pneumatic force is `force` [N] (eq 2.5)."""
    A_A, A_B, A_h, p_atm = cylinder
    return (force + p_atm * A_h + p_B * A_B) / A_A


def _obs(x, x_ref, v_hat=0.0, p_A=3.0e5, p_B=3.0e5, moving=False):
    return Observation(x=jnp.asarray(x), p_A=jnp.asarray(p_A), p_B=jnp.asarray(p_B),
                       v_hat=jnp.asarray(v_hat), a_hat=jnp.asarray(0.0),
                       x_ref=jnp.asarray(x_ref), v_ref=jnp.asarray(0.1 if moving else 0.0),
                       x_ref_prev=jnp.asarray(x_ref - (1e-4 if moving else 0.0)))


def test_mode_sequence_by_hand():
    controller = build_controller("fine")
    gains = preset_gains("fine")
    state = controller.init()
    state, _ = controller.step(gains, state, _obs(0.0, 0.01, v_hat=0.1, moving=True))
    assert int(state.mode) == MOVE
    # at rest 0.5 mm short (inside the band, beyond the tolerance): push forward
    state, (u_A, u_B) = controller.step(gains, state, _obs(0.0095, 0.01))
    assert int(state.mode) == PUSH and float(state.sense) == 1.0
    step_force = float(gains.ramp) * 1e-3
    assert float(state.force_target) == pytest.approx(float(gains.hold_force) + step_force)
    force = float(measured_pneumatic_force(3e5, 3e5, controller.cylinder))
    du = float(gains.force_gain) * (float(state.force_target) - force)
    assert float(u_A) == pytest.approx(4.4 + du) and float(u_B) == pytest.approx(4.428 - du)
    # still at rest: the ramp goes on
    state, _ = controller.step(gains, state, _obs(0.0095, 0.01))
    assert float(state.force_target) == pytest.approx(float(gains.hold_force) + 2 * step_force)
    # broke away, 0.1 mm left at 0.25 m/s: stopping distance 0.25^2 / 6 m > 0.1 mm -> brake
    state, _ = controller.step(gains, state, _obs(0.0099, 0.01, v_hat=0.25))
    assert int(state.mode) == BRAKE and float(state.force_target) == float(gains.hold_force)
    # stopped, but the force is not yet back within `settled` of the holding force: brake on
    state, _ = controller.step(gains, state, _obs(0.00999, 0.01, v_hat=0.0, p_A=3.1e5))
    assert int(state.mode) == BRAKE
    p_A_held = _p_A_for(float(gains.hold_force), controller.cylinder)
    state, _ = controller.step(gains, state, _obs(0.00999, 0.01, v_hat=0.0, p_A=p_A_held))
    assert int(state.mode) == HOLD
    # within the tolerance: it stays in hold; a new move beyond the track band returns to the
    # two-valve controller
    state, _ = controller.step(gains, state, _obs(0.009995, 0.01, p_A=p_A_held))
    assert int(state.mode) == HOLD
    state, _ = controller.step(gains, state, _obs(0.01, 0.01 + 2 * gains.track_band,
                                                  v_hat=0.1, moving=True))
    assert int(state.mode) == MOVE


def test_a_push_after_the_first_starts_from_the_preloaded_breakaway_force():
    """The first push ramps from F_0; the force target at its brake is the breakaway force B;
    the next push (after the hold) starts at F_0 + d preload B, d its direction."""
    controller = build_controller("fine")
    gains = preset_gains("fine")
    p_A_held = _p_A_for(float(gains.hold_force), controller.cylinder)
    state = controller.init()
    state, _ = controller.step(gains, state, _obs(0.0, 0.01, v_hat=0.1, moving=True))
    for _ in range(3):  # enter, push and ramp for three samples
        state, _ = controller.step(gains, state, _obs(0.0095, 0.01, p_A=p_A_held))
    assert int(state.mode) == PUSH and float(state.breakaway) == 0.0
    breakaway = float(state.force_target)
    state, _ = controller.step(gains, state, _obs(0.0095 + 2 * gains.detect, 0.01, v_hat=0.25))
    assert int(state.mode) == BRAKE and float(state.breakaway) == pytest.approx(breakaway)
    state, _ = controller.step(gains, state, _obs(0.0101, 0.01, p_A=p_A_held))
    assert int(state.mode) == HOLD  # stopped 0.1 mm past the target: push back
    state, _ = controller.step(gains, state, _obs(0.0101, 0.01, p_A=p_A_held))
    assert int(state.mode) == PUSH and float(state.sense) == -1.0
    expected = float(gains.hold_force) - float(gains.preload) * breakaway - float(gains.ramp) * 1e-3
    assert float(state.force_target) == pytest.approx(expected)


@pytest.mark.parametrize("near_start, short, slip_force, expected", [
    (0.0, 2.5e-5, 40.0, 0.8 * 60.0), (0.9, 2.5e-5, 40.0, 0.9 * 40.0),
    (0.9, 5e-5, 40.0, 0.8 * 60.0), (0.9, 2.5e-5, 0.0, 0.8 * 60.0)])
def test_near_the_target_a_push_starts_from_the_last_slips_measured_force(
        near_start, short, slip_force, expected):
    """A push from hold `short` of the target, B = 60 N, the last slip braked at a measured
    `slip_force`: it starts at F_0 + preload B (0.8 x 60 N), or, with `near_start` s within
    `near_band` (30 um) of the target once a slip force is recorded, at F_0 + s F_s (plus one
    sample's ramp either way; the near ramp's ceiling off)."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), near_start=jnp.asarray(near_start),
                                near_ceiling=jnp.asarray(0.0))
    hold = dataclasses.replace(controller.init(), mode=jnp.asarray(HOLD),
                               breakaway=jnp.asarray(60.0), slip_force=jnp.asarray(slip_force))
    state, _ = controller.step(gains, hold, _obs(0.01 - short, 0.01,
                                                 p_A=_p_A_for(float(gains.hold_force))))
    assert int(state.mode) == PUSH
    np.testing.assert_allclose(float(state.force_target), float(gains.hold_force) + expected
                               + float(gains.ramp) * 1e-3, rtol=1e-6)


@pytest.mark.parametrize("far_preload, far_below, short, move, moving, expected", [
    (0.0, 0.0, 1e-4, 1e-3, False, 0.8 * 60.0), (0.9, 2e-3, 1e-4, 1e-3, False, 0.9 * 60.0),
    (0.9, 2e-3, 5e-5, 1e-3, False, 0.8 * 60.0), (0.9, 2e-3, 1e-4, 3e-3, False, 0.8 * 60.0),
    (0.9, 0.0, 1e-4, 3e-3, False, 0.9 * 60.0), (0.9, 2e-3, 1e-4, 1e-3, True, 0.8 * 60.0)])
def test_far_from_a_standing_target_a_push_on_a_short_move_starts_from_the_far_preload(
        far_preload, far_below, short, move, moving, expected):
    """A push from hold `short` of the target, B = 60 N: it starts at F_0 + preload B (0.8 x
    60 N), or, with `far_preload` p, at F_0 + p B where it starts more than `far_from` (65 um)
    from a standing target on a move shorter than `far_below` (2 mm: a 1-mm move; 0: every
    move): not from 50 um, not on a 3-mm move, not on a moving reference (plus one sample's
    ramp either way)."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), far_preload=jnp.asarray(far_preload),
                                far_from=jnp.asarray(6.5e-5), far_below=jnp.asarray(far_below))
    hold = dataclasses.replace(controller.init(), mode=jnp.asarray(HOLD),
                               breakaway=jnp.asarray(60.0), move_from=jnp.asarray(0.01 - move))
    state, _ = controller.step(gains, hold, _obs(0.01 - short, 0.01, moving=moving,
                                                 p_A=_p_A_for(float(gains.hold_force))))
    assert int(state.mode) == PUSH
    np.testing.assert_allclose(float(state.force_target), float(gains.hold_force) + expected
                               + float(gains.ramp) * 1e-3, rtol=1e-6)


@pytest.mark.parametrize("reversal_wait, held, pushes", [
    (0.0, 10.0, False), (0.3, 0.29, False), (0.3, 0.31, True)])
def test_a_reversal_waits_for_the_force_at_most_the_reversal_wait(reversal_wait, held, pushes):
    """In hold 50 um past the target after a forward push, the measured force 4 N off F_0
    (beyond `settled`, 2 N): the reversal waits for the force, without limit (0) or, with
    `reversal_wait` 0.3 s, until the hold has lasted that long (`in_mode` counts the hold; a push starts it again)."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), reversal_wait=jnp.asarray(reversal_wait))
    assert float(gains.settled) == 2.0
    hold = dataclasses.replace(controller.init(), mode=jnp.asarray(HOLD), sense=jnp.asarray(1.0),
                               breakaway=jnp.asarray(40.0), in_mode=jnp.asarray(held))
    p_A = _p_A_for(float(gains.hold_force) + 4.0, controller.cylinder)
    state, _ = controller.step(gains, hold, _obs(0.01 + 5e-5, 0.01, p_A=p_A))
    assert int(state.mode) == (PUSH if pushes else HOLD)
    assert float(state.in_mode) == pytest.approx(1e-3 if pushes else held + 1e-3)


@pytest.mark.parametrize("retry_tolerance, short, moving, pushes", [
    (0.0, 1e-5, False, True), (1.25e-5, 1e-5, False, False), (1.25e-5, 1.5e-5, False, True),
    (1.25e-5, 1e-5, True, True)])
def test_a_hold_on_a_standing_reference_is_left_beyond_the_retry_tolerance(
        retry_tolerance, short, moving, pushes):
    """In hold, at rest, the force at F_0, the reading `short` of the target: two counts (10 um)
    beyond `tolerance` (7.5 um) start a push, with `retry_tolerance` 12.5 um only three (15
    um), and on a moving reference two again (the pushes that track it keep `tolerance`)."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"),
                                retry_tolerance=jnp.asarray(retry_tolerance))
    assert float(gains.tolerance) == 7.5e-6
    hold = dataclasses.replace(controller.init(), mode=jnp.asarray(HOLD),
                               breakaway=jnp.asarray(40.0))
    p_A = _p_A_for(float(gains.hold_force), controller.cylinder)
    state, _ = controller.step(gains, hold, _obs(0.01 - short, 0.01, p_A=p_A, moving=moving))
    assert int(state.mode) == (PUSH if pushes else HOLD)


@pytest.mark.parametrize(
    "ceiling, near_ramp, short, breakaway, ramp_band, ramp_band_steps, set_point, expected", [
        (0.0, 0.0, 2.5e-5, 60.0, 0.0, 1.0, True, 48.0 + 20 * 0.4),
        (1.05, 0.0, 2.5e-5, 60.0, 0.0, 1.0, True, 42.0),
        (1.05, 50.0, 2.5e-5, 60.0, 0.0, 1.0, True, 42.0 + 19 * 0.05),
        (1.0, 50.0, 2.5e-5, 45.0, 0.0, 1.0, True, 40.0 + 10 * 0.05),
        (1.05, 50.0, 5e-5, 60.0, 0.0, 1.0, True, 48.0 + 20 * 0.4),
        (1.05, 50.0, 5e-5, 60.0, 6e-5, 1.0, True, 42.0 + 19 * 0.05),
        (1.05, 50.0, 2.5e-5, 60.0, 2e-5, 1.0, True, 48.0 + 20 * 0.4),
        (1.05, 50.0, 3.5e-5, 60.0, 4e-5, 0.0, False, 42.0 + 19 * 0.05),
        (1.05, 50.0, 3.5e-5, 60.0, 4e-5, 1.0, True, 42.0 + 19 * 0.05),
        (1.05, 50.0, 3.5e-5, 60.0, 4e-5, 1.0, False, 48.0 + 20 * 0.4)])
def test_near_the_target_a_push_ramps_slowly_beyond_the_last_slips_measured_force(
        ceiling, near_ramp, short, breakaway, ramp_band, ramp_band_steps, set_point, expected):
    """A push from hold `short` of the target, B `breakaway`, the last slip braked at a measured
    F_s = 40 N, 20 samples at rest: it starts at F_0 + preload B (0.8 B) and ramps 0.4 N a
    sample (400 N/s); with `near_ceiling` c within `near_band` (30 um), or within `ramp_band`
    where > 0 (60 um: a push from 50 um too; 20 um: not one from 25 um), it rises at that rate
    only up to c F_s, and beyond at `near_ramp` (50 N/s: 0.05 N a sample; 0: not at all). A
    `ramp_band` of 40 um holds a push from 35 um on every move with `ramp_band_steps` 0, with 1
    on a set-point reference only: after a velocity reference (`set_point` False) it ramps at
    400 N/s throughout, and the standing reference leaves the flag as it was."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), near_ceiling=jnp.asarray(ceiling),
                                near_ramp=jnp.asarray(near_ramp),
                                ramp_band=jnp.asarray(ramp_band),
                                ramp_band_steps=jnp.asarray(ramp_band_steps))
    assert float(gains.near_band) == 3e-5
    state = dataclasses.replace(controller.init(), mode=jnp.asarray(HOLD),
                                breakaway=jnp.asarray(breakaway), slip_force=jnp.asarray(40.0),
                                set_point=jnp.asarray(set_point))
    p_A = _p_A_for(float(gains.hold_force), controller.cylinder)
    for _ in range(20):
        state, _ = controller.step(gains, state, _obs(0.01 - short, 0.01, p_A=p_A))
    assert int(state.mode) == PUSH and bool(state.set_point) == set_point
    np.testing.assert_allclose(float(state.force_target), float(gains.hold_force) + expected,
                               rtol=1e-5)


@pytest.mark.parametrize("before, moved_before, x_ref_prev, v_ref, after", [
    (False, False, 0.009, 0.0, True), (True, False, 0.01, 0.1, False),
    (False, True, 0.01 - 1e-9, 0.0, False), (True, False, 0.01, 0.0, True),
    (False, False, 0.01, 0.0, False)])
def test_the_set_point_flag_is_set_by_a_step_and_cleared_by_a_velocity_reference(
        before, moved_before, x_ref_prev, v_ref, after):
    """`set_point` (the controller state's flag, True at the start): a reference that jumps
    from standing with v_ref = 0 (a step) sets it; one with a velocity reference clears it; an
    S-curve's last sample (it changes by 1e-9 m with v_ref = 0 after moving) leaves it False;
    a standing reference keeps it as it was."""
    controller = build_controller("fine")
    assert bool(controller.init().set_point)
    state = dataclasses.replace(controller.init(), set_point=jnp.asarray(before),
                                reference_moved=jnp.asarray(moved_before))
    obs = Observation(x=jnp.asarray(0.0), p_A=jnp.asarray(3e5), p_B=jnp.asarray(3e5),
                      v_hat=jnp.asarray(0.0), a_hat=jnp.asarray(0.0), x_ref=jnp.asarray(0.01),
                      v_ref=jnp.asarray(v_ref), x_ref_prev=jnp.asarray(x_ref_prev))
    state, _ = controller.step(preset_gains("fine"), state, obs)
    assert bool(state.set_point) == after


@pytest.mark.parametrize("record_speed, raise_, before, expected", [
    (0.01, 0.0, 12.0, 40.0), (0.02, 0.0, 12.0, 12.0), (0.01, 1.0, 50.0, 40.0),
    (0.02, 1.0, 12.0, 40.0), (0.02, 1.0, 50.0, 50.0)])
def test_a_slip_records_its_measured_force_when_its_acceleration_is_recorded(
        record_speed, raise_, before, expected):
    """A push from 1 mm short brakes 70 um short at a measured 15 mm/s with the measured force
    40 N above F_0: the force is recorded as the last slip's (F_s) with `record_speed` 10 mm/s,
    as the acceleration is; with 20 mm/s neither is, and F_s stays as it was, unless
    `slip_force_raise` 1 and it lies below the 40 N measured (12 N: raised; 50 N: kept)."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), encoder_lead=jnp.asarray(0.0),
                                record_speed=jnp.asarray(record_speed),
                                peak_record_speed=jnp.asarray(0.0),
                                slip_force_raise=jnp.asarray(raise_))
    state = _pushing_forward_1mm_short(controller, gains)
    state = dataclasses.replace(state, slip_acceleration=jnp.asarray(7.3),
                                slip_force=jnp.asarray(before))
    state, _ = controller.step(gains, state, _obs(0.01 - 7e-5, 0.01, v_hat=0.015, p_A=_p_A_for(
        float(gains.hold_force) + 40.0)))
    assert int(state.mode) == BRAKE
    np.testing.assert_allclose(float(state.slip_force), expected, rtol=1e-5)


@pytest.mark.parametrize("onward", [True, False])
def test_an_onward_push_does_not_wait_for_the_force_to_settle(onward):
    """From hold, a push in the direction of the last one starts once the force is within
    `resettle` of F_0; a push the other way waits until it is within `settled`."""
    controller = build_controller("fine")
    gains = preset_gains("fine")
    state = controller.init()
    state, _ = controller.step(gains, state, _obs(0.0, 0.01, v_hat=0.1, moving=True))
    state, _ = controller.step(gains, state, _obs(0.0095, 0.01))  # push forward
    state, _ = controller.step(gains, state, _obs(0.0095 + 2 * gains.detect, 0.01, v_hat=0.25))
    assert int(state.mode) == BRAKE
    state, _ = controller.step(gains, state, _obs(0.00996, 0.01, v_hat=0.0))  # brake time
    state = dataclasses.replace(state, mode=jnp.asarray(HOLD))
    # the force 10 N from F_0: beyond `settled` (2 N), within `resettle` (30 N)
    p_A = _p_A_for(float(gains.hold_force) + 10.0, controller.cylinder)
    x = 0.00996 if onward else 0.01004  # still short of the target, or past it
    state, _ = controller.step(gains, state, _obs(x, 0.01, p_A=p_A))
    assert float(gains.settled) < 10.0 < float(gains.resettle)
    assert int(state.mode) == (PUSH if onward else HOLD)


def _pushing_forward_1mm_short(controller, gains):
    """The state of a push forward that started 1 mm short of a standing reference at 10 mm."""
    state = controller.init()
    state, _ = controller.step(gains, state, _obs(0.0, 0.01, v_hat=0.1, moving=True))
    state, _ = controller.step(gains, state, _obs(0.009, 0.01))
    assert int(state.mode) == PUSH
    return state


def _pushing_1mm_short(controller, gains, after_move):
    """A push forward 1 mm short of the reference at 10 mm: after a move of the two-valve
    controller (the reference standing), or from hold following a moving reference."""
    if after_move:
        state = _pushing_forward_1mm_short(controller, gains)
    else:
        hold = dataclasses.replace(controller.init(), mode=jnp.asarray(HOLD))
        state, _ = controller.step(gains, hold, _obs(0.009, 0.01, moving=True))
    assert int(state.mode) == PUSH and bool(state.after_move) == after_move
    return state


@pytest.mark.parametrize("brake_lag", [0.0, 1.5e-3])
def test_the_push_brakes_allowing_for_the_distance_covered_before_the_brake_acts(brake_lag):
    """At 20 mm/s, 2 m/s^2, a push that started 1 mm short after a move (offset
    `slip_offset`, 30 um): brake when the remaining error is at most 0.02 brake_lag +
    0.02^2 / 4 + 3e-5 m; 0.15 mm left lies between 0.13 mm (no lag) and 0.16 mm (1.5 ms), so
    only the push with the lag brakes (the encoder's lead off: the hand-made readings
    jump)."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), brake_lag=jnp.asarray(brake_lag),
                                encoder_lead=jnp.asarray(0.0))
    assert (float(gains.decel), float(gains.slip_offset)) == (2.0, 3e-5)
    state = _pushing_forward_1mm_short(controller, gains)
    state, _ = controller.step(gains, state, _obs(0.01 - 1.5e-4, 0.01, v_hat=0.02))
    assert int(state.mode) == (BRAKE if brake_lag else PUSH)


@pytest.mark.parametrize("encoder_lead", [0.0, 1.0])
def test_the_push_brakes_on_the_encoder_speed_when_it_leads_the_kalman_velocity(encoder_lead):
    """0.1 mm left, v_hat 10 mm/s, the encoder 25 um ahead of its last reading (25 mm/s):
    after the move, the predicted stop is 0.01^2 / 4 + 3e-5 = 0.055 mm on the Kalman
    velocity, (0.01 + encoder_lead 0.015)^2 / 4 + 3e-5 = 0.186 mm with the lead
    (FINE_DEFAULTS' lead 1, the brake lag set to 0), so only the push with the lead brakes."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), encoder_lead=jnp.asarray(encoder_lead),
                                brake_lag=jnp.asarray(0.0))
    state = _pushing_forward_1mm_short(controller, gains)
    x = 0.01 - 1e-4
    state = dataclasses.replace(state, x_last=jnp.asarray(x - 2.5e-5))
    state, _ = controller.step(gains, state, _obs(x, 0.01, v_hat=0.01))
    assert int(state.mode) == (BRAKE if encoder_lead else PUSH)
    assert float(state.x_last) == x


@pytest.mark.parametrize("after_move", [True, False])
def test_after_a_move_a_push_from_beyond_the_brake_offset_predicts_with_the_slip_offset(
        after_move):
    """A push 1 mm short, 0.08 mm left at 10 mm/s: its predicted stop is 0.01^2 / 4 + offset,
    0.055 mm with the 30-um slip offset, 0.09 mm with the 65-um brake offset. After a move
    of the two-valve controller the push goes on; where pushes follow a 1-mm move (within
    the track band) from hold, it brakes."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), encoder_lead=jnp.asarray(0.0))
    assert (float(gains.slip_offset), float(gains.brake_offset)) == (3e-5, 6.5e-5)
    state = _pushing_1mm_short(controller, gains, after_move)
    state, _ = controller.step(gains, state, _obs(0.01 - 8e-5, 0.01, v_hat=0.01))
    assert int(state.mode) == (PUSH if after_move else BRAKE)


@pytest.mark.parametrize("slip_decel, after_move, left, brakes", [
    (0.0, True, 1e-4, True), (4.0, True, 1e-4, False), (4.0, False, 1.4e-4, True)])
def test_a_push_that_predicts_with_the_slip_offset_predicts_its_stop_at_the_slip_decel(
        slip_decel, after_move, left, brakes):
    """A push 1 mm short at 20 mm/s (the brake lag, the encoder's lead and the slip decel's
    two gates off): after a move its predicted stop is 0.02^2 / (2 x 2) + 3e-5 = 0.13 mm at
    `decel` (2 m/s^2), 0.02^2 / (2 x 4) + 3e-5 = 0.08 mm with `slip_decel` 4 m/s^2, so with
    0.1 mm left only the push with it goes on; where pushes follow a 1-mm move from hold (the
    65-um brake offset) the slip decel does not apply: 0.1 + 0.065 mm, and with 0.14 mm left
    it brakes (at 4 m/s^2 it would not: 0.05 + 0.065 mm)."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), slip_decel=jnp.asarray(slip_decel),
                                slip_decel_from=jnp.asarray(0.0),
                                slip_decel_curves=jnp.asarray(0.0),
                                encoder_lead=jnp.asarray(0.0), brake_lag=jnp.asarray(0.0))
    assert float(gains.decel) == 2.0
    state = _pushing_1mm_short(controller, gains, after_move)
    state, _ = controller.step(gains, state, _obs(0.01 - left, 0.01, v_hat=0.02))
    assert int(state.mode) == (BRAKE if brakes else PUSH)


@pytest.mark.parametrize("slip_decel_from, curves, set_point, brakes", [
    (5.0, 0.0, True, False), (7.0, 0.0, True, True), (5.0, 1.0, False, False),
    (5.0, 1.0, True, True)])
def test_the_slip_decel_acts_after_a_fast_slip_and_with_its_curves_gate_on_s_curves_only(
        slip_decel_from, curves, set_point, brakes):
    """The push of the test above (0.1 mm left at 20 mm/s after a move, `slip_decel` 4 m/s^2),
    the slip acceleration on record 6 m/s^2, the kinematic bound off: with `slip_decel_from`
    5 m/s^2 the push goes on, with 7 m/s^2 (the slip on record slower than that: a heavier
    payload) it brakes at `decel`; with `slip_decel_curves` 1 it goes on after a velocity
    reference and brakes on a set-point one (a step)."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), slip_decel=jnp.asarray(4.0),
                                slip_decel_from=jnp.asarray(slip_decel_from),
                                slip_decel_curves=jnp.asarray(curves),
                                encoder_lead=jnp.asarray(0.0), brake_lag=jnp.asarray(0.0),
                                kinematic_speed=jnp.asarray(0.0))
    state = dataclasses.replace(_pushing_1mm_short(controller, gains, True),
                                slip_acceleration=jnp.asarray(6.0),
                                set_point=jnp.asarray(set_point))
    state, _ = controller.step(gains, state, _obs(0.01 - 1e-4, 0.01, v_hat=0.02))
    assert int(state.mode) == (BRAKE if brakes else PUSH)


@pytest.mark.parametrize("ending_after_move, reference_speed, moved_before, after", [
    (1.0, 8e-3, True, True), (1.0, 1.5e-2, True, False), (1.0, 8e-3, False, False),
    (0.0, 8e-3, True, False), (1.0, 0.0, True, True), (0.0, 0.0, True, True)])
def test_with_ending_after_move_pushes_that_take_over_an_ending_reference_finish_the_move(
        ending_after_move, reference_speed, moved_before, after):
    """`after_move` (the slip offset's gate), held by pushes 50 um short that follow the
    reference: with `ending_after_move` 1 a reference that moved 8 um in the last sample, and
    moved in the one before (it ends its move: slower than `ending_speed`, 10 mm/s), keeps it;
    at 15 mm/s, at 8 mm/s from standing (a move that starts) or with the setting 0 it is
    lost; a standing reference keeps it either way."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"),
                                ending_after_move=jnp.asarray(ending_after_move))
    assert float(preset_gains("fine").ending_speed) == 1e-2
    state = dataclasses.replace(controller.init(), mode=jnp.asarray(HOLD),
                                after_move=jnp.asarray(True),
                                reference_moved=jnp.asarray(moved_before))
    x_ref = 0.01
    obs = Observation(x=jnp.asarray(x_ref - 5e-5), p_A=jnp.asarray(3e5), p_B=jnp.asarray(3e5),
                      v_hat=jnp.asarray(0.0), a_hat=jnp.asarray(0.0), x_ref=jnp.asarray(x_ref),
                      v_ref=jnp.asarray(reference_speed),
                      x_ref_prev=jnp.asarray(x_ref - reference_speed * 1e-3))
    state, _ = controller.step(gains, state, obs)
    assert int(state.mode) != MOVE and bool(state.after_move) == after


def test_a_slip_records_its_mean_acceleration_at_the_brake():
    """A push from 1 mm short that brakes 0.1 mm short at 0.1 m/s, 0.9 mm travelled: its mean
    acceleration from rest 0.1^2 / (2 x 0.9e-3) = 5.56 m/s^2 is kept through the brake."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), encoder_lead=jnp.asarray(0.0))
    state = _pushing_forward_1mm_short(controller, gains)
    assert float(state.slip_acceleration) == 0.0
    state, _ = controller.step(gains, state, _obs(0.0099, 0.01, v_hat=0.1))
    assert int(state.mode) == BRAKE
    assert float(state.slip_acceleration) == pytest.approx(0.1**2 / (2 * 0.9e-3), rel=1e-5)
    state, _ = controller.step(gains, state, _obs(0.00995, 0.01, v_hat=0.05))
    assert float(state.slip_acceleration) == pytest.approx(0.1**2 / (2 * 0.9e-3), rel=1e-5)


@pytest.mark.parametrize("record_speed, first_record_speed, before, expected", [
    (0.01, 0.01, 0.0, 0.015**2 / (2 * 0.93e-3)), (0.02, 0.02, 0.0, 0.0),
    (0.02, 0.01, 0.0, 0.015**2 / (2 * 0.93e-3)), (0.02, 0.01, 7.3, 7.3)])
def test_a_slip_records_its_acceleration_only_when_braked_faster_than_the_record_speed(
        record_speed, first_record_speed, before, expected):
    """A push from 1 mm short brakes 70 um short at a measured 15 mm/s (its predicted stop
    0.015^2 / 4 + 30 um = 86 um): its mean acceleration 0.015^2 / (2 x 0.93e-3) is recorded
    with `record_speed` 10 mm/s, not with 20 mm/s (a slow brake's speed trails the slip),
    unless no slip is recorded yet and `first_record_speed` is 10 mm/s (FINE_DEFAULTS' first
    record); a slip recorded before (7.3 m/s^2) is then kept. (Without the peak record, which
    FINE_DEFAULTS use on this short move: the test below.)"""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), encoder_lead=jnp.asarray(0.0),
                                record_speed=jnp.asarray(record_speed),
                                first_record_speed=jnp.asarray(first_record_speed),
                                peak_record_speed=jnp.asarray(0.0))
    state = _pushing_forward_1mm_short(controller, gains)
    state = dataclasses.replace(state, slip_acceleration=jnp.asarray(before))
    state, _ = controller.step(gains, state, _obs(0.01 - 7e-5, 0.01, v_hat=0.015))
    assert int(state.mode) == BRAKE
    assert float(state.slip_acceleration) == pytest.approx(expected, rel=1e-4, abs=1e-9)


@pytest.mark.parametrize("peak_record_speed, peak_below", [(0.0, 0.0), (0.01, 3.5e-3),
                                                           (0.01, 0.0)])
@pytest.mark.parametrize("move", [1e-3, 3e-3, 4e-3])
@pytest.mark.parametrize("speed, left, before", [(0.015, 7e-5, 0.05), (0.025, 1.5e-4, 7.3)])
def test_on_a_short_move_the_peak_record_records_slower_brakes_and_keeps_the_fastest(
        peak_record_speed, peak_below, move, speed, left, before):
    """A push from 1 mm short, the last of a `move` long move, brakes `left` short at a
    measured `speed`: its mean acceleration speed^2 / (2 (1 mm - left)) is 0.121 m/s^2 at
    15 mm/s, 0.368 at 25 mm/s. Without the peak record (`peak_record_speed` 0) it is recorded
    from `record_speed` 20 mm/s, the last slip replacing the record (0.05 kept at 15 mm/s, 7.3
    replaced at 25 mm/s). With `peak_record_speed` 10 mm/s (FINE_DEFAULTS, below 3.5 mm), on a
    move shorter than `peak_below` (0: every move), it is recorded from 10 mm/s and the record
    keeps the fastest (0.05 -> 0.121, 7.3 kept). (`record_speed` pinned at 20 mm/s, the default
    before it was raised to 25 mm/s, under which a brake at 25 mm/s records nothing.)"""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), encoder_lead=jnp.asarray(0.0),
                                record_speed=jnp.asarray(0.02),
                                peak_record_speed=jnp.asarray(peak_record_speed),
                                peak_below=jnp.asarray(peak_below))
    defaults = preset_gains("fine")
    assert (float(defaults.peak_record_speed), float(defaults.peak_below)) == (0.01, 3.5e-3)
    state = dataclasses.replace(_pushing_forward_1mm_short(controller, gains),
                                move_from=jnp.asarray(0.01 - move),
                                slip_acceleration=jnp.asarray(before))
    state, _ = controller.step(gains, state, _obs(0.01 - left, 0.01, v_hat=speed))
    assert int(state.mode) == BRAKE
    measured = speed**2 / (2.0 * (1e-3 - left))
    if peak_record_speed and (peak_below == 0.0 or move < peak_below):
        expected = max(measured, before)
    else:
        expected = measured if speed > 0.02 else before
    assert float(state.slip_acceleration) == pytest.approx(expected, rel=1e-4)


@pytest.mark.parametrize("after_move", [True, False])
@pytest.mark.parametrize("kinematic_speed", [0.0, 1.0])
def test_a_push_brakes_on_the_last_slips_kinematics(after_move, kinematic_speed):
    """The last slip accelerated at 8 m/s^2. A push 1 mm short has travelled 0.2 mm at a
    measured 10 mm/s: as the last slip, it would move at sqrt(2 x 8 x 2e-4) = 57 mm/s and stop
    within 0.057^2 / 4 = 0.8 mm + the offset (30 um after a move of the two-valve controller,
    65 um where pushes finish a 1-mm move from hold), so it brakes 0.8 mm short; on the
    measured speed alone (kinematic speed 0: 0.025 mm + the offset) it goes on. (The slip
    decel is off: every stop predicted at `decel`.)"""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), encoder_lead=jnp.asarray(0.0),
                                kinematic_speed=jnp.asarray(kinematic_speed),
                                slip_decel=jnp.asarray(0.0))
    assert (float(gains.decel), float(gains.brake_offset)) == (2.0, 6.5e-5)
    state = _pushing_1mm_short(controller, gains, after_move)
    state = dataclasses.replace(state, slip_acceleration=jnp.asarray(8.0))
    state, _ = controller.step(gains, state, _obs(0.0092, 0.01, v_hat=0.01))
    assert int(state.mode) == (BRAKE if kinematic_speed else PUSH)


@pytest.mark.parametrize("slip_speed, interval, brakes", [
    (0.0, 0.002, True), (0.0, 0.02, True), (1e-3, 0.002, True), (1e-3, 0.02, False)])
def test_the_kinematic_speed_counts_only_while_the_counts_come_fast(slip_speed, interval,
                                                                    brakes):
    """The last slip accelerated at 30 m/s^2. A push that started 0.1 mm short after a move
    counts once a sample later and again `interval` later, 90 um short: as the last slip it
    would move at sqrt(2 x 30 x 1e-5) = 24.5 mm/s and stop within 0.15 mm + the 30-um slip
    offset, so it brakes; on the measured speed (the encoder's 5 mm/s) it would stop within
    0.04 mm and go on. With `slip_speed` 1 mm/s the kinematic speed counts only when the
    second count comes within 5 um / 1 mm/s = 5 ms of the first: a slip (2 ms, 2.5 mm/s), not
    a creep on the bristles (20 ms, 0.25 mm/s); with 0 it always counts."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), slip_speed=jnp.asarray(slip_speed))
    state = controller.init()
    state, _ = controller.step(gains, state, _obs(0.0, 0.01, v_hat=0.1, moving=True))
    state, _ = controller.step(gains, state, _obs(0.0099, 0.01))
    assert int(state.mode) == PUSH and bool(state.after_move)
    state = dataclasses.replace(state, slip_acceleration=jnp.asarray(30.0))
    for _ in range(round(interval / 1e-3)):
        state, _ = controller.step(gains, state, _obs(0.0099 + 5e-6, 0.01))
    assert int(state.mode) == PUSH
    state, _ = controller.step(gains, state, _obs(0.0099 + 1e-5, 0.01))
    assert float(state.count_speed) == pytest.approx(5e-6 / interval, rel=1e-4)
    assert int(state.mode) == (BRAKE if brakes else PUSH)


@pytest.mark.parametrize("brake_margin", [0.0, 1e-5])
def test_a_push_two_counts_short_brakes_on_its_first_count_within_the_brake_margin(brake_margin):
    """From hold 15 um short (beyond the 7.5 um tolerance), a micro-step starts; after one
    count (5 um) the encoder reads 10 um short. Two-count detection alone pushes on (it
    would brake on reaching the target); within the 10 um margin (FINE_DEFAULTS) the push
    brakes, and the breakaway force B of the last slip is kept."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), brake_margin=jnp.asarray(brake_margin))
    assert float(gains.detect) > 5e-6 and float(gains.tolerance) < 1.5e-5
    hold = dataclasses.replace(controller.init(), mode=jnp.asarray(HOLD),
                               breakaway=jnp.asarray(40.0))
    p_A = _p_A_for(float(gains.hold_force), controller.cylinder)
    state, _ = controller.step(gains, hold, _obs(0.01 - 1.5e-5, 0.01, p_A=p_A))
    assert int(state.mode) == PUSH
    assert float(state.force_target) == pytest.approx(0.8 * 40.0 + float(gains.ramp) * 1e-3)
    state, _ = controller.step(gains, state, _obs(0.01 - 1e-5, 0.01, p_A=p_A))
    assert int(state.mode) == (BRAKE if brake_margin else PUSH)
    assert float(state.breakaway) == 40.0


@pytest.mark.parametrize("near_band, short, force, ramp_band, brakes", [
    (0.0, 2.5e-5, 40.0, 0.0, False), (3e-5, 2.5e-5, 40.0, 0.0, True),
    (3e-5, 2.5e-5, 36.0, 0.0, False), (3e-5, 3.5e-5, 40.0, 0.0, False),
    (3e-5, 3.5e-5, 40.0, 5e-5, False)])
def test_a_push_near_the_target_at_the_breakaway_force_brakes_on_its_first_count(
        near_band, short, force, ramp_band, brakes):
    """A micro-step from hold `short` of the target, the last breakaway force B 40 N, its force
    target now `force` above F_0; the encoder counts once. With two-count detection it pushes
    on; within `near_band` 30 um of the target, once the force has reached `near_force` B
    (1: 40 N), the count is taken for the slip's start and the push brakes (the brake offset,
    65 um, covers the remaining error, so the stopping prediction always holds; one count
    short of the brake margin's 10 um). A wider `ramp_band` (50 um) widens the near ramp only,
    not this band."""
    gains = dataclasses.replace(preset_gains("fine"), near_band=jnp.asarray(near_band),
                                ramp_band=jnp.asarray(ramp_band))
    assert float(gains.near_force) == 1.0 and float(gains.brake_offset) > short
    assert _mode_after_one_count_near_the_target(gains, short, force) == (
        BRAKE if brakes else PUSH)


def _mode_after_one_count_near_the_target(gains, short, force, move=None, moving=False):
    """The mode of a micro-step from hold `short` of the target at 10 mm (the last
    breakaway force B 40 N; the reference `move` from where it started, or as at init),
    its force target set `force` above F_0, after the encoder has counted once."""
    controller = build_controller("fine")
    hold = dataclasses.replace(controller.init(), mode=jnp.asarray(HOLD),
                               breakaway=jnp.asarray(40.0))
    if move is not None:
        hold = dataclasses.replace(hold, move_from=jnp.asarray(0.01 - move))
    p_A = _p_A_for(float(gains.hold_force), controller.cylinder)
    state, _ = controller.step(gains, hold, _obs(0.01 - short, 0.01, p_A=p_A, moving=moving))
    assert int(state.mode) == PUSH
    state = dataclasses.replace(state, force_target=gains.hold_force + force)
    state, _ = controller.step(gains, state,
                               _obs(0.01 - short + 5e-6, 0.01, p_A=p_A, moving=moving))
    return int(state.mode)


@pytest.mark.parametrize("short_near_band, short_standing, move, moving, brakes", [
    (0.0, 0.0, 1e-3, False, False), (4e-5, 0.0, 1e-3, False, True),
    (4e-5, 0.0, 4e-3, False, False), (4e-5, 0.0, 1e-4, True, True),
    (4e-5, 1.0, 1e-4, True, False), (4e-5, 1.0, 1e-4, False, True)])
def test_on_a_short_move_the_short_near_band_replaces_the_near_band(
        short_near_band, short_standing, move, moving, brakes):
    """As above, a micro-step from hold 35 um short, B 40 N reached, one count: outside the
    30-um near band it pushes on; with `short_near_band` 40 um on a move shorter than
    `peak_below` (3.5 mm: 1 mm, or 0.1 mm so far) it brakes on the count, on a 4-mm move it
    pushes on. With `short_standing` 1 the short band acts only on a standing reference (the
    move's length known): on a moving one the 30-um band holds and the push goes on."""
    gains = dataclasses.replace(preset_gains("fine"),
                                short_near_band=jnp.asarray(short_near_band),
                                short_standing=jnp.asarray(short_standing))
    assert (float(gains.near_band), float(gains.peak_below)) == (3e-5, 3.5e-3)
    assert _mode_after_one_count_near_the_target(gains, 3.5e-5, 40.0, move, moving) == (
        BRAKE if brakes else PUSH)


@pytest.mark.parametrize("short_kinematic_speed, move, brakes", [
    (0.0, 1e-3, False), (1.0, 1e-3, True), (1.0, 4e-3, False)])
def test_on_a_short_move_the_short_kinematic_factor_replaces_the_kinematic_one(
        short_kinematic_speed, move, brakes):
    """The push of the kinematic test above, the kinematic speed off (0): on the measured
    speed it goes on; with `short_kinematic_speed` 1 on a move shorter than `peak_below` (3.5
    mm: 1 mm) it brakes on the last slip's kinematics, on a 4-mm move it goes on."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), encoder_lead=jnp.asarray(0.0),
                                kinematic_speed=jnp.asarray(0.0), slip_decel=jnp.asarray(0.0),
                                short_kinematic_speed=jnp.asarray(short_kinematic_speed))
    state = dataclasses.replace(_pushing_1mm_short(controller, gains, True),
                                slip_acceleration=jnp.asarray(8.0),
                                move_from=jnp.asarray(0.01 - move))
    state, _ = controller.step(gains, state, _obs(0.0092, 0.01, v_hat=0.01))
    assert int(state.mode) == (BRAKE if brakes else PUSH)


@pytest.mark.parametrize("cap, cap_below, cap_range, move, last, recorded", [
    (0.0, 0.0, (0.0, 0.0), 1e-3, 45.0, 60.0), (1.4, 2e-3, (0.0, 0.0), 1e-3, 45.0, 56.0),
    (1.4, 2e-3, (0.0, 0.0), 1e-3, 58.0, 58.0), (1.4, 2e-3, (0.0, 0.0), 3e-3, 45.0, 60.0),
    (1.4, 0.0, (0.0, 0.0), 3e-3, 45.0, 56.0), (1.4, 2e-3, (0.0, 0.0), 1e-2, 45.0, 60.0),
    (1.4, 2e-3, (5e-3, 1.2e-2), 1e-3, 45.0, 56.0), (1.4, 2e-3, (5e-3, 1.2e-2), 3e-3, 45.0, 60.0),
    (1.4, 2e-3, (5e-3, 1.2e-2), 1e-2, 45.0, 56.0), (1.4, 2e-3, (5e-3, 1.2e-2), 1e-2, 58.0, 58.0),
    (1.4, 2e-3, (5e-3, 1.2e-2), 1.5e-2, 45.0, 60.0), (0.0, 2e-3, (5e-3, 1.2e-2), 1e-2, 45.0, 60.0)])
def test_a_slip_on_a_short_move_records_a_breakaway_force_capped_by_the_measured_one(
        cap, cap_below, cap_range, move, last, recorded):
    """A push from hold 25 um short of a reference that came `move` from where it started;
    the last breakaway force B `last`, the force target 60 N above F_0 and the measured force
    40 N; the encoder counts twice: the slip is braked and B recorded. Without a cap B is the
    target (60 N); with `breakaway_cap` 1.4 on a move shorter than `cap_below` (0: any move),
    or from `cap_from` up to `cap_to` (`cap_range`; `cap_to` 0: no such range), it rises above
    max(B, 1.4 x 40 N = 56 N) no further; on other moves the cap does not act."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), breakaway_cap=jnp.asarray(cap),
                                cap_below=jnp.asarray(cap_below),
                                cap_from=jnp.asarray(cap_range[0]),
                                cap_to=jnp.asarray(cap_range[1]))
    hold = dataclasses.replace(controller.init(), mode=jnp.asarray(HOLD),
                               breakaway=jnp.asarray(last), move_from=jnp.asarray(0.01 - move))
    state, _ = controller.step(gains, hold, _obs(0.01 - 2.5e-5, 0.01,
                                                 p_A=_p_A_for(float(gains.hold_force))))
    assert int(state.mode) == PUSH
    state = dataclasses.replace(state, force_target=gains.hold_force + 60.0)
    state, _ = controller.step(gains, state, _obs(0.01 - 1.5e-5, 0.01, p_A=_p_A_for(
        float(gains.hold_force) + 40.0)))
    assert int(state.mode) == BRAKE
    np.testing.assert_allclose(float(state.breakaway), recorded, rtol=1e-5)


def test_the_move_is_measured_from_where_the_reference_started_to_move():
    """`move_from` is the reference of the sample before it starts to move, kept while it moves
    and after it stops, until it moves again."""
    controller, gains = build_controller("fine"), preset_gains("fine")
    state = controller.init()
    for x_ref, moving, move_from in ((0.0, False, 0.0), (0.002, True, 0.0019),
                                     (0.003, True, 0.0019), (0.003, False, 0.0019),
                                     (0.005, True, 0.0049)):
        state, _ = controller.step(gains, state, _obs(0.0, x_ref, moving=moving))
        np.testing.assert_allclose(float(state.move_from), move_from, atol=1e-12)


@pytest.mark.parametrize("approach_stop", [0.0, 1e-4])
@pytest.mark.parametrize("ahead", [5e-5, 1e-4, 2e-4])
def test_a_move_creeping_onto_a_standing_reference_brakes_where_a_brake_stops_it_short(
        approach_stop, ahead):
    """The two-valve move creeps backwards at 17 mm/s onto a standing reference, `ahead` short
    of it: a brake at decel 2 m/s^2 stops it within c = 0.017^2 / 4 = 72 um. With
    `approach_stop` 0.1 mm (FINE_DEFAULTS) fine positioning brakes at 100 um (c <= 100 um <=
    c + 0.1 mm); at 200 um it is too early, at 50 um too late for a brake to F_0 (the move
    brakes on); without it the move goes on in each (the piston moves: not at rest, and the
    reference has just stopped)."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), approach_stop=jnp.asarray(approach_stop))
    assert float(gains.decel) == 2.0 and float(gains.band) > ahead
    assert float(preset_gains("fine").approach_stop) == 1e-4
    state, _ = controller.step(gains, controller.init(), _obs(0.01 + ahead, 0.01, v_hat=-0.017))
    window = approach_stop and ahead == 1e-4
    assert int(state.mode) == (BRAKE if window else MOVE)
    assert float(state.sense) == (-1.0 if window else 1.0)  # a brake's sense: the motion's


@pytest.mark.parametrize("ending_speed", [0.0, 1e-2])
@pytest.mark.parametrize("reference_speed", [8e-3, 1.5e-2, "step"])
def test_a_move_creeping_onto_an_ending_reference_brakes_where_a_brake_stops_it_short(
        ending_speed, reference_speed):
    """The creeping move of the test above, 100 um short, while the reference still moves the
    same way: with `ending_speed` 10 mm/s (FINE_DEFAULTS) a reference that moved 8 um in the
    last sample (8 mm/s) is ending and the approach stop brakes; at 15 mm/s, on a step (the
    set-point jumped this sample) or with `ending_speed` 0 the move goes on."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), ending_speed=jnp.asarray(ending_speed))
    assert float(preset_gains("fine").ending_speed) == 1e-2
    x_ref = 0.01
    step = reference_speed == "step"
    shift, v_ref = (5e-3, 0.0) if step else (reference_speed * 1e-3, -reference_speed)
    obs = Observation(x=jnp.asarray(x_ref + 1e-4), p_A=jnp.asarray(3e5), p_B=jnp.asarray(3e5),
                      v_hat=jnp.asarray(-0.017), a_hat=jnp.asarray(0.0),
                      x_ref=jnp.asarray(x_ref), v_ref=jnp.asarray(v_ref),
                      x_ref_prev=jnp.asarray(x_ref + shift))
    state, _ = controller.step(gains, controller.init(), obs)
    ends = ending_speed and reference_speed == 8e-3
    assert int(state.mode) == (BRAKE if ends else MOVE)


@pytest.mark.parametrize("track_band", [0.0, 1e-2])
def test_pushes_track_a_moving_reference_within_the_track_band(track_band):
    """From hold, a reference that starts moving is tracked by pushes while |e| < `track_band`
    (the move controller's integrators held, though |e| is beyond its freeze zone); once the
    error leaves the band, or with `track_band` 0, the two-valve controller moves."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), track_band=jnp.asarray(track_band))
    p_B = 2.8e5  # off the 3-bar reference: a running pressure integrator would move
    p_A_held = _p_A_for(float(gains.hold_force), controller.cylinder, p_B)
    state = dataclasses.replace(controller.init(), mode=jnp.asarray(HOLD))
    held = (float(state.two_valve.integral_fwd), float(state.two_valve.integral_bwd))
    error = 2e-3  # the reference 2 mm ahead and moving: beyond the 0.5-mm freeze zone
    assert float(gains.freeze) < error
    state, _ = controller.step(gains, state, _obs(0.0, error, p_A=p_A_held, p_B=p_B,
                                                  moving=True))
    two_valve = (float(state.two_valve.integral_fwd), float(state.two_valve.integral_bwd))
    if track_band > error:
        assert int(state.mode) == PUSH and float(state.sense) == 1.0
        assert two_valve == held
        state, _ = controller.step(gains, state, _obs(0.0, track_band + 1e-4, p_A=p_A_held,
                                                      p_B=p_B, moving=True))
    else:
        assert two_valve != held
    assert int(state.mode) == MOVE


@pytest.mark.parametrize("decay", [0.0, 0.1])
@pytest.mark.parametrize("moved_before", [True, False])
def test_a_hand_over_from_tracking_pushes_offsets_the_move_reference(decay, moved_before):
    """When tracking pushes fall `track_band` behind a reference that moved in the last sample
    too, the move controller follows x_ref - d, v_ref + d / tau from the next sample on, d the
    error at the hand-over decaying as exp(-T / tau) per sample (tau = `handover_decay`); with
    tau 0, or on a set-point that only now jumped (a step), it sees the reference itself."""
    controller = build_controller("fine")
    gains = dataclasses.replace(preset_gains("fine"), handover_decay=jnp.asarray(decay))
    state = dataclasses.replace(controller.init(), mode=jnp.asarray(PUSH),
                                reference_moved=jnp.asarray(moved_before))
    error = float(gains.track_band) + 1e-4
    state, _ = controller.step(gains, state, _obs(0.0, error, moving=True))
    assert int(state.mode) == MOVE
    d = error if decay > 0.0 and moved_before else 0.0
    assert float(state.handover_offset) == pytest.approx(d, rel=1e-12, abs=0.0)

    obs = _obs(1e-3, error + 1e-4, v_hat=0.2, moving=True)
    new_state, commands = controller.step(gains, state, obs)
    handed = dataclasses.replace(obs, x_ref=obs.x_ref - d, x_ref_prev=obs.x_ref_prev - d,
                                 v_ref=obs.v_ref + (d / decay if d else 0.0))
    move_gains = two_valve_part(gains)
    _, expected = controller.two_valve.step(
        move_gains, state.two_valve, controller.approach(move_gains, gains.approach_decel,
                                                         handed))
    assert [float(u) for u in commands] == pytest.approx([float(u) for u in expected],
                                                         rel=1e-12, abs=1e-12)
    assert float(new_state.handover_offset) == pytest.approx(
        d * np.exp(-controller.sample_time / decay) if d else 0.0, rel=1e-12, abs=0.0)
    if d:  # the offset changes what the move controller commands
        _, plain = controller.two_valve.step(move_gains, state.two_valve, controller.approach(
            move_gains, gains.approach_decel, obs))
        assert [float(u) for u in commands] != [float(u) for u in plain]


def test_the_move_sees_its_error_limited_to_what_it_can_brake_from():
    """With a standing reference the move controller's error is sign(e) min(|e|,
    sqrt(2 approach_decel |e|) / K_pos), by hand at 150 mm; both reference samples move alike
    (the switching strategy sees the same set-point step); no limit while the reference
    moves, for small errors, or with approach_decel 0."""
    controller = build_controller("fine")
    gains = preset_gains("fine")
    move_gains = two_valve_part(gains)
    decel, K_pos = float(gains.approach_decel), float(move_gains.K_pos)
    seen = controller.approach(move_gains, gains.approach_decel, _obs(0.0, 0.15))
    limited = (2.0 * decel * 0.15) ** 0.5 / K_pos
    assert limited < 0.15 and float(seen.x_ref) == pytest.approx(limited)
    assert float(seen.x_ref_prev) == pytest.approx(limited)
    backward = controller.approach(move_gains, gains.approach_decel, _obs(0.0, -0.15))
    assert float(backward.x_ref) == pytest.approx(-limited)
    for obs, decel_setting in ((_obs(0.0, 0.15, moving=True), gains.approach_decel),
                               (_obs(0.0, 1e-3), gains.approach_decel),
                               (_obs(0.0, 0.15), 0.0)):
        unchanged = controller.approach(move_gains, jnp.asarray(decel_setting), obs)
        assert float(unchanged.x_ref) == float(obs.x_ref)
        assert float(unchanged.x_ref_prev) == float(obs.x_ref_prev)
    assert 2.0 * decel / K_pos**2 > 1e-3  # the 1-mm error lies inside the unlimited range


@pytest.mark.parametrize("force_scaling", [0.0, 0.5, 1.0])
def test_force_loop_deviations_scale_with_the_chamber_volumes(force_scaling):
    """On the volume-scaled loop the push's command deviations are multiplied by
    1 + force_scaling (V(x) / V(0) - 1), each valve by its chamber's factor."""
    controller = build_controller("fine", volume_scaling=True)
    gains = dataclasses.replace(preset_gains("fine"), force_scaling=jnp.asarray(force_scaling))
    x = -0.15
    state = controller.init()
    state, _ = controller.step(gains, state, _obs(x, x + 0.01, v_hat=0.1, moving=True))
    state, (u_A, u_B) = controller.step(gains, state, _obs(x, x + 5e-4))
    assert int(state.mode) == PUSH
    force = float(measured_pneumatic_force(3e5, 3e5, controller.cylinder))
    du = float(gains.force_gain) * (float(state.force_target) - force)
    factor_A, factor_B = (float(f) for f in controller.two_valve.volume_factors(x))
    assert factor_A < 0.5 < 1.0 < factor_B  # chamber A nearly at its dead volume
    assert float(u_A) == pytest.approx(4.4 + (1 + force_scaling * (factor_A - 1)) * du)
    assert float(u_B) == pytest.approx(4.428 - (1 + force_scaling * (factor_B - 1)) * du)


def test_fine_positioning_cuts_the_steady_state_error_to_a_few_counts(params):
    """Three moves at 2, 4 and 8 kg with the thesis's gains (seed 3): the two-valve controller
    stops 0.19-0.26 mm off; finished by fine positioning (FINE_DEFAULTS, the unscaled loop),
    measured 13.6 / 7.4 / 7.4 um (their brake margin ends the moves about a count short;
    without the slip offset: 13.6 / 8.2 / 7.5 um; with the encoder's lead alone: 9.4 / 4.0 /
    2.2 um; with the brake lag 1.5 ms instead: 5.6 / 4.0 / 5.1 um; with neither: 6.2 / 2.2 /
    3.5 um; without tracking either, `track_band` 0: 6.4 / 5.3 / 6.7 um; the first settings,
    preset `first`: 17.9 / 22.5 / 7.7 um):
    asserted within issue 7's 20 um (4 counts), and at least 5x better than the two-valve
    controller alone."""
    route = route_from_targets([0.1, -0.05, 0.08], period=1.5).sampled()
    masses = jnp.asarray([2.0, 4.0, 8.0])
    worst = {}
    for kind in ("two-valve", "fine"):
        controller, gains = build_controller(kind), preset_gains(kind)

        def lane(mass, controller=controller, gains=gains):
            return simulate_closed_loop(get_model("full"), with_mass(params, mass), controller,
                                        gains, route.x_ref, route.v_ref, jax.random.key(3))

        results = jax.jit(jax.vmap(lane))(masses)
        worst[kind] = []
        for i in range(len(masses)):
            single = jax.tree_util.tree_map(lambda leaf: np.asarray(leaf[i]), results)
            _, summary = result_metrics(single)
            assert not summary["unstable"] and summary["hunting_count"] == 0
            worst[kind].append(summary["max_ess_m"])
    assert max(worst["fine"]) <= 20e-6, worst
    assert min(worst["two-valve"]) >= 5 * max(worst["fine"]), worst

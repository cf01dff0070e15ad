"""Each controller term against a hand computation, switching and bumpless transfer."""

import jax.numpy as jnp
import numpy as np
import pytest

from servopneu_jax.control.classical import ClassicalGains, ClassicalPID, ClassicalState
from servopneu_jax.control.observation import Observation
from servopneu_jax.control.presets import gain_names, preset_gains
from servopneu_jax.control.two_valve import TwoValveController, TwoValveGains, TwoValveState

T = 1e-3


def observation(**values):
    base = dict(x=0.0, p_A=2.8e5, p_B=3.0e5, v_hat=0.0, a_hat=0.0, x_ref=0.0, v_ref=0.0,
                x_ref_prev=0.0)
    base.update(values)
    return Observation(**{k: jnp.asarray(v) for k, v in base.items()})


def test_classical_terms_dead_zone_and_anti_windup():
    controller, gains = ClassicalPID(), ClassicalGains()
    state = ClassicalState(integral=jnp.asarray(0.05), direction=jnp.asarray(1.0))
    # inside the +-3 mm dead-zone: P + I - D, the integral does not move
    obs = observation(x=0.0, x_ref=2e-3, v_hat=0.01)
    new, (u_A, u_B) = controller.step(gains, state, obs)
    u = 85.0 * 2e-3 + 0.05 - 3.9 * 0.01
    assert float(u_A) == pytest.approx(4.4 + u, abs=1e-12)
    assert float(u_B) == pytest.approx(4.428 - u, abs=1e-12)
    assert float(new.integral) == pytest.approx(0.05, abs=1e-15)
    # outside: the integrator sees e - 3 mm (continuous dead-zone)
    obs = observation(x=0.0, x_ref=5e-3)
    new, _ = controller.step(gains, state, obs)
    assert float(new.integral) == pytest.approx(0.05 + T * 85.0 * 2e-3 / 0.12, rel=1e-12)
    # saturated: u_B would go below 0 V; back-calculation pulls the integral at 1/T_a
    obs = observation(x=0.0, x_ref=0.1)
    new, (u_A, u_B) = controller.step(gains, state, obs)
    u = 85.0 * 0.1 + 0.05
    u_sat = 4.428  # u_B = 4.428 - u_sat = 0 V is the binding limit
    assert float(u_B) == pytest.approx(0.0, abs=1e-12)
    assert float(u_A) == pytest.approx(4.4 + u_sat, abs=1e-12)
    expected = 0.05 + T * (85.0 * (0.1 - 3e-3) / 0.12 + (u_sat - u) / 0.04)
    assert float(new.integral) == pytest.approx(expected, rel=1e-12)


def test_classical_dead_zone_as_a_switch():
    """The other reading of the dead-zone: the integral is off inside +-3 mm and sees the whole
    error outside (a jump at the edge), where the block form sees e - 3 mm."""
    switch, gains = ClassicalPID(dead_zone_form="switch"), ClassicalGains()
    state = ClassicalState(integral=jnp.asarray(0.05), direction=jnp.asarray(1.0))
    new, _ = switch.step(gains, state, observation(x=0.0, x_ref=2.9e-3))
    assert float(new.integral) == pytest.approx(0.05, abs=1e-15)
    new, (u_A, _) = switch.step(gains, state, observation(x=0.0, x_ref=-5e-3))
    assert float(new.integral) == pytest.approx(0.05 - T * 85.0 * 5e-3 / 0.12, rel=1e-12)
    assert float(u_A) == pytest.approx(4.4 - 85.0 * 5e-3 + 0.05, abs=1e-12)  # P and I as before
    with pytest.raises(ValueError, match="dead_zone_form"):
        ClassicalPID(dead_zone_form="window")


def two_valve_by_hand(gains, obs, state, forward):
    """Eqs 3.3, 3.4 and the motion loop of Table 3.3, written out for one direction."""
    e_x = obs["x_ref"] - obs["x"]
    if forward:
        p_main, p_aux, p_main0, u_aux0, integral, d = obs["p_A"], obs["p_B"], 2.8e5, 4.428, state[0], 1
    else:
        p_main, p_aux, p_main0, u_aux0, integral, d = obs["p_B"], obs["p_A"], 3.36e5, 4.428, state[1], -1
    u_prop = gains["K_P"] * (3e5 - p_aux)
    u_ff = d * gains["K_v"] * obs["v_ref"]
    u_pmain = -gains["K_pa"] * (p_main - p_main0)
    u_pressure = integral + u_prop + u_ff + u_pmain
    v_cmd = gains["K_pos"] * e_x
    u_motion = (u_aux0 + d * gains["K_vel"] * (v_cmd - obs["v_hat"]) + d * gains["K_d"] * obs["a_hat"]
                + gains["K_ep"] * (3e5 - p_aux) / 1e5)
    frozen = abs(e_x) < gains["freeze"]
    integral_next = integral if frozen else integral + T * gains["K_P"] * (3e5 - p_aux) / gains["Ti_P"]
    return u_pressure, u_motion, integral_next, u_prop + u_ff + u_pmain


@pytest.mark.parametrize("forward", [True, False])
@pytest.mark.parametrize("e_x", [2e-3, 2e-4])  # outside and inside the 0.5 mm freeze zone
def test_two_valve_terms_match_the_hand_computation(forward, e_x):
    controller = TwoValveController()
    gains = preset_gains("two-valve")
    g = {name: float(getattr(gains, name)) for name in gain_names("two-valve")}
    values = dict(x=0.01, x_ref=0.01 + (e_x if forward else -e_x), p_A=2.9e5, p_B=3.1e5,
                  v_hat=0.05 if forward else -0.05, a_hat=0.3, v_ref=0.08 if forward else -0.08)
    values["x_ref_prev"] = values["x_ref"] - (1e-5 if forward else -1e-5)
    obs = observation(**values)
    state = TwoValveState(integral_fwd=jnp.asarray(4.5), integral_bwd=jnp.asarray(4.6),
                          direction=jnp.asarray(1.0 if forward else -1.0))
    new, (u_A, u_B) = controller.step(gains, state, obs)
    u_pressure, u_motion, integral_next, rest = two_valve_by_hand(g, values, (4.5, 4.6), forward)
    main, aux = (u_A, u_B) if forward else (u_B, u_A)
    assert float(main) == pytest.approx(u_pressure, abs=1e-12)
    assert float(aux) == pytest.approx(u_motion, abs=1e-12)
    active = new.integral_fwd if forward else new.integral_bwd
    assert float(active) == pytest.approx(integral_next, abs=1e-12)
    # eq 3.18: the inactive pressure integrator is reset to continue the motion command
    inactive = new.integral_bwd if forward else new.integral_fwd
    _, _, _, rest_other = two_valve_by_hand(g, values, (4.5, 4.6), not forward)
    assert float(inactive) == pytest.approx(u_motion - rest_other, abs=1e-12)


@pytest.mark.parametrize("forward", [True, False])
def test_volume_scaling_scales_each_valve_deviation_by_its_chamber_volume(forward):
    """At mid-stroke the volume-scaled controller is the two-valve one; at x the deviation
    of valve A's command from its rest value (and its integrator's step) scales by
    V_A(x)/V_A(0), valve B's by V_B(x)/V_B(0) (the thesis geometry)."""
    plain, scaled = TwoValveController(), TwoValveController(volume_scaling=True)
    gains = preset_gains("two-valve")
    A_A, A_B, l, V_d = 8.0425e-4, 6.9115e-4, 0.4, 5.15e-5
    for x in (0.0, -0.19, 0.17):
        e_x = 1e-3 if forward else -1e-3
        obs = observation(x=x, x_ref=x + e_x, x_ref_prev=x + e_x - (1e-5 if forward else -1e-5),
                          p_A=2.9e5, p_B=3.1e5, v_hat=0.03 if forward else -0.03, a_hat=0.3,
                          v_ref=0.05 if forward else -0.05)
        state = TwoValveState(integral_fwd=jnp.asarray(4.5), integral_bwd=jnp.asarray(4.6),
                              direction=jnp.asarray(1.0 if forward else -1.0))
        (new_p, u_p), (new_s, u_s) = plain.step(gains, state, obs), scaled.step(gains, state, obs)
        ratio_A = (V_d + A_A * (l / 2 + x)) / (V_d + A_A * l / 2)
        ratio_B = (V_d + A_B * (l / 2 - x)) / (V_d + A_B * l / 2)
        assert all(0.0 < float(u) < 10.0 for u in (*u_p, *u_s))  # no saturation
        if forward:  # A: pressure controller (integrator 4.5 + terms); B: motion (rest 4.428)
            assert float(u_s[0]) - 4.5 == pytest.approx(ratio_A * (float(u_p[0]) - 4.5))
            assert float(u_s[1]) - 4.428 == pytest.approx(ratio_B * (float(u_p[1]) - 4.428))
            step_s, step_p = new_s.integral_fwd - 4.5, new_p.integral_fwd - 4.5
            assert float(step_s) == pytest.approx(ratio_A * float(step_p))
        else:  # B: pressure controller (4.6 + terms); A: motion (rest 4.428)
            assert float(u_s[1]) - 4.6 == pytest.approx(ratio_B * (float(u_p[1]) - 4.6))
            assert float(u_s[0]) - 4.428 == pytest.approx(ratio_A * (float(u_p[0]) - 4.428))
        if x == 0.0:
            assert float(u_s[0]) == float(u_p[0]) and float(u_s[1]) == float(u_p[1])


def test_volume_scaling_reaches_every_two_valve_kind_and_no_other():
    from servopneu_jax.cli.closed_loop_commands import two_valve_settings
    from servopneu_jax.control.presets import build_controller
    from servopneu_jax.io.errors import InputError

    assert build_controller("volume-scaled").volume_scaling
    assert not build_controller("two-valve").volume_scaling
    fine = build_controller("fine", **two_valve_settings("fine", 2, True))
    assert fine.two_valve.volume_scaling and fine.two_valve.strategy == 2
    scheduled = build_controller("scheduled", **two_valve_settings("scheduled", 1, True))
    assert scheduled.two_valve.volume_scaling and scheduled.two_valve.strategy == 1
    assert build_controller("volume-scaled", **two_valve_settings("volume-scaled")).volume_scaling
    with pytest.raises(InputError, match="apply to the two-valve"):
        two_valve_settings("classical", 2, True)


def test_velocity_to_pressure_switch_is_bumpless_and_the_other_is_not():
    """At a reversal, the valve passing from motion to pressure control keeps its command."""
    controller, gains = TwoValveController(), preset_gains("two-valve")
    obs = observation(x=0.05, x_ref=0.0504, x_ref_prev=0.0503, p_A=2.9e5, p_B=3.2e5,
                      v_hat=0.004, a_hat=0.1, v_ref=0.0)
    state, (u_A0, u_B0) = controller.step(gains, controller.init(), obs)
    assert float(state.direction) == 1.0
    # the same measurement, but the reference now moves backward: strategy 2 switches
    reversed_obs = observation(x=0.05, x_ref=0.0504, x_ref_prev=0.0505, p_A=2.9e5, p_B=3.2e5,
                               v_hat=0.004, a_hat=0.1, v_ref=0.0)
    state, (u_A1, u_B1) = controller.step(gains, state, reversed_obs)
    assert float(state.direction) == -1.0
    assert float(u_B1) == pytest.approx(float(u_B0), abs=1e-12)  # motion -> pressure: bumpless
    assert abs(float(u_A1) - float(u_A0)) > 0.01  # pressure -> motion: a bump, as the thesis says


def test_strategy_two_holds_the_direction_while_the_reference_stands_still():
    controller, gains = TwoValveController(), preset_gains("two-valve")
    state = TwoValveState(integral_fwd=jnp.asarray(4.4), integral_bwd=jnp.asarray(4.47),
                          direction=jnp.asarray(-1.0))
    # standing still with x above the target: strategy 2 stays backward, strategy 1 too;
    # below the target strategy 1 flips to forward, strategy 2 does not
    obs = observation(x=0.0, x_ref=1e-3, x_ref_prev=1e-3)
    assert float(controller.step(gains, state, obs)[0].direction) == -1.0
    first = TwoValveController(strategy=1)
    assert float(first.step(gains, state, obs)[0].direction) == 1.0


def test_pressure_integrator_anti_windup_at_saturation():
    controller, gains = TwoValveController(), preset_gains("two-valve")
    obs = observation(x=0.0, x_ref=0.01, x_ref_prev=0.0099, v_ref=0.8, p_B=2.0e5)
    state = TwoValveState(integral_fwd=jnp.asarray(6.0), integral_bwd=jnp.asarray(4.47),
                          direction=jnp.asarray(1.0))
    new, (u_A, _) = controller.step(gains, state, obs)
    u = 6.0 + 2e-5 * 1e5 + 10.0 * 0.8 - 2e-5 * (2.8e5 - 2.8e5)
    assert float(u_A) == 10.0
    expected = 6.0 + T * (2e-5 * 1e5 / 0.09 + (10.0 - u) / 0.35)
    assert float(new.integral_fwd) == pytest.approx(expected, abs=1e-12)


def test_presets_are_the_thesis_tables():
    universal = preset_gains("two-valve", "universal")
    specific = preset_gains("two-valve", "specific")
    assert float(universal.K_pos) == 35.0 and float(specific.K_pos) == 42.0
    assert float(universal.K_ep) == 1.45 and float(specific.K_ep) == 0.8
    assert float(universal.freeze) == 5e-4 and float(specific.freeze) == 3e-4
    for name in ("K_P", "Ti_P", "K_v", "K_pa", "Ta_P", "K_vel", "K_d"):
        assert float(getattr(universal, name)) == float(getattr(specific, name))
    classical = preset_gains("classical")
    assert [float(getattr(classical, n)) for n in gain_names("classical")] == [85.0, 3.9, 0.12, 0.04, 3e-3]
    assert isinstance(universal, TwoValveGains) and np.isclose(float(universal.K_vel), -40.0)

"""Routes (shapes, named routes, CSV) and the metric definitions on hand-made trajectories."""

import numpy as np
import pytest

from servopneu_jax.io.errors import InputError
from servopneu_jax.metrics import find_moves, move_metrics, route_summary
from servopneu_jax.routes import (
    Route,
    named_route,
    random_route,
    read_route_csv,
    sweep_route,
    thesis_route,
    write_route_csv,
)


def _amplitudes(route):
    previous, out = route.x0, []
    for target in route.targets:
        out.append(target - previous)
        previous = target
    return np.array(out)


def test_scurve_is_smooth_lasts_at_most_0p6_s_and_its_velocity_is_the_derivative():
    route = Route(x0=0.0, times=(0.1,), targets=(0.15,), duration=1.0)
    x, v = route.sample()
    moving = np.nonzero(np.abs(np.diff(x)) > 0)[0]
    assert (moving[-1] - moving[0] + 1) * 1e-3 <= 0.6 + 1e-9
    np.testing.assert_allclose(np.gradient(x, 1e-3)[200:600], v[200:600], atol=2e-5)
    assert v.max() == pytest.approx(1.875 * 0.15 / 0.6, rel=1e-4)
    acceleration = np.diff(v) / 1e-3
    assert np.max(np.abs(np.diff(acceleration))) < 0.5  # no jumps in acceleration
    assert x[-1] == 0.15 and x[0] == 0.0


def test_named_routes_meet_their_definitions():
    thesis = thesis_route()
    amplitudes = np.abs(_amplitudes(thesis))
    assert len(thesis.targets) >= 10
    assert amplitudes.min() == pytest.approx(2e-3) and amplitudes.max() == pytest.approx(0.15)
    assert (_amplitudes(thesis) > 0).any() and (_amplitudes(thesis) < 0).any()
    sweep = sweep_route()
    assert max(sweep.targets) == pytest.approx(0.195) and min(sweep.targets) == pytest.approx(-0.195)
    assert np.abs(_amplitudes(sweep)).min() == pytest.approx(1e-3)
    a, b = random_route(5), random_route(5)
    assert a == b and random_route(6) != a
    assert all(abs(t) <= 0.195 for t in random_route(11, count=40).targets)
    assert len(find_moves(thesis.sample()[0])) == len(thesis.targets)
    assert len(find_moves(thesis_route("step").sample()[0])) == len(thesis.targets)


def test_bad_routes_are_refused(tmp_path):
    with pytest.raises(InputError, match="unknown route"):
        named_route("zigzag")
    with pytest.raises(InputError, match="leaves the usable stroke"):
        Route(x0=0.0, times=(0.1,), targets=(0.199,), duration=1.0)
    path = tmp_path / "r.csv"
    path.write_text("t_s,xref_mm\n0,0\n1,10\n2,250\n")
    with pytest.raises(InputError, match=r"data row 3, column xref"):
        read_route_csv(path)


def test_route_csv_round_trip_and_step_files(tmp_path):
    route = thesis_route()
    path = tmp_path / "route.csv"
    write_route_csv(path, route)
    loaded = read_route_csv(path)
    x, v = route.sample()
    np.testing.assert_allclose(loaded.x_ref, x, atol=1e-12)
    np.testing.assert_allclose(loaded.v_ref, v, atol=1e-9)
    steps = tmp_path / "steps.csv"
    steps.write_text("t_s,xref_mm\n0,0\n0.499,0\n0.5,20\n1.0,20\n")
    loaded = read_route_csv(steps)
    assert len(loaded.x_ref) == 1001 and loaded.x_ref[-1] == pytest.approx(0.02)
    assert np.all(loaded.v_ref == 0.0)  # a step has no usable derivative


def test_metrics_on_a_hand_made_trajectory():
    n = 3000
    x_ref = np.zeros(n)
    x_ref[1000:] = 0.01  # a 10 mm step at sample 1000
    x = np.zeros(n)
    t = np.arange(n - 1000) * 1e-3
    x[1000:] = 0.01 - 0.01 * np.exp(-t / 0.1) * np.cos(2 * np.pi * 3 * t)  # damped overshoot
    x[-200:] = 0.01 - 3e-4  # settles 0.3 mm short
    u = np.zeros(n)
    [move] = move_metrics(x, x_ref, u, u)
    assert move["amplitude_m"] == pytest.approx(0.01)
    overshoot = 100 * max(0.0, np.max(x[1000:] - 0.01)) / 0.01
    assert move["overshoot_pct"] == pytest.approx(overshoot) and overshoot > 1.0
    assert move["ess_m"] == pytest.approx(3e-4)
    outside = np.nonzero(np.abs(x[1000:-200] - 0.01) > 5e-4)[0]
    assert move["settling_time_s"] == pytest.approx((outside[-1] + 1) * 1e-3)
    assert not move["hunting"] and not move["unstable"]
    summary = route_summary([move])
    assert summary["max_ess_m"] == move["ess_m"] and summary["hunting_count"] == 0


def test_hunting_and_instability_are_detected():
    n = 4000
    x_ref = np.zeros(n)
    x_ref[500:] = 0.005
    t = np.arange(n) * 1e-3
    hunting = 0.005 + 1e-4 * np.sign(np.sin(2 * np.pi * 2 * t))  # 0.2 mm stick-slip cycle
    unstable = 0.005 + 2e-3 * np.sin(2 * np.pi * 3 * t)  # 4 mm peak-to-peak oscillation
    u = np.zeros(n)
    [h] = move_metrics(hunting, x_ref, u, u)
    [w] = move_metrics(unstable, x_ref, u, u)
    assert h["hunting"] and not h["unstable"]
    assert w["unstable"] and w["tail_ptp_m"] == pytest.approx(4e-3, rel=1e-3)
    assert route_summary([h, w])["unstable"] and route_summary([h], nonfinite=True)["unstable"]

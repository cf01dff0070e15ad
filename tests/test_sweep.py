"""Sweeps: the on-device summary is the route metrics, rows do not depend on the devices or
processes, float32 tracks float64, and bad grids are refused."""

import collections
import json
import os
import signal
import socket
import subprocess
import sys
import time

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from servopneu_jax import sweep as sweep_module
from servopneu_jax.control.presets import build_controller, preset_gains
from servopneu_jax.metrics import result_metrics, window_metrics
from servopneu_jax.plant.models import FullModel
from servopneu_jax.plant.params import with_mass
from servopneu_jax.running_metrics import RunningMoveMetrics
from servopneu_jax.scenarios import ScenarioProfile, scenario_grid
from servopneu_jax.sim.closed_loop import closed_loop_summary, simulate_closed_loop
from servopneu_jax.sweep import run_sweep, scenario_lane, scenario_summary

GRID = ["--masses", "2,8", "--positions", "-0.19,0.1", "--amplitudes", "0.003,-0.04"]
SCENARIO_COLUMNS = ("mass_kg", "x0_m", "amplitude_m", "max_ess_m", "max_overshoot_pct",
                    "unstable", "hunting_count", "nonfinite_time_s")


def test_running_summary_equals_the_route_metrics_of_the_stored_trajectory(params):
    """The sweep's in-scan reduction (running_metrics) against metrics.py on the same run."""
    profile = ScenarioProfile()
    unit, rate = profile.unit()
    x0, amplitude = 0.05, -0.02
    x_ref, v_ref = jnp.asarray(x0 + amplitude * unit), jnp.asarray(amplitude * rate)
    controller = build_controller("two-valve")
    arguments = (FullModel(), with_mass(params, 3.0), controller, preset_gains("two-valve"),
                 x_ref, v_ref, jax.random.key(3))
    result = jax.jit(lambda: simulate_closed_loop(*arguments))()
    moves, summary = result_metrics(result)
    running = jax.jit(lambda: scenario_summary(*closed_loop_summary(
        *arguments[:4], x0, amplitude, unit, rate, arguments[-1], profile.windows())))()
    assert len(moves) == 2
    # round-off only: the sums add in another order, and the reference is formed at the
    # sample (x0 + A unit[k]) rather than as a stored array, which XLA may round differently.
    # An error is a difference of positions near 0.05 m, so its round-off scales with the
    # position, not with the error: 1e-14 m absolute (measured: 3.7e-16 m on one CPU, 1.4e-12
    # relative to a 0.27-mm error)
    for key in ("max_tracking_rms_m", "command_tv_V", "max_ess_m", "mean_ess_m",
                "max_overshoot_pct", "max_settling_time_s"):
        atol = 1e-14 if key.endswith("_m") else 0.0
        np.testing.assert_allclose(float(running[key]), summary[key], rtol=1e-12, atol=atol,
                                   err_msg=key)
    np.testing.assert_allclose([float(running["ess_out_m"]), float(running["ess_back_m"])],
                               [moves[0]["ess_m"], moves[1]["ess_m"]], rtol=1e-12, atol=1e-14)
    assert bool(running["unstable"]) == summary["unstable"]
    assert int(running["hunting_count"]) == summary["hunting_count"]
    assert summary["command_tv_V"] > 0 and summary["max_overshoot_pct"] > 0


@pytest.mark.parametrize("oscillation_m, offset_m, expected", [
    (0.0, 0.0, (False, False, False)), (3e-5, 0.0, (True, False, False)),
    (2e-3, 0.0, (True, True, False)), (0.0, 1e-3, (False, False, True))])
def test_running_metrics_equal_window_metrics_on_synthetic_trajectories(oscillation_m, offset_m,
                                                                        expected):
    """Every branch of the in-scan reduction against metrics.window_metrics on stored arrays:
    a lagging response plus a dwell oscillation and a constant offset; `expected` the
    (hunting, unstable, unsettled) verdicts of both moves."""
    profile = ScenarioProfile(period=1.0)
    unit, _ = profile.unit()
    x_ref = 0.01 + 0.03 * unit
    rng = np.random.default_rng(1)
    t = np.arange(len(unit)) * 1e-3
    lagged = np.convolve(x_ref, np.full(40, 1 / 40))[: len(unit)]
    x = lagged + offset_m + oscillation_m * np.sin(2 * np.pi * 7 * t) + 5e-7 * rng.standard_normal(len(t))
    u = rng.uniform(0, 10, size=(len(t), 2))
    x_prev = np.concatenate([[x[0]], x[:-1]])
    running = RunningMoveMetrics.along(jnp.asarray(x_ref), profile.windows())

    def body(acc, sample):
        k, xk, xp, xr, uk = sample
        return running.update(acc, k, xk, xp, xr, uk), None

    acc, _ = jax.lax.scan(body, running.init(),
                          (jnp.arange(len(t)), x, x_prev, jnp.asarray(x_ref), jnp.asarray(u)))
    got = running.finish(acc)
    verdicts = set()
    for i, window in enumerate(profile.windows()):
        want = window_metrics(x, x_ref, u[:, 0], u[:, 1], window, xp=np)
        for key in ("ess_m", "overshoot_pct", "settling_time_s", "hunting", "unstable"):
            np.testing.assert_array_equal(np.asarray(got[key][i]), want[key], err_msg=key)
        for key in ("tracking_rms_m", "command_tv_V"):
            np.testing.assert_allclose(float(got[key][i]), want[key], rtol=1e-12)
        verdicts.add((bool(want["hunting"]), bool(want["unstable"]),
                      bool(np.isnan(want["settling_time_s"]))))
    assert verdicts == {expected}


def test_grid_order_mirroring_and_profile():
    grid = scenario_grid([2.0, 4.0], [0.0, 0.18], [0.01, 0.03])
    assert len(grid) == 8 and list(grid.mass[:4]) == [2.0] * 4
    # 0.18 + 0.03 would leave the usable stroke (0.195 m): that move is made the other way
    assert list(grid.amplitude[:4]) == [0.01, 0.03, 0.01, -0.03]
    assert list(grid.mirrored[:4]) == [False, False, False, True]
    unit, _ = grid.profile.unit()
    assert len(unit) == 4500 and unit[0] == 0.0 and unit[1500] == 1.0 and unit[-1] == 0.0
    assert [w[0] for w in grid.profile.windows()] == [501, 2501]


def _cli(args, env_extra=None):
    # XLA's default flags (not the suite's, conftest.py) and the extra ones: these runs are
    # compared bit for bit across meshes, which holds with XLA's default CPU emitters (with the
    # suite's, one of the 8 scenarios of the 6-device run differed)
    env = dict(os.environ)
    env.pop("XLA_FLAGS", None)
    env.update(env_extra or {})
    return subprocess.Popen(
        [sys.executable, "-c", "import sys; from servopneu_jax.cli.main import main; "
                               "sys.exit(main())", "sweep", *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def _finish(process):
    out, err = process.communicate(timeout=300)
    assert process.returncode == 0, err
    return out, err


def _rows(path):
    """(the SCENARIO_COLUMNS as an array, the `# key = value` metadata) of a sweep CSV."""
    lines = path.read_text().splitlines()
    metadata = dict(line[2:].split(" = ", 1) for line in lines if line.startswith("# "))
    data = [line.split(",") for line in lines if not line.startswith("#")]
    header, values = data[0], np.array(data[1:], dtype=float).T
    return np.array([values[header.index(name)] for name in SCENARIO_COLUMNS]), metadata


def _free_port():
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory):
    """The same 8-scenario sweep on 1 device, on 2 processes through jax.distributed on
    localhost with 3 devices each (8 scenarios on 6 devices x 2 lanes: padded, the general case
    of sharding; it replaced a separate 3-device run to keep the suite within its 15 min), and
    in float32."""
    out = tmp_path_factory.mktemp("sweeps")
    single = _cli([*GRID, "--chunk", "2", "--out", str(out / "single.csv"), "--json"])
    results = {"single": _finish(single)}
    address = f"127.0.0.1:{_free_port()}"
    three = {"XLA_FLAGS": "--xla_force_host_platform_device_count=3"}
    processes = [_cli([*GRID, "--chunk", "2", "--out", str(out / "multi.csv"), "--coordinator",
                       address, "--num-processes", "2", "--process-id", str(i)], three)
                 for i in range(2)]
    results["multi"] = [_finish(p) for p in processes]
    results["float32"] = _finish(_cli([*GRID, "--dtype", "float32", "--out",
                                       str(out / "float32.csv")]))
    return out, results


def test_sweeps_of_other_gains_reuse_the_compilation_and_give_a_fresh_ones_rows(monkeypatch,
                                                                              params):
    """One compiled block program serves sweeps of the same grid with other gains and other
    noise seeds (study.py's seed table runs 35 rows on a few grids and seeds), and its rows
    are those a fresh compilation gives, and, for another seed, those of one scenario's lane
    compiled with that seed as a constant."""
    monkeypatch.setattr(sweep_module, "_compilations", collections.OrderedDict())
    grid = scenario_grid([2.0, 8.0], [0.0], [0.02], ScenarioProfile(period=1.0))
    thesis = run_sweep(grid, "two-valve", preset_gains("two-valve"), progress=False)
    tuned = run_sweep(grid, "two-valve", preset_gains("two-valve", "tuned"), progress=False)
    assert len(sweep_module._compilations) == 1 and tuned.compile_s == thesis.compile_s > 0
    sweep_module._compilations.clear()
    fresh = run_sweep(grid, "two-valve", preset_gains("two-valve", "tuned"), progress=False)
    assert len(sweep_module._compilations) == 1
    for name, column in fresh.columns.items():
        np.testing.assert_array_equal(tuned.columns[name], column, err_msg=name)
    assert not np.array_equal(thesis.columns["max_ess_m"], tuned.columns["max_ess_m"])
    seeded = run_sweep(grid, "two-valve", preset_gains("two-valve", "tuned"), seed=1,
                       progress=False)
    assert len(sweep_module._compilations) == 1  # the seed is an argument, not a constant
    assert not np.array_equal(seeded.columns["max_ess_m"], tuned.columns["max_ess_m"])
    lane = jax.jit(scenario_lane("two-valve", preset_gains("two-valve", "tuned"), params,
                                 grid.profile, seed=1))
    alone = lane(grid.mass[1], grid.x0[1], grid.amplitude[1], 1)
    assert float(alone["max_ess_m"]) == pytest.approx(seeded.columns["max_ess_m"][1], rel=1e-9)


def test_sweep_cli_writes_rows_heatmaps_and_a_summary(sweeps):
    out, results = sweeps
    printed, err = results["single"]
    summary = json.loads(printed)
    assert summary["scenarios"] == 8 and summary["devices"] == 1
    for key in ("max_ess_m", "mean_ess_m", "unstable_count", "hunting_count", "compile_s",
                "sim_seconds_per_second"):
        assert key in summary
    rows, metadata = _rows(out / "single.csv")
    assert rows.shape == (len(SCENARIO_COLUMNS), 8) and metadata["controller"] == "two-valve"
    assert summary["max_ess_m"] == pytest.approx(rows[3].max(), rel=1e-9)
    assert (out / "single_ess.png").read_bytes()[:4] == b"\x89PNG"
    progress_out, progress_err = results["multi"][0]
    assert "ETA" in progress_err and "6 device(s)" in progress_out


def test_rows_do_not_depend_on_devices_or_processes(sweeps):
    out, results = sweeps
    reference, _ = _rows(out / "single.csv")
    rows, _ = _rows(out / "multi.csv")
    np.testing.assert_array_equal(rows, reference)
    assert "2 process(es)" in results["multi"][0][0]
    assert "wrote" not in results["multi"][1][0]  # only process 0 writes and reports


def test_a_killed_sweep_resumes_from_its_checkpoint_to_the_same_rows(sweeps, tmp_path):
    """SIGKILL the sweep once its checkpoint holds a finished block; the rerun resumes from it
    (its progress starts past the first block) and writes the rows of the uninterrupted run, bit for bit;
    the checkpoint is removed once the rows are written."""
    out, _ = sweeps
    target = tmp_path / "killed.csv"
    checkpoint = tmp_path / "killed.csv.checkpoint"
    first = _cli([*GRID, "--chunk", "2", "--out", str(target)])
    deadline = time.time() + 300
    while not checkpoint.exists() and first.poll() is None and time.time() < deadline:
        time.sleep(0.01)
    first.kill()
    first.communicate(timeout=60)
    assert first.returncode == -signal.SIGKILL and checkpoint.exists() and not target.exists()
    _, err = _finish(_cli([*GRID, "--chunk", "2", "--out", str(target)]))
    assert "] 4/4 chunks" in err and "] 1/4 chunks" not in err  # block 1 was not redone
    rows, _ = _rows(target)
    np.testing.assert_array_equal(rows, _rows(out / "single.csv")[0])
    assert not checkpoint.exists()


def test_float32_sweep_tracks_float64(sweeps):
    """NUMERICS.md: float32 shifts stick-slip timing; e_ss agrees to a few tenths of a mm."""
    out, _ = sweeps
    double, _ = _rows(out / "single.csv")
    single, metadata = _rows(out / "float32.csv")
    assert metadata["dtype"] == "float32"
    np.testing.assert_array_equal(single[:3], double[:3])
    assert np.all(np.isfinite(single[3])) and np.max(np.abs(single[3] - double[3])) < 0.5e-3


@pytest.mark.parametrize("args, needle", [
    (["--masses", ""], "--masses is empty"),
    (["--masses", "2:8:0"], "the count must lie in"),
    (["--masses", "two"], "expected comma-separated numbers"),
    (["--masses", "1:8:5000", "--positions", "-0.1:0.1:5000"], "more than 10000000"),
    (["--masses", "0,4"], "masses must lie in"),
    (["--positions", "0.3"], "leaves the usable stroke"),
    (["--amplitudes", "0"], "must be nonzero"),
    (["--positions", "0.15", "--amplitudes", "0.05", "--outside", "refuse"], "outside the usable"),
    (["--amplitudes", "0.39"], "in both directions"),
    (["--dwell", "0.2"], "dwell period"),
    (["--chunk", "0"], "--chunk must lie"),
    (["--coordinator", "127.0.0.1:1"], "go together"),
    (["--seed", "99999999999999999999"], "is not an integer in 0..2147483647"),
    (["--seed", "-1"], "is not an integer in 0..2147483647"),
])
def test_bad_sweep_input_is_refused_without_output(tmp_path, run_cli, args, needle):
    out = tmp_path / "rows.csv"
    status, _, err = run_cli("sweep", *args, "--out", str(out))
    assert status == 2 and needle in err, err
    assert "Traceback" not in err and not out.exists()


def test_a_checkpoint_that_is_not_this_sweeps_is_refused_and_kept(tmp_path, run_cli):
    out = tmp_path / "rows.csv"
    checkpoint = tmp_path / "rows.csv.checkpoint"
    checkpoint.write_bytes(b"someone's notes")
    status, _, err = run_cli("sweep", *GRID, "--out", str(out))
    assert status == 2 and "cannot read the sweep checkpoint" in err, err
    assert checkpoint.read_bytes() == b"someone's notes" and not out.exists()


def test_evaluate_reports_the_issue_keys_for_a_gains_file(tmp_path, run_cli):
    from servopneu_jax.io.gains_json import write_gains_json

    gains = tmp_path / "gains.json"
    write_gains_json(gains, "two-valve", preset_gains("two-valve", "specific"))
    status, out, err = run_cli("evaluate", "--gains", str(gains), "--masses", "4",
                               "--positions", "0,0.1", "--amplitudes", "0.01", "--dwell", "0.8",
                               "--json")
    assert status == 0, err
    summary = json.loads(out)
    for key in ("max_ess_m", "max_overshoot_pct", "mean_ess_m", "unstable_count",
                "hunting_count", "scenarios"):
        assert key in summary
    assert summary["scenarios"] == 2 and summary["controller"] == "two-valve"
    assert 0 < summary["mean_ess_m"] <= summary["max_ess_m"] < 5e-3

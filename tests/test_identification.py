"""Identification: trace handling, the mechanics against SciPy, the structured least squares
against a dense solve, and end-to-end friction fits on simulated recordings."""

import contextlib
import io
import json
import pickle
import signal
import subprocess
import sys
import time

import jax.numpy as jnp
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from servopneu_jax.cli.main import main
from servopneu_jax.identify.excitation import (
    excitation_reference,
    force_driven_trace,
    record_trace,
)
from servopneu_jax.identify.friction_fit import friction_from_values
from servopneu_jax.identify.least_squares import (
    BlockArrowSystem,
    DenseSystem,
    gauss_newton_uncertainty,
    levenberg_marquardt,
)
from servopneu_jax.identify.mechanics import simulate_window
from servopneu_jax.identify.traces import (
    load_trace,
    local_quadratic_fit,
    undo_pressure_lowpass,
    validation_mask,
    window_starts,
)
from servopneu_jax.io.trace_csv import write_trace_csv
from servopneu_jax.plant.params import with_mass
from servopneu_jax.sensors.measurement import Sensors

FORCE_DRIVEN_TRUTH = {"alpha0": 12.0, "alpha1": 6.0, "v_s": 0.01, "sigma2": 40.0}


# --- traces -------------------------------------------------------------------------------

def test_trace_units_metadata_and_resampling(tmp_path):
    path = tmp_path / "trace.csv"
    t = np.array([0.0, 0.001, 0.002, 0.0031, 0.004, 0.005])  # one sample 0.1 ms late
    path.write_text("# encoder_resolution_m = 5e-6\nt_s,x_mm,pA_bar,pB_bar\n" + "".join(
        f"{ti},{1000 * ti},{3 + ti},{2}\n" for ti in t))
    trace = load_trace(path)
    assert trace.sample_time == pytest.approx(1e-3)
    np.testing.assert_allclose(np.diff(trace.t), 1e-3, rtol=1e-9)  # resampled: uniform
    np.testing.assert_allclose(trace.x, trace.t, rtol=1e-9)  # mm -> m, linear data stay exact
    np.testing.assert_allclose(trace.p_A, 1e5 * (3 + trace.t), rtol=1e-12)
    assert trace.metadata["encoder_resolution_m"] == "5e-6"


def test_undoing_the_sensor_low_pass_is_exact():
    """The DAQ filter of eq 2.125 applied by the sensor model is undone sample by sample."""
    sensors, T = Sensors(), 1e-3
    raw = 3e5 + 1e4 * np.sin(np.arange(400) * 0.05) + 300 * np.random.default_rng(0).standard_normal(400)
    filtered = [raw[0]]
    for value in raw[:-1]:
        filtered.append(float(sensors.filter_step(filtered[-1], value, T)))
    recovered = undo_pressure_lowpass(np.array(filtered), float(sensors.pressure_cutoff_hz), T)
    np.testing.assert_allclose(recovered[:-1], raw[:-1], rtol=1e-10)


def test_local_quadratic_fit_is_exact_on_a_parabola():
    t = np.arange(100) * 1e-3
    x = 0.01 + 0.2 * t - 1.5 * t**2
    smooth, v, a = local_quadratic_fit(x, 1e-3)
    inner = slice(10, -10)
    np.testing.assert_allclose(smooth[inner], x[inner], atol=1e-14)
    np.testing.assert_allclose(v[inner], (0.2 - 3.0 * t)[inner], atol=1e-10)
    np.testing.assert_allclose(a[inner], -3.0, atol=1e-7)


def test_validation_blocks_and_windows_do_not_mix():
    held_out = validation_mask(8000, 1e-3)
    assert held_out[3000:4000].all() and not held_out[:3000].any() and held_out[7000:].all()
    for mask in (held_out, ~held_out):
        starts = window_starts(mask, 10)
        assert all(mask[s:s + 11].all() for s in starts)
        assert len(starts) >= 0.95 * mask.sum() / 10 - 8  # only windows across borders lost


# --- the mechanics against a stiff reference ------------------------------------------------

def test_mechanics_converge_to_scipy_radau_through_stick_slip():
    """identify.mechanics (the plant integrator's scheme) against Radau on m a = F - F_LuGre."""
    values = {"alpha0": 20.0, "alpha1": 18.0, "v_s": 0.0077, "sigma0": 3.3e7,
              "sigma1": 4e-4, "v_c": 0.0024, "sigma2": 76.6}
    friction, m, T = friction_from_values(values, "lugre"), 4.0, 1e-3
    t = np.arange(601) * T
    force = 45.0 * np.sin(2 * np.pi * 2.0 * t)  # crosses the breakaway level both ways

    def rates(time, y):  # eqs 2.7-2.10 in numpy (a JAX call per evaluation would be slow)
        x, v, z = y
        g = values["alpha0"] + values["alpha1"] * np.exp(-(v / values["v_s"]) ** 2)
        dz = v - values["sigma0"] * abs(v) / g * z
        damping = values["sigma1"] * np.exp(-(v / values["v_c"]) ** 2)
        friction_force = values["sigma0"] * z + damping * dz + values["sigma2"] * v
        return [v, (np.interp(time, t, force) - friction_force) / m, dz]

    reference = solve_ivp(rates, (0, t[-1]), [0.0, 0.0, 0.0], method="Radau", t_eval=t,
                          rtol=1e-10, atol=[1e-12, 1e-10, 1e-14], max_step=T / 4).y[0]
    errors = []
    for substeps in (5, 10, 20):
        x = simulate_window(jnp.asarray(0.0), jnp.asarray(0.0), jnp.asarray(0.0),
                            jnp.asarray(force), friction, m, 0.0, T, substeps)
        errors.append(np.max(np.abs(np.asarray(x) - reference)))
    assert np.ptp(reference) > 0.02  # it really slides
    assert errors[1] < 5e-6  # under one encoder count at the default 10 substeps
    assert errors[0] / errors[1] > 3 and errors[1] / errors[2] > 3  # second order


# --- least squares --------------------------------------------------------------------------

def test_block_arrow_schur_solver_equals_the_dense_one():
    """Same step and same global covariance as the dense normal equations."""
    rng = np.random.default_rng(1)
    blocks, n, p, q = 7, 12, 3, 2
    J_global, J_local, r = (rng.standard_normal((blocks, n, p)), rng.standard_normal(
        (blocks, n, q)), rng.standard_normal((blocks, n)))
    dense = np.zeros((blocks * n, p + blocks * q))
    dense[:, :p] = J_global.reshape(-1, p)
    for b in range(blocks):
        dense[b * n:(b + 1) * n, p + q * b:p + q * (b + 1)] = J_local[b]
    arrow = BlockArrowSystem(J_global, J_local, r)
    flat = DenseSystem(dense, r.ravel())
    for lam in (1e-3, 1.0):
        np.testing.assert_allclose(arrow.step(lam), flat.step(lam), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(arrow.inverse_hessian(), flat.inverse_hessian()[:p, :p],
                               rtol=1e-8)


def test_levenberg_marquardt_and_stderr_on_a_linear_regression():
    """A linear model: LM finds the OLS solution and the GN stderr is the OLS one."""
    rng = np.random.default_rng(2)
    design = np.stack([np.ones(500), np.linspace(0, 1, 500)], axis=1)
    data = design @ np.array([1.0, -2.0]) + 0.1 * rng.standard_normal(500)
    solution = levenberg_marquardt(lambda th: jnp.asarray(design) @ th - jnp.asarray(data),
                                   np.zeros(2))
    ols, rss, *_ = np.linalg.lstsq(design, data, rcond=None)
    np.testing.assert_allclose(solution.theta, ols, rtol=1e-6)
    uncertainty = gauss_newton_uncertainty(solution.system)
    expected = np.sqrt(np.diag(rss[0] / 498 * np.linalg.inv(design.T @ design)))
    assert uncertainty.rho < 0.2
    np.testing.assert_allclose(uncertainty.stderr / np.sqrt(uncertainty.inflation), expected,
                               rtol=1e-8)


# --- end to end ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def force_trace(tmp_path_factory):
    """A non-pneumatic actuator: F_N column, Stribeck friction, an offset, 1 um encoder."""
    columns, metadata = force_driven_trace(FORCE_DRIVEN_TRUTH, 2.0, offset=1.5, duration=8.0,
                                           seed=3, model="stribeck")
    path = tmp_path_factory.mktemp("identify") / "force.csv"
    write_trace_csv(path, columns, metadata)
    return path


def test_force_driven_fit_recovers_mass_offset_and_friction(force_trace, tmp_path, run_cli):
    out, report = tmp_path / "fit.json", tmp_path / "report"
    status, stdout, stderr = run_cli(
        "identify", "friction", "--trace", str(force_trace), "--fit-mass", "--fit-offset",
        "--model", "stribeck", "--out", str(out), "--report", str(report), "--json")
    assert status == 0, stderr
    document = json.loads(stdout[stdout.index("{"):])
    assert document == json.loads(out.read_text())
    assert set(document["params"]) == {"alpha0", "alpha1", "v_s", "sigma2", "mass", "offset"}
    truth = dict(FORCE_DRIVEN_TRUTH, mass=2.0, offset=1.5)
    for name, tolerance in (("alpha0", 0.02), ("sigma2", 0.02), ("mass", 0.02),
                            ("alpha1", 0.1), ("v_s", 0.1), ("offset", 0.05)):
        assert document["params"][name] == pytest.approx(truth[name], rel=tolerance), name
        assert document["identifiable"][name] is True
    assert document["fit"]["validation_nrmse"] < 0.05
    assert (report / "report.md").read_text().count("| yes |") == 6
    assert (report / "residuals.png").stat().st_size > 10_000


@pytest.fixture(scope="module")
def rig_trace(tmp_path_factory, params):
    """6 s of the thesis rig in closed loop, realistic sensors (5 um, noisy filtered pressures)."""
    x_ref, v_ref = excitation_reference(6.0, seed=1)
    columns, metadata, _ = record_trace(with_mass(params, 4.0), x_ref, v_ref, seed=0)
    path = tmp_path_factory.mktemp("identify") / "rig.csv"
    write_trace_csv(path, columns, metadata)
    return path


RIG_FIT = ("identify", "friction", "--mass", "4")


@pytest.fixture(scope="module")
def rig_fit(rig_trace, tmp_path_factory):
    """`identify friction` on the rig trace, uninterrupted, with its report: (exit status,
    stderr, the result JSON's path, the report's folder). The resume test compares with it."""
    folder = tmp_path_factory.mktemp("rig_fit")
    out, report = folder / "fit.json", folder / "report"
    stderr = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(stderr):
        status = main([*RIG_FIT, "--trace", str(rig_trace), "--out", str(out),
                       "--report", str(report)])
    return status, stderr.getvalue(), out, report


def test_rig_fit_identifies_the_sliding_friction_and_flags_sigma0(rig_fit):
    status, stderr, out, report = rig_fit
    assert status == 0, stderr
    document = json.loads(out.read_text())
    assert "held-parameter check" in (report / "report.md").read_text()
    assert document["params"]["alpha0"] == pytest.approx(19.985, rel=0.02)
    assert document["params"]["sigma2"] == pytest.approx(76.63, rel=0.02)
    assert document["identifiable"]["sigma0"] is False
    assert "below the encoder resolution" in document["reasons"]["sigma0"]
    assert document["stderr"]["sigma0"] is None and "sigma0" in document["held"]
    assert document["fixed"] == {"mass": 4.0}


@pytest.mark.parametrize("content, args, needle", [
    ("t_s,x_m\n0,0\n0.001,0\n0.002,0\n", ("--mass", "4"), "driving force is unknown"),
    ("t_s,x_m,F_N\n0,0,1\n0.001,abc,1\n", ("--mass", "4"), "line 3, column 2"),
    ("t_s,x_m,Q_N\n0,0,1\n", ("--mass", "4"), "unknown column 'Q_N'"),
    ("t_s,x_m,F_N\n0,0,1\n0.001,0,1\n0.002,0,1\n", ("--mass", "-1"), "--mass must be"),
    ("t_s,x_m,F_N\n" + "".join(f"{k / 1000},0,1\n" for k in range(3000)), ("--mass", "4"),
     "slides"),
    ("t_s,x_m,pA_Pa,pB_Pa\n" + "".join(f"{k / 1000},{0.2 if k > 20 else 0},3e5,3e5\n"
                                       for k in range(100)), ("--mass", "4"), "end stop"),
])
def test_bad_identification_input_is_refused_without_output(tmp_path, run_cli, content, args,
                                                            needle):
    trace, out = tmp_path / "bad.csv", tmp_path / "fit.json"
    trace.write_text(content)
    status, _, stderr = run_cli("identify", "friction", "--trace", str(trace), *args,
                                "--out", str(out))
    assert status == 2 and needle in stderr, stderr
    assert "Traceback" not in stderr and not out.exists()


def test_unknown_initial_guess_key_is_refused(force_trace, tmp_path, run_cli):
    guess = tmp_path / "guess.json"
    guess.write_text(json.dumps({"alpha0": 10.0, "stiction": 3.0}))
    status, _, stderr = run_cli("identify", "friction", "--trace", str(force_trace),
                                "--fit-mass", "--initial", str(guess),
                                "--out", str(tmp_path / "fit.json"))
    assert status == 2 and "unknown parameter(s) stiction" in stderr


# --- valve ------------------------------------------------------------------------------------

def test_a_killed_fit_resumes_from_its_checkpoint_to_the_same_result(rig_trace, rig_fit,
                                                                     tmp_path, run_cli):
    """SIGKILL `identify friction` in its second solve; the rerun replays the first solve from
    the checkpoint, continues the second from its saved step, and writes what an
    uninterrupted fit writes (every number: `rig_fit`'s; its report changes no number); the
    checkpoint is then removed."""
    status, stderr, whole, _ = rig_fit
    assert status == 0, stderr
    resumed = tmp_path / "resumed.json"
    argv = [*RIG_FIT, "--trace", str(rig_trace)]
    checkpoint = tmp_path / "resumed.json.checkpoint"
    process = subprocess.Popen([sys.executable, "-m", "servopneu_jax.cli.main", *argv, "--out",
                                str(resumed)], stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline:
        assert process.poll() is None, "the fit ended before it could be interrupted"
        if checkpoint.exists():
            with open(checkpoint, "rb") as stream:
                states = pickle.load(stream)["states"]
            if len(states) >= 2 and states[-1]["steps"] >= 2 and not states[-1]["done"]:
                break
        time.sleep(0.1)
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert not resumed.exists()
    status, printed, err = run_cli(*argv, "--out", str(resumed))
    assert status == 0, err
    assert "resuming from" in printed and "2 solve(s) saved" in printed
    a, b = json.loads(whole.read_text()), json.loads(resumed.read_text())
    for key in ("params", "stderr", "identifiable", "reasons", "correlation", "fit"):
        assert a[key] == b[key], key
    assert not checkpoint.exists()


def test_another_fits_checkpoint_is_refused_and_kept(force_trace, tmp_path, run_cli):
    out = tmp_path / "fit.json"
    checkpoint = tmp_path / "fit.json.checkpoint"
    checkpoint.write_bytes(pickle.dumps({"digest": "0123456789abcdef", "states": []}))
    status, _, err = run_cli("identify", "friction", "--trace", str(force_trace), "--fit-mass",
                             "--out", str(out))
    assert status == 2 and "belongs to another identification" in err, err
    assert checkpoint.exists() and not out.exists()


def test_valve_trace_fit_recovers_the_metering_edges_and_gains(rig_trace, tmp_path, run_cli,
                                                                params):
    """From a guess 20 % (0.2 V) off, on the rig trace (the full energy model made it)."""
    from servopneu_jax.identify.valve_fit import valve_values

    truth = valve_values(params.valve)
    names = ("u1_edge", "C1_gain", "u2_edge", "C2_gain")
    guess = tmp_path / "guess.json"
    guess.write_text(json.dumps({"u1_edge": truth["u1_edge"] + 0.2, "C1_gain": 1.2 * truth[
        "C1_gain"], "u2_edge": truth["u2_edge"] - 0.2, "C2_gain": 0.8 * truth["C2_gain"]}))
    out = tmp_path / "valve.json"
    status, _, stderr = run_cli("identify", "valve", "--trace", str(rig_trace), "--fit",
                                ",".join(names), "--initial", str(guess), "--out", str(out),
                                "--report", str(tmp_path / "report"))
    assert status == 0, stderr
    document = json.loads(out.read_text())
    for name in names:
        assert document["params"][name] == pytest.approx(truth[name], rel=0.02), name
        assert document["identifiable"][name] is True
    assert set(document["fixed"]) == set(truth) - set(names)
    assert document["fit"]["validation_rms_Pa"] < 400  # the raw sensor noise is 286 Pa
    assert (tmp_path / "report" / "characteristic.png").exists()


def test_valve_tables_through_the_same_api_reproduce_the_shipped_calibration(tmp_path, run_cli,
                                                                             params):
    from pathlib import Path

    from servopneu_jax.identify.valve_fit import valve_values

    tables = Path(__file__).resolve().parents[1] / "identification" / "valve"
    out = tmp_path / "tables.json"
    status, _, stderr = run_cli("identify", "valve", "--tables", str(tables), "--out", str(out))
    assert status == 0, stderr
    document = json.loads(out.read_text())
    shipped = valve_values(params.valve)
    for name in ("u2_edge", "C2_gain", "C2_max", "u1_edge", "C1_gain"):
        assert document["params"][name] == pytest.approx(shipped[name], rel=1e-4), name
    # the thesis's tables pin the exhaust side only: the supply restriction trades off
    assert document["identifiable"]["u2_edge"] and not document["identifiable"]["C1_gain"]


@pytest.mark.parametrize("args, needle", [
    (("--fit", "C1_gain,C9_gain"), "unknown valve parameter(s) C9_gain"),
    (("--tables", "/nonexistent/folder"), "missing config.toml"),
])
def test_bad_valve_input_is_refused(tmp_path, run_cli, rig_trace, args, needle):
    source = () if "--tables" in args else ("--trace", str(rig_trace))
    out = tmp_path / "valve.json"
    status, _, stderr = run_cli("identify", "valve", *source, *args, "--out", str(out))
    assert status == 2 and needle in stderr, stderr
    assert not out.exists()


def test_valve_trace_needs_the_commands(force_trace, tmp_path, run_cli):
    status, _, stderr = run_cli("identify", "valve", "--trace", str(force_trace),
                                "--out", str(tmp_path / "v.json"))
    assert status == 2 and "missing column(s) for uA, uB" in stderr


def test_a_non_finite_step_is_rejected_and_the_fit_goes_on():
    """r(theta) = theta^3 - 1, NaN beyond theta = 2. From 0.1 the Gauss-Newton step (about
    +33) lands in the NaN region: rejected, the damping grows, and the fit still reaches 1."""
    def residual(theta):
        return jnp.where(theta > 2.0, jnp.nan, theta**3 - 1.0)

    result = levenberg_marquardt(residual, np.array([0.1]), max_steps=100, damping=1e-9)
    assert result.converged and result.theta[0] == pytest.approx(1.0, abs=1e-6)
    assert len(result.history) - 1 < result.steps  # some steps were rejected
    assert np.all(np.isfinite(result.history))

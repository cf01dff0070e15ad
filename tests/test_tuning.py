"""Gain tuning: the gradient aggregation, resume after an interruption, and bad configs."""

import json
import pathlib

import jax.numpy as jnp
import numpy as np
import pytest

from servopneu_jax.control.presets import gains_to_dict, preset_gains
from servopneu_jax.io.gains_json import read_gains_json, write_gains_json
from servopneu_jax.tune.config import ObjectiveSection, read_config
from servopneu_jax.tune.loop import sample_batch, tune
from servopneu_jax.tune.objective import gains_from_theta, make_batch_gradient, soft_max

TINY = """
[tune]
steps = 2
batch = 2
validate_every = 2
checkpoint_every = 1
[scenarios]
dwell = 0.8
[objective]
[validation]
masses = "4"
positions = "0"
amplitudes = "0.01"
shapes = ["scurve"]
"""


def test_every_committed_gains_file_loads_with_its_controller():
    """Each gains file of the studies under tuning/ (a "controller" and a "gains" object; the
    evaluation files name their gains in words) holds exactly its controller's gains: a gain
    added to a controller must be added to the files too (36 files)."""
    tuning = pathlib.Path(__file__).resolve().parents[1] / "tuning"
    loaded = 0
    for path in sorted(tuning.rglob("*.json")):
        document = json.loads(path.read_text())
        if isinstance(document, dict) and isinstance(document.get("gains"), dict):
            kind, gains, _ = read_gains_json(path)
            assert kind == document["controller"], path
            loaded += 1
    assert loaded >= 36


@pytest.mark.parametrize("shipped, study", [
    ("two_valve_tuned.json", "universal/baseline.json"),
    ("scheduled_payload.json", "scheduled/search_payload.json"),
    ("volume_scaled_tuned.json", "volume_scaled/refined_wide.json"),
])
def test_a_shipped_preset_is_its_study_s_gains(shipped, study):
    """The presets copied into servopneu_jax/data/gains/ hold the gains their study wrote
    (a rerun study whose copy was not refreshed fails here)."""
    root = pathlib.Path(__file__).resolve().parents[1]
    copy = json.loads((root / "servopneu_jax" / "data" / "gains" / shipped).read_text())
    original = json.loads((root / "tuning" / study).read_text())
    assert copy["controller"] == original["controller"]
    assert copy["gains"] == original["gains"]


def test_soft_max_bounds_the_exact_max():
    values = jnp.array([0.1, 0.5, 0.2])
    for temperature in (1.0, 0.01):
        relaxed = float(soft_max(values, temperature))
        assert 0.5 <= relaxed <= 0.5 + temperature * np.log(3) + 1e-12
    assert float(soft_max(values, 1e-4)) == pytest.approx(0.5, abs=1e-3)


def test_aggregation_drops_non_finite_lanes_and_clips_outliers():
    """Lane i's loss is (i + 1) * sum(theta) (lane 1 returns NaN); lane 3's gradient is 100x."""

    def lane_loss(theta, mass, x0, amplitude, is_step, index, temperature):
        scale = jnp.where(index == 3, 100.0, index + 1.0)
        loss = scale * jnp.sum(theta) + mass
        return jnp.where(index == 1, jnp.nan, loss), {"ess": loss}

    objective = ObjectiveSection(scenario_temperature=1.0, mean_weight=1.0,  # plain mean
                                log_losses=False)
    batch = make_batch_gradient(lane_loss, objective, lane_clip=3.0)
    ones = jnp.ones(4)
    value, gradient, diagnostics = batch(jnp.zeros(2), ones, ones, ones, ones,
                                         jnp.arange(4), 1.0)
    assert list(np.asarray(diagnostics["finite"])) == [True, False, True, True]
    assert int(diagnostics["clipped"]) == 1
    # lanes 0, 2, 3 with gradient norms sqrt(2) (1, 3, 100); median 3 sqrt(2): lane 3 clipped to
    # 9 sqrt(2), i.e. per component 9; mean over the three finite lanes: (1 + 3 + 9) / 3
    np.testing.assert_allclose(np.asarray(gradient), [13.0 / 3.0] * 2, rtol=1e-12)
    assert float(value) == pytest.approx(1.0)


def test_log_parameterisation_keeps_signs():
    start = preset_gains("two-valve")
    gains = gains_from_theta(jnp.array([0.5, -0.5]), ("K_vel", "K_P"), start)
    assert float(gains.K_vel) == pytest.approx(-40.0 * np.exp(0.5))
    assert float(gains.K_P) == pytest.approx(2e-5 * np.exp(-0.5))
    assert float(gains.K_d) == float(start.K_d)


def test_batches_are_reproducible_and_inside_the_stroke(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(TINY.replace("batch = 2", "batch = 500"))
    config = read_config(path)
    first, again = sample_batch(config, 7), sample_batch(config, 7)
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a, b)
    mass, x0, amplitude, is_step, index = first
    assert np.all(np.abs(x0 + amplitude) <= 0.195) and np.all((mass >= 2) & (mass <= 8))
    assert 0.1 < is_step.mean() < 0.4 and list(index[:2]) == [3500, 3501]


def test_an_interrupted_tuning_resumes_to_the_same_result(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    config = read_config(path)
    whole = tune(config, tmp_path / "whole.json", progress=False)
    assert tune(config, tmp_path / "resumed.json", progress=False, stop_after=1) is None
    assert (tmp_path / "resumed.json.checkpoint").exists()
    assert not (tmp_path / "resumed.json").exists()
    resumed = tune(config, tmp_path / "resumed.json", progress=False)
    assert resumed["gains"] == whole["gains"]
    assert [h["objective"] for h in resumed["tuning"]["history"]] == \
        [h["objective"] for h in whole["tuning"]["history"]]
    written = json.loads((tmp_path / "whole.json").read_text())
    assert written["controller"] == "two-valve" and written["tuning"]["seed"] == 0
    assert written["gains"]["freeze"] == gains_to_dict(preset_gains("two-valve"))["freeze"]
    assert written["tuning"]["steps_done"] == 2 and len(written["tuning"]["history"]) == 2
    assert "scurve" in written["tuning"]["validation"]


@pytest.mark.parametrize("edit, needle", [
    (lambda t: t.replace("[objective]\n", ""), "missing section [objective]"),
    (lambda t: t.replace("steps = 2", "steps = 2\nstep = 3"), "unknown key(s) in [tune]: step"),
    (lambda t: t + "[extra]\n", "unknown section(s) extra"),
    (lambda t: t.replace("steps = 2", "steps = 0"), "steps = 0 must lie in"),
    (lambda t: t.replace("batch = 2", "batch = 'two'"), "has the wrong type"),
    (lambda t: t.replace("dwell = 0.8", "dwell = 0.8\nmasses = [8.0, 2.0]"), "low <= high"),
    (lambda t: t.replace("[tune]\n", "[tune]\ntuned = ['K_i']\n"), "unknown gains"),
    (lambda t: t.replace("[tune]\n", "[tune]\nstart_gains = 'GAINS'\n"), "holds classical gains"),
    (lambda t: "steps = [", "not valid TOML"),
    (lambda t: t.replace("[tune]\n", "[tune]\nmethod = 'cmaes'\n"), "method = 'cmaes' must be"),
    (lambda t: t.replace("[tune]\n", "[tune]\nexplore = 4\n"), "explore is the random search's"),
    (lambda t: t.replace("[tune]\n", "[tune]\nmethod = 'random-search'\nexplore = -1\n"),
     "explore = -1 must lie in 0..100000"),
    (lambda t: t.replace("[tune]\n", "[tune]\nmethod = 'random-search'\nexplore_spread = 0\n"),
     "explore_spread must be > 0"),
    (lambda t: t + "[plant]\nsamples = 0\n", "[plant] samples must lie in"),
    (lambda t: t.replace("[tune]\n", "[tune]\ncontroller = 'classical'\nvolume_scaling = true\n"),
     "volume_scaling applies to the two-valve"),
    (lambda t: t + "[plant]\nunidentified_range = 0.5\n", "unidentified_range must be > 1"),
    (lambda t: t.replace("[validation]\n", "[validation]\nseed = -3\n"),
     "[validation] seed = -3 must be an integer in 0..2147483647"),
])
def test_bad_tuning_config_is_refused(tmp_path, run_cli, edit, needle):
    gains = tmp_path / "classical.json"
    write_gains_json(gains, "classical", preset_gains("classical"))
    config = tmp_path / "bad.toml"
    config.write_text(edit(TINY).replace("GAINS", str(gains)))
    out = tmp_path / "gains.json"
    status, _, err = run_cli("tune", "--config", str(config), "--out", str(out))
    assert status == 2 and needle in err, err
    assert "Traceback" not in err and not out.exists()


def test_tuned_lane_gradient_is_finite_through_the_closed_loop(tmp_path, params):
    """The tuning's batch gradient on real lanes (two 20 mm S-curves at 4 kg from
    mid-stroke): every tuned gain gets a finite gradient (the freeze zone is held). The
    config is the tuning tests', so this is the function they run (kept by `batch_gradient`)."""
    from servopneu_jax.tune.config import tuned_names
    from servopneu_jax.tune.loop import batch_gradient, start_gains

    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    config = read_config(path)
    names = tuned_names(config)
    assert "freeze" not in names and len(names) == 9
    batch = batch_gradient(config, params, start_gains(config), names)
    # numpy columns, as `sample_batch` gives them (jnp.full would be weakly typed: another
    # program)
    scenarios = [jnp.asarray(column) for column in (np.full(2, 4.0), np.zeros(2),
                                                    np.full(2, 0.02), np.zeros(2, bool),
                                                    np.arange(2))]
    value, grad, diagnostics = batch(jnp.zeros(len(names)), *scenarios, 5e-5)
    assert np.all(np.asarray(diagnostics["finite"])) and np.isfinite(float(value))
    assert np.all(np.isfinite(np.asarray(grad)))
    # every gain moves this loss but Ta_P, the anti-windup constant: it acts only while a
    # valve saturates, which a 20 mm move does not
    moving = {name for name, g in zip(names, np.asarray(grad)) if g != 0.0}
    assert moving == set(names) - {"Ta_P"}
    assert set(diagnostics["terms"]) == {"ess", "overshoot", "oscillation", "tracking",
                                         "activity", "saturation"}


def test_a_non_finite_step_is_rejected_and_the_tuning_goes_on(tmp_path, monkeypatch):
    """Fault injection: step 0's scenarios get a NaN amplitude, so every lane's loss is NaN
    and the batch objective is not finite (no finite lane is left to aggregate). The step is
    rejected (gains and optimiser state kept), counted, and the run finishes its 2 steps with
    finite gains and a valid JSON file. (The fault enters through the scenarios, so the
    compiled batch gradient is the resume test's.)"""
    from servopneu_jax.tune import loop

    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    config = read_config(path)
    real = loop.sample_batch

    def faulty(config, step):
        mass, x0, amplitude, is_step, index = real(config, step)
        return mass, x0, np.where(step == 0, np.nan, amplitude), is_step, index

    monkeypatch.setattr(loop, "sample_batch", faulty)
    document = tune(config, tmp_path / "gains.json", progress=False)
    history = document["tuning"]["history"]
    assert document["tuning"]["rejected_steps"] == 1 and document["tuning"]["steps_done"] == 2
    assert [bool(h.get("rejected")) for h in history] == [True, False]
    assert [h["finite_lanes"] for h in history] == [0, 2]
    assert all(np.isfinite(v) for v in document["gains"].values())
    text = (tmp_path / "gains.json").read_text()
    assert "NaN" not in text and json.loads(text)["tuning"]["history"][0]["objective"] is None

"""From an identification result to gains (issue 10): the fitted plant, the plants drawn from
the fit's uncertainty, robust sweeps and tunings over them, and the CLI round trip."""

import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from servopneu_jax.identify.fitted_plant import fitted_plant, read_fit, sample_plants
from servopneu_jax.io.errors import InputError
from servopneu_jax.io.params_toml import write_params_toml
from servopneu_jax.plant.params import thesis_params, values_from_params
from servopneu_jax.plant.samples import PlantSamples
from servopneu_jax.scenarios import ScenarioProfile, scenario_grid
from servopneu_jax.sweep import run_sweep
from servopneu_jax.tune.config import read_config
from servopneu_jax.tune.loop import tune

#: a friction fit as `identify friction` writes it: three identified parameters (alpha0 and
#: alpha1 correlated), sigma0 held (not identified), the mass fixed
FIT = {
    "model": "lugre",
    "params": {"alpha0": 25.0, "alpha1": 12.0, "v_s": 0.01, "sigma0": 3.28625e7,
               "sigma1": 4.1547e-4, "v_c": 0.0024, "sigma2": 90.0},
    "stderr": {"alpha0": 1.0, "alpha1": 1.2, "v_s": 5e-4, "sigma0": None, "sigma1": None,
               "v_c": None, "sigma2": 0.9},
    "identifiable": {"alpha0": True, "alpha1": True, "v_s": True, "sigma0": False,
                     "sigma1": False, "v_c": False, "sigma2": True},
    "held": ["sigma0", "sigma1", "v_c"], "fixed": {"mass": 4.0},
    "correlation": {"names": ["alpha0", "alpha1", "v_s", "sigma2"],
                    "matrix": [[1.0, -0.8, 0.0, 0.0], [-0.8, 1.0, 0.0, 0.0],
                               [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]},
}


def _write_fit(tmp_path, document=FIT, name="fit.json"):
    path = tmp_path / name
    path.write_text(json.dumps(document))
    return path


def test_the_fitted_plant_takes_every_fitted_value_and_nothing_else(tmp_path):
    documents = [read_fit(_write_fit(tmp_path))]
    values = values_from_params(fitted_plant(documents, thesis_params()))
    for name, value in FIT["params"].items():
        assert values[name] == pytest.approx(value, rel=1e-12)
    thesis = values_from_params(thesis_params())
    assert values["m"] == thesis["m"] and values["C1_leak"] == thesis["C1_leak"]


def test_plants_drawn_from_the_fit_follow_its_errors_and_span_the_unidentified(tmp_path):
    documents = [read_fit(_write_fit(tmp_path))]
    plants, table = sample_plants(documents, thesis_params(), count=400, seed=3,
                                  unidentified_range=3.0)
    assert isinstance(plants, PlantSamples) and plants.count == 400 and len(table) == 400
    assert table[0] == {name: pytest.approx(v) for name, v in FIT["params"].items()}
    drawn = {name: np.array([row[name] for row in table[1:]]) for name in FIT["params"]}
    for name in ("alpha0", "alpha1", "v_s", "sigma2"):  # log-normal, sd = stderr / value
        log_sd = np.std(np.log(drawn[name]))
        assert log_sd == pytest.approx(FIT["stderr"][name] / FIT["params"][name], rel=0.15)
    r = np.corrcoef(np.log(drawn["alpha0"]), np.log(drawn["alpha1"]))[0, 1]
    assert r == pytest.approx(-0.8, abs=0.08)
    for name in ("sigma0", "sigma1", "v_c"):  # log-uniform over value/3 .. 3 value
        ratio = np.log(drawn[name] / FIT["params"][name]) / np.log(3.0)
        assert ratio.min() >= -1.0 and ratio.max() <= 1.0
        assert ratio.min() < -0.9 and ratio.max() > 0.9 and abs(ratio.mean()) < 0.15
    stacked_alpha0 = np.asarray(plants.stacked.friction.alpha0)
    np.testing.assert_allclose(stacked_alpha0, [row["alpha0"] for row in table])
    assert float(plants.pick(401).friction.alpha0) == pytest.approx(table[1]["alpha0"])


def test_the_held_parameter_check_widens_the_identified_spread(tmp_path):
    """A fit whose alpha0 moved 5 % when a held parameter was halved or doubled: its draws
    spread by the standard error and that shift in quadrature (log-sd 0.064, not 0.04)."""
    document = dict(FIT, details={"passes": [{"role": "held-parameter check", "shifts": {
        "alpha0": {"max_relative_shift": 0.05, "when": "sigma0 is x0.5"}}}]})
    _, table = sample_plants([read_fit(_write_fit(tmp_path, document))], thesis_params(),
                             count=400, seed=4)
    log_sd = np.std(np.log([row["alpha0"] for row in table[1:]]))
    assert log_sd == pytest.approx(np.hypot(1.0 / 25.0, 0.05), rel=0.15)


@pytest.mark.parametrize("text, needle", [
    ("not json", "not JSON"),
    (json.dumps({"fit": {}}), "not an identification result"),
    (json.dumps({"params": {"mass": 4.0}}), "no plant parameters"),
    (json.dumps({"params": {"alpha0": 10.0, "beta": 1.0}, "model": "lugre"}), "unknown"),
    (json.dumps({"params": {"alpha0": -1.0}, "model": "lugre"}), "must be >= 0"),
    (json.dumps({"params": {"alpha0": 10.0}, "model": "dahl"}), "friction model"),
    (json.dumps({"params": {"alpha0": 10.0}, "model": "lugre",
                 "correlation": {"names": ["alpha0"], "matrix": [[1.0, 0.2]]}}), "square"),
    (json.dumps({"params": {"alpha0": 10.0}, "model": "lugre", "stderr": [1.0]}),
     "'stderr' must be an object"),
])
def test_a_file_that_is_not_a_usable_fit_is_refused(tmp_path, text, needle):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(InputError, match=needle):
        read_fit(path)


def test_a_sweep_over_plant_samples_runs_scenario_g_on_plant_g_mod_count():
    """Two plants, the second with 10x the Coulomb and Stribeck friction: the same scenario
    twice, so any difference between the rows is the plant's."""
    heavy = thesis_params(alpha0=200.0, alpha1=185.0)
    plants = PlantSamples(stacked=_stack([thesis_params(), heavy]), count=2)
    grid = scenario_grid([4.0], [0.0, 0.0], [0.02], ScenarioProfile(period=0.8))
    rows = run_sweep(grid, params=plants, progress=False).columns
    assert rows["max_ess_m"][0] < 1e-3 < rows["max_ess_m"][1]


def _stack(plants):
    return jax.tree_util.tree_map(lambda *leaves: jnp.stack(leaves), *plants)


SEARCH = """
[tune]
method = "random-search"
steps = 3
batch = 2
population = 2
validate_every = 2
[scenarios]
dwell = 0.8
[objective]
[validation]
masses = "4"
positions = "0"
amplitudes = "0.01"
shapes = ["scurve"]
[plant]
samples = 3
"""


def test_tune_and_evaluate_from_a_fit_on_the_command_line(tmp_path, run_cli):
    """`tune --plant` (random search over 3 plants from the fit), then `evaluate --params` on
    a 'true' plant file and `evaluate --plant` on the fitted one."""
    fit = _write_fit(tmp_path)
    config = tmp_path / "search.toml"
    config.write_text(SEARCH)
    out = tmp_path / "gains.json"
    status, printed, err = run_cli("tune", "--config", str(config), "--plant", str(fit),
                                   "--out", str(out))
    assert status == 0, err
    assert "tuning over 3 plant(s)" in printed and "random-search" in printed
    document = json.loads(out.read_text())
    plant = document["tuning"]["plant"]
    assert plant["fits"] == [str(fit)] and len(plant["plants"]) == 3
    assert plant["plants"][0]["alpha0"] == 25.0 and plant["plants"][1]["alpha0"] != 25.0
    assert document["tuning"]["method"] == "random-search"
    assert document["tuning"]["steps_done"] == 3 and "scurve" in document["tuning"]["validation"]

    true_plant = tmp_path / "true.toml"
    write_params_toml(true_plant, values_from_params(thesis_params(alpha0=24.0)))
    grid = ["--masses", "4", "--positions", "0", "--amplitudes", "0.01", "--dwell", "0.8",
            "--json"]
    for plant_option, plant, fits in ((["--params", str(true_plant)], str(true_plant), []),
                                      (["--plant", str(fit)], "thesis", [str(fit)])):
        status, printed, err = run_cli("evaluate", "--gains", str(out), *grid, *plant_option)
        assert status == 0, err
        summary = json.loads(printed)
        assert summary["scenarios"] == 1 and summary["plant"] == plant
        assert summary["fits"] == fits and summary["volume_scaling"] is False
    status, _, err = run_cli("evaluate", "--gains", str(out), *grid, "--plant-samples", "2")
    assert status == 2 and "--plant-samples needs --plant" in err


def test_an_interrupted_random_search_resumes_to_the_same_result(tmp_path):
    path = tmp_path / "search.toml"
    path.write_text(SEARCH.replace("[plant]\nsamples = 3\n", ""))
    config = read_config(path)
    whole = tune(config, tmp_path / "whole.json", progress=False)
    assert tune(config, tmp_path / "resumed.json", progress=False, stop_after=2) is None
    assert (tmp_path / "resumed.json.checkpoint").exists()
    resumed = tune(config, tmp_path / "resumed.json", progress=False)
    assert resumed["gains"] == whole["gains"]
    assert [h["objective"] for h in resumed["tuning"]["history"]] == \
        [h["objective"] for h in whole["tuning"]["history"]]
    assert resumed["tuning"]["validation"] == whole["tuning"]["validation"]


def test_the_exploration_phase_keeps_the_best_validated_candidate_and_resumes(tmp_path):
    """`[tune] explore = 3`: three candidates scored on the validation grid before the
    generations; the gains returned are the best validated of the start, the explored and the
    validated generations, and a run interrupted inside the phase resumes to the same result."""
    path = tmp_path / "search.toml"
    path.write_text(SEARCH.replace("[plant]\nsamples = 3\n", "").replace(
        "[tune]\n", "[tune]\nexplore = 3\nexplore_spread = 1.0\n"))
    config = read_config(path)
    whole = tune(config, tmp_path / "whole.json", progress=False)["tuning"]
    explored = whole["explored"]["scores"]
    assert len(explored) == 3 and len(set(explored)) == 3  # three distinct candidates
    assert [list(c) for c in whole["explored"]["summaries"]] == [["scurve"]] * 3
    validated = [h["validation_score"] for h in whole["history"] if "validation_score" in h]
    assert whole["best_score"] == min([whole["start_score"], *explored, *validated])
    assert whole["explore_simulations"] == 3  # a validation grid of one scenario
    assert tune(config, tmp_path / "resumed.json", progress=False, stop_after=2) is None
    resumed = tune(config, tmp_path / "resumed.json", progress=False)["tuning"]
    assert resumed["explored"]["scores"] == explored
    assert json.loads((tmp_path / "resumed.json").read_text())["gains"] == \
        json.loads((tmp_path / "whole.json").read_text())["gains"]


def test_a_tuning_on_the_volume_scaled_loop_records_it_and_the_gains_file_carries_it(tmp_path):
    """`[tune] volume_scaling = true` for the fine controller: the gains file says so under
    "settings", and the commands that read the file build the controller with it."""
    from servopneu_jax.cli.closed_loop_commands import choose_controller, two_valve_settings
    from servopneu_jax.control.presets import build_controller

    path = tmp_path / "search.toml"
    path.write_text(SEARCH.replace("[plant]\nsamples = 3\n", "").replace(
        "[tune]\n", "[tune]\ncontroller = 'fine'\nvolume_scaling = true\n").replace(
        "steps = 3", "steps = 1"))
    out = tmp_path / "fine.json"
    tune(read_config(path), out, progress=False)
    assert json.loads(out.read_text())["settings"] == {"volume_scaling": True}
    kind, _, _, recorded = choose_controller(None, None, str(out))
    assert kind == "fine" and recorded == {"volume_scaling": True}
    settings = two_valve_settings(kind, 2, recorded["volume_scaling"])
    assert build_controller(kind, **settings).two_valve.volume_scaling
    document = json.loads(out.read_text())
    for bad in ({"volume_scaling": 1}, {"gain_scaling": True}, ["volume_scaling"]):
        (tmp_path / "bad.json").write_text(json.dumps(dict(document, settings=bad)))
        with pytest.raises(InputError, match='"settings" must be an object'):
            choose_controller(None, None, str(tmp_path / "bad.json"))

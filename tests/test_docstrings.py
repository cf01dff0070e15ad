"""Every public module, function, class and method of servopneu_jax has a docstring, the
front-door functions' docstrings have examples, and every example in the package runs and
prints what it says."""

import doctest
import importlib
import inspect
import pkgutil

import pytest

import servopneu_jax

#: The functions a new user meets first (README, notebooks): each docstring has an example.
FRONT_DOOR = ("plant.params.thesis_params", "plant.params.with_mass",
              "plant.equilibrium.rest_state", "plant.equilibrium.linearise",
              "sim.open_loop.simulate_open_loop", "sim.closed_loop.simulate_closed_loop",
              "control.presets.preset_gains", "control.presets.build_controller",
              "scenarios.scenario_grid", "identify.fitted_plant.sample_plants",
              "metrics.find_moves", "scenarios.parse_values", "plant.geometry.chamber_volumes",
              "routes.route_from_targets", "control.presets.gain_names",
              "plant.params.values_from_params")


def _public_names_without_docstring():
    missing = []
    for info in pkgutil.walk_packages(servopneu_jax.__path__, "servopneu_jax."):
        module = importlib.import_module(info.name)
        if not (module.__doc__ or "").strip():
            missing.append(f"{info.name} (module)")
        for name, obj in vars(module).items():
            if name.startswith("_") or not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            if getattr(obj, "__module__", None) != module.__name__:
                continue  # imported, documented where it is defined
            if not (obj.__doc__ or "").strip():
                missing.append(f"{info.name}.{name}")
            if inspect.isclass(obj):
                missing += [f"{info.name}.{name}.{attr}" for attr, member in vars(obj).items()
                            if not attr.startswith("_") and inspect.isfunction(member)
                            and not (member.__doc__ or "").strip()]
    return missing


def test_every_public_name_has_a_docstring():
    assert _public_names_without_docstring() == []


def test_the_check_sees_a_missing_docstring(monkeypatch):
    from servopneu_jax.control import presets

    monkeypatch.setattr(presets.check_kind, "__doc__", None)
    assert "servopneu_jax.control.presets.check_kind" in _public_names_without_docstring()


def _modules_with_examples():
    names = []
    for info in pkgutil.walk_packages(servopneu_jax.__path__, "servopneu_jax."):
        module = importlib.import_module(info.name)
        if any(test.examples for test in doctest.DocTestFinder().find(module)):
            names.append(info.name)
    return names


@pytest.mark.parametrize("module_name", _modules_with_examples())
def test_every_docstring_example_runs(module_name):
    """Every example in the package's docstrings (not only the front door's) runs as printed."""
    module = importlib.import_module(module_name)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for test in doctest.DocTestFinder().find(module):
        runner.run(test)
    assert runner.summarize(verbose=False).failed == 0


@pytest.mark.parametrize("name", FRONT_DOOR)
def test_front_door_functions_have_examples(name):
    module_name, function_name = name.rsplit(".", 1)
    module = importlib.import_module(f"servopneu_jax.{module_name}")
    tests = doctest.DocTestFinder().find(getattr(module, function_name), globs=vars(module))
    assert sum(len(t.examples) for t in tests) > 0, f"{name} has no example"

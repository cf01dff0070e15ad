"""Every public module, function, class and method of servopneu_jax has a docstring; every
public name has an example (but the listed long runs and the command dispatchers, each with
what runs it instead); the front-door functions' examples are checked by name; and every
example in the package, and in the study scripts beside it, runs and prints what it says."""

import doctest
import importlib
import importlib.util
import inspect
import pathlib
import pkgutil

import pytest

import servopneu_jax
from doctest_modules import failed_examples, modules_with_examples

#: The functions a new user meets first (README, notebooks): each docstring has an example.
FRONT_DOOR = ("plant.params.thesis_params", "plant.params.with_mass",
              "plant.equilibrium.rest_state", "plant.equilibrium.linearise",
              "sim.open_loop.simulate_open_loop", "sim.closed_loop.simulate_closed_loop",
              "control.presets.preset_gains", "control.presets.build_controller",
              "scenarios.scenario_grid", "identify.fitted_plant.sample_plants",
              "metrics.find_moves", "scenarios.parse_values", "plant.geometry.chamber_volumes",
              "routes.route_from_targets", "control.presets.gain_names",
              "plant.params.values_from_params")


#: Public names whose docstring has no example, and why: each would add a long run to the suite
#: (a tuning, an identification, the chapter-4 reproduction, a benchmark, the demo's 24.5-s
#: route and figure), or is a one-line dispatch to the function named; what is named runs
#: them. The commands are also documented by `servopneu COMMAND --help` and the README.
EXAMPLE_EXEMPT = {
    "bench.throughput": "a compiled sweep benchmark (`servopneu bench`, tests/test_bench.py)",
    "bench.scipy_closed_loop": "SciPy Radau per sample (`servopneu bench --conventional`)",
    "bench.conventional_throughput": "SciPy Radau per sample (`servopneu bench --conventional`)",
    "bench.gradient_cost": "a compiled gradient benchmark (`servopneu bench`, tests/test_bench.py)",
    "tune.loop.tune": "a tuning run (tests/test_tuning.py, tuning/*/)",
    "tune.random_search.random_search": "a tuning run (tests/test_tuning.py, tuning/universal/)",
    "identify.valve_fit.fit_valve_trace": "a valve identification (tests/test_identification.py)",
    "identify.valve_fit.fit_valve_tables": "a valve calibration (tests/test_identification.py)",
    "identify.valve_calibration.calibration_report": "every calibration target solved "
                                                     "(identification/valve/fit_valve.py)",
    "identify.valve_calibration.fit_valve_characteristic": "a valve calibration "
                                                           "(identification/valve/fit_valve.py)",
    "identify.reports.write_valve_report": "needs a valve fit (tests/test_identification.py)",
    "reproduce.reproduce_chapter4": "the chapter-4 reproduction (tests/test_cli_closed_loop.py)",
    "reproduce.noise_draws": "the chapter-4 reproduction (tests/test_cli_closed_loop.py)",
    "reproduce.diagnosis_studies": "the chapter-4 reproduction (tests/test_cli_closed_loop.py)",
    "report.write_figures": "needs the chapter-4 runs (tests/test_cli_closed_loop.py)",
    "report.write_reproduction": "needs the chapter-4 runs (tests/test_cli_closed_loop.py)",
    "report.diagnosis_section": "needs the chapter-4 runs (tests/test_cli_closed_loop.py)",
    "cli.closed_loop_commands.run_demo": "the README's quick start: the 24.5-s thesis route "
                                         "(tests/test_cli.py)",
    "cli.closed_loop_commands.run_reproduce": "the chapter-4 reproduction "
                                              "(tests/test_cli_closed_loop.py)",
    "cli.identify_command.run_identify_friction": "a friction identification "
                                                  "(tests/test_identification.py)",
    "cli.identify_command.run_identify_valve": "a valve identification "
                                               "(tests/test_identification.py)",
    "cli.tune_command.run_tune_command": "a tuning run (tests/test_tuning.py)",
    "cli.bench_command.run_bench_command": "a benchmark (tests/test_bench.py)",
    **{f"cli.commands.run_{name}": f"dispatches to {target} (see there)" for name, target in (
        ("demo", "closed_loop_commands.run_demo"),
        ("reproduce", "closed_loop_commands.run_reproduce"),
        ("sweep", "sweep_commands.run_sweep_command"),
        ("evaluate", "sweep_commands.run_evaluate_command"),
        ("tune", "tune_command.run_tune_command"), ("bench", "bench_command.run_bench_command"),
        ("identify", "identify_command.run_identify_command"))},
    "cli.identify_command.run_identify_command": "dispatches to run_identify_friction or "
                                                 "run_identify_valve (see there)",
}


def _package_modules():
    """Every module of the package, imported."""
    return [importlib.import_module(info.name)
            for info in pkgutil.walk_packages(servopneu_jax.__path__, "servopneu_jax.")]


def _public_objects():
    """(dotted name without the package prefix, object, its module) of every public module
    function, class and class method defined in the package (imported names are documented
    where they are defined)."""
    found = []
    for module in _package_modules():
        for name, obj in vars(module).items():
            if name.startswith("_") or not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            if getattr(obj, "__module__", None) != module.__name__:
                continue
            short = f"{module.__name__.removeprefix('servopneu_jax.')}.{name}"
            found.append((short, obj, module))
            if inspect.isclass(obj):
                found += [(f"{short}.{attr}", member, module) for attr, member in vars(obj).items()
                          if not attr.startswith("_") and inspect.isfunction(member)]
    return found


def _has_example(short, obj, module):
    tests = doctest.DocTestFinder(recurse=False).find(obj, name=short, globs=vars(module))
    return any(test.examples for test in tests)


def _public_names_without_example():
    return [short for short, obj, module in _public_objects()
            if short not in EXAMPLE_EXEMPT and not _has_example(short, obj, module)]


def test_every_public_name_has_an_example():
    assert _public_names_without_example() == []


def test_the_example_check_sees_a_missing_example(monkeypatch):
    from servopneu_jax.control import classical

    monkeypatch.setattr(classical.dead_zone, "__doc__", "Zero inside [-width, width].")
    assert "control.classical.dead_zone" in _public_names_without_example()


def test_every_exempt_name_exists_and_lacks_an_example():
    """An exemption lapses when its name goes or gains an example: the list cannot rot."""
    names = {short: (obj, module) for short, obj, module in _public_objects()}
    for short in EXAMPLE_EXEMPT:
        assert short in names, short
        assert not _has_example(short, *names[short]), f"{short} has an example now"


def _public_names_without_docstring():
    missing = [f"{module.__name__} (module)" for module in _package_modules()
               if not (module.__doc__ or "").strip()]
    return missing + [f"servopneu_jax.{short}" for short, obj, _ in _public_objects()
                      if not (obj.__doc__ or "").strip()]


def test_every_public_name_has_a_docstring():
    assert _public_names_without_docstring() == []


def test_the_check_sees_a_missing_docstring(monkeypatch):
    from servopneu_jax.control import presets

    monkeypatch.setattr(presets.check_kind, "__doc__", None)
    assert "servopneu_jax.control.presets.check_kind" in _public_names_without_docstring()


@pytest.mark.parametrize("module_name", modules_with_examples(workflows=False))
def test_every_docstring_example_runs(module_name):
    """Every example in the library's docstrings (not only the front door's) runs as printed
    (the workflow modules': tests/test_docstring_examples_workflows.py)."""
    assert failed_examples(module_name) == 0


@pytest.mark.parametrize("name", FRONT_DOOR)
def test_front_door_functions_have_examples(name):
    module_name, function_name = name.rsplit(".", 1)
    module = importlib.import_module(f"servopneu_jax.{module_name}")
    tests = doctest.DocTestFinder().find(getattr(module, function_name), globs=vars(module))
    assert sum(len(t.examples) for t in tests) > 0, f"{name} has no example"


#: the folders of the scripts beside the package (studies, identification, benchmarks)
SCRIPT_FOLDERS = ("tuning", "identification", "benchmarks")


def _scripts_with_examples():
    root = pathlib.Path(__file__).resolve().parent.parent
    return sorted(path for folder in SCRIPT_FOLDERS for path in (root / folder).rglob("*.py")
                  if ">>>" in path.read_text())


def test_the_scripts_examples_are_found():
    assert any(path.name == "frontier.py" for path in _scripts_with_examples())


@pytest.mark.parametrize("path", _scripts_with_examples(), ids=lambda path: path.name)
def test_a_script_s_examples_run_and_print_what_they_say(path, monkeypatch):
    """A study script's docstring examples (imported as a module from its folder, so that it
    finds its siblings; its main() does not run)."""
    monkeypatch.syspath_prepend(str(path.parent))
    spec = importlib.util.spec_from_file_location(f"script_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for test in doctest.DocTestFinder().find(module):
        runner.run(test)
    assert runner.summarize(verbose=False).failed == 0

"""The package's modules with docstring examples, and running a module's examples: shared by
the two files that run them (tests/test_docstrings.py, the library; tests/test_docstring_
examples_workflows.py, the workflows), split so that the two xdist workers share the work."""

import doctest
import importlib
import pkgutil

import servopneu_jax

#: the workflow modules: sweeps, tuning, identification, reproduction, figures, the CLI
WORKFLOW_PREFIXES = tuple(f"servopneu_jax.{name}" for name in (
    "sweep", "tune", "identify", "reproduce", "report", "bench", "plot", "cli"))


def modules_with_examples(workflows):
    """Names of the modules with at least one docstring example: the workflow modules
    (`workflows` True) or the others."""
    names = []
    for info in pkgutil.walk_packages(servopneu_jax.__path__, "servopneu_jax."):
        if info.name.startswith(WORKFLOW_PREFIXES) != workflows:
            continue
        module = importlib.import_module(info.name)
        if any(test.examples for test in doctest.DocTestFinder().find(module)):
            names.append(info.name)
    return names


def failed_examples(module_name):
    """How many of the module's docstring examples do not print what they say."""
    module = importlib.import_module(module_name)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for test in doctest.DocTestFinder().find(module):
        runner.run(test)
    return runner.summarize(verbose=False).failed

"""Every docstring example of the workflow modules (sweeps, tuning, identification,
reproduction, figures, the CLI) runs and prints what it says; the library's are run by
tests/test_docstrings.py."""

import pytest

from doctest_modules import failed_examples, modules_with_examples


@pytest.mark.parametrize("module_name", modules_with_examples(workflows=True))
def test_every_workflow_docstring_example_runs(module_name):
    assert failed_examples(module_name) == 0

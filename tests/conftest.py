"""Shared fixtures: float64, the thesis plant, and compiled simulators reused across tests."""

import os
import pathlib

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import servopneu_jax  # noqa: F401  (x64)
from servopneu_jax.cli.main import main
from servopneu_jax.plant.models import FullModel, ReducedModel
from servopneu_jax.plant.params import thesis_params
from servopneu_jax.sim.open_loop import simulate_open_loop

# XLA's CPU emitters, for the suite only: it compiles hundreds of programs and runs most of
# them briefly, and the legacy loop emitters (--xla_cpu_use_fusion_emitters=false) compile
# faster than the default fusion emitters (measured on jax 0.10.2, cold cache: a closed-loop
# program 3.0 -> 1.8 s, a sweep block 8.3 -> 5.2 s, the chapter-4 reproduction 91 -> 65 s).
# Results agree with the default to rounding, not bit for bit (stick-slip can carry a
# rounding difference further: every test's tolerance holds under both). Set only on the jax
# version it was measured on (an unknown flag is a fatal error), before the backend starts (no
# import above starts it); the processes the tests start inherit it, but for the sweep CLI runs
# of tests/test_sweep.py, compared bit for bit across meshes: that holds with the default
# emitters, not with these (one of 8 scenarios differed on 6 devices).
# SERVOPNEU_TEST_XLA_DEFAULT=1 keeps XLA's defaults everywhere.
SUITE_XLA_FLAG = "--xla_cpu_use_fusion_emitters=false"
if jax.__version__.startswith("0.10.") and not os.environ.get("SERVOPNEU_TEST_XLA_DEFAULT"):
    os.environ["XLA_FLAGS"] = " ".join(
        filter(None, [os.environ.get("XLA_FLAGS", ""), SUITE_XLA_FLAG]))

# JAX's persistent compilation cache, shared by the xdist workers and by the processes the tests
# start (the environment variables: killed CLI runs, notebook kernels): a computation compiled
# twice (the same HLO: a resumed tuning, the same sweep from two tests) is compiled once. It
# changes no result (the same executable is loaded), it only saves time (the suite: 13 min ->
# 9 min from an empty cache). Every compilation is kept, not only those over JAX's default
# 1 s: the eager operations of the docstring examples and of `linearise` are hundreds of
# short compilations that each worker made again (tests/test_docstrings.py run a second time
# on a kept cache: 68 s with the 1-s threshold, 32 s with none). SERVOPNEU_TEST_JAX_CACHE
# moves the cache, "off" disables it.
_CACHE = os.environ.get("SERVOPNEU_TEST_JAX_CACHE",
                        str(pathlib.Path(__file__).resolve().parents[1] / ".jax_cache"))
if _CACHE != "off":
    os.environ["JAX_COMPILATION_CACHE_DIR"] = _CACHE
    os.environ["JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS"] = "0"
    jax.config.update("jax_compilation_cache_dir", _CACHE)
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)


@pytest.fixture(scope="session")
def params():
    return thesis_params()


@pytest.fixture
def run_cli(capsys):
    """Run `servopneu` in-process; the runner returns (exit status, stdout, stderr)."""

    def run(*argv):
        status = main(list(argv))
        captured = capsys.readouterr()
        return status, captured.out, captured.err

    return run


@pytest.fixture(scope="session")
def simulate_full():
    """jit-compiled open-loop simulation with the full model (shared compile cache)."""
    return jax.jit(lambda p, s, uA, uB: simulate_open_loop(FullModel(), p, s, uA, uB))


@pytest.fixture(scope="session")
def simulate_reduced():
    return jax.jit(lambda p, s, uA, uB: simulate_open_loop(ReducedModel(), p, s, uA, uB))


def stick_slip_and_stop_commands(n=2000):
    """2 s of commands: slow ramp (stick-slip creep), a fast move into the upper stop, a return."""
    t = np.arange(n) * 1e-3
    u_A = np.where(t < 0.6, 4.40 + 0.25 * t, np.where(t < 1.2, 5.6, 4.2))
    u_B = np.where(t < 0.6, 4.45 - 0.25 * t, np.where(t < 1.2, 3.4, 4.9))
    return jnp.asarray(u_A), jnp.asarray(u_B)

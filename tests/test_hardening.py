"""Hardening (issue 9): generated bad input, concurrent writers, determinism of the outputs.

Property-based (hypothesis): every invalid parameter file, command-line number, command file,
route file and recorded trace gets exit status 2, a short message without a traceback, and
leaves nothing behind in the output folder.
"""

import math
import pathlib
import subprocess
import sys
import tempfile

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from servopneu_jax.cli.main import main
from servopneu_jax.plant.params import PARAMETER_SPECS

PROPERTY = settings(max_examples=25, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])
RIG_TRACE = pathlib.Path(__file__).resolve().parents[1] / "identification/friction/rig_4kg.csv"


def _run(capsys, *argv):
    status = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def _refused(status, err):
    """Exit 2 and one short message line, no traceback."""
    lines = [line for line in err.splitlines() if line.strip()]
    return status == 2 and "Traceback" not in err and len(lines) == 1 and len(lines[0]) < 400


def _invalid_value(check):
    bad_numbers = {"positive": st.floats(max_value=0.0) | st.just(math.nan),
                   "nonnegative": st.floats(max_value=-1e-12) | st.just(math.inf),
                   "fraction": st.floats(min_value=1.0) | st.floats(max_value=0.0),
                   "voltage": st.floats(min_value=10.001, max_value=1e6) | st.just(-math.inf)}
    numbers = bad_numbers.get(check, st.just(math.nan))
    toml_number = numbers.map(lambda v: "nan" if math.isnan(v) else
                              ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v)))
    return toml_number | st.sampled_from(['"text"', "[1.0, 2.0]", "true", "{ a = 1 }"])


@PROPERTY
@given(spec=st.sampled_from(PARAMETER_SPECS), data=st.data())
def test_any_invalid_parameter_value_is_refused_by_name(capsys, spec, data):
    value = data.draw(_invalid_value(spec.check))
    with tempfile.TemporaryDirectory() as folder:
        path = pathlib.Path(folder) / "bad.toml"
        path.write_text(f"{spec.key} = {value}\n")
        status, _, err = _run(capsys, "equilibrium", "--uA", "4.4", "--uB", "4.4",
                              "--params", path)
    assert _refused(status, err) and spec.key in err, (spec.key, value, err)


@PROPERTY
@given(u_A=st.floats(allow_nan=True, allow_infinity=True),
       mass=st.floats(allow_nan=True, allow_infinity=True))
def test_command_line_numbers_outside_their_range_are_refused(capsys, u_A, mass):
    valid = math.isfinite(u_A) and 0.0 <= u_A <= 10.0 and math.isfinite(mass) and mass > 0.0
    if valid:
        return  # the valid corner is the rest of the suite's business
    status, _, err = _run(capsys, "equilibrium", "--uA", repr(u_A), "--uB", "4.4",
                          "--mass", repr(mass), "--json")
    assert _refused(status, err), err


BAD_CELLS = st.sampled_from(["nan", "inf", "-inf", "abc", "", "1e999", "12", "-0.5", "4,4"])


@PROPERTY
@given(rows=st.integers(min_value=1, max_value=6), data=st.data())
def test_corrupt_command_files_are_refused_and_nothing_is_written(capsys, rows, data):
    lines = [f"{0.05 * k:g},4.4,4.428" for k in range(rows)]
    row, column = data.draw(st.integers(0, rows - 1)), data.draw(st.integers(1, 2))
    cells = lines[row].split(",")
    cells[column] = data.draw(BAD_CELLS)
    lines[row] = ",".join(cells)
    with tempfile.TemporaryDirectory() as folder:
        folder = pathlib.Path(folder)
        commands = folder / "cmd.csv"
        commands.write_text("t_s,uA_V,uB_V\n" + "\n".join(lines) + "\n")
        status, _, err = _run(capsys, "simulate", "--inputs", commands, "--duration", "0.1",
                              "--out", folder / "trace.csv")
        assert _refused(status, err), (lines, err)
        assert sorted(p.name for p in folder.iterdir()) == ["cmd.csv"]


ROUTE_FAULTS = st.sampled_from(["nan", "outside", "backwards", "late start", "text", "one row"])


@PROPERTY
@given(fault=ROUTE_FAULTS)
def test_corrupt_route_files_are_refused_and_nothing_is_written(capsys, fault):
    rows = [(0.0, 0.0), (0.5, 0.01), (1.0, 0.02)]
    if fault == "nan":
        rows[1] = (0.5, math.nan)
    elif fault == "outside":
        rows[2] = (1.0, 0.3)
    elif fault == "backwards":
        rows[2] = (0.4, 0.02)
    elif fault == "late start":
        rows = [(0.1, 0.0)] + rows[1:]
    elif fault == "one row":
        rows = rows[:1]
    text = "t_s,xref_m\n" + "".join(f"{t!r},{x!r}\n" for t, x in rows)
    if fault == "text":
        text = text.replace("0.01", "ten mm")
    with tempfile.TemporaryDirectory() as folder:
        folder = pathlib.Path(folder)
        route = folder / "route.csv"
        route.write_text(text)
        status, _, err = _run(capsys, "simulate", "--route", route, "--out", folder / "out.csv")
        assert _refused(status, err), (fault, err)
        assert sorted(p.name for p in folder.iterdir()) == ["route.csv"]


TRACE_FAULTS = st.sampled_from(["nan", "duplicate time", "time backwards", "no pressures",
                                "one pressure", "text", "gap", "empty"])


@PROPERTY
@given(fault=TRACE_FAULTS, where=st.integers(min_value=5, max_value=1500))
def test_corrupt_traces_are_refused_by_identify(capsys, fault, where):
    lines = [line for line in RIG_TRACE.read_text().splitlines()[:2000]
             if not line.startswith("#")]
    header, data = lines[0], lines[1:]
    if fault == "nan":
        cells = data[where].split(",")
        cells[1] = "nan"
        data[where] = ",".join(cells)
    elif fault == "duplicate time":
        data[where] = data[where - 1]
    elif fault == "time backwards":
        data[where], data[where - 1] = data[where - 1], data[where]
    elif fault == "no pressures":
        header = "t_s,x_m,a_Pa,b_Pa,uA_V,uB_V"
    elif fault == "one pressure":
        header = "t_s,x_m,pA_Pa,q_Pa,uA_V,uB_V"
    elif fault == "text":
        data[where] = data[where].replace(",", ",x", 1)
    elif fault == "gap":
        data = data[:where] + data[where + 200:]
    elif fault == "empty":
        header, data = "", []
    with tempfile.TemporaryDirectory() as folder:
        folder = pathlib.Path(folder)
        trace = folder / "trace.csv"
        trace.write_text("\n".join([header] + data) + "\n")
        status, _, err = _run(capsys, "identify", "friction", "--trace", trace, "--mass", "4",
                              "--out", folder / "fit.json")
        assert _refused(status, err), (fault, err)
        assert sorted(p.name for p in folder.iterdir()) == ["trace.csv"]


def _cli(*argv, cwd):
    return subprocess.Popen([sys.executable, "-m", "servopneu_jax.cli.main", *map(str, argv)],
                            cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_two_runs_writing_the_same_file_leave_one_whole_file(tmp_path):
    """Two concurrent `simulate` runs (different commands) onto one output: both succeed, the
    file is exactly one run's complete output, no temporary file is left."""
    for name, u_A in (("a.csv", 5.0), ("b.csv", 3.8)):
        (tmp_path / name).write_text(f"t_s,uA_V,uB_V\n0,{u_A},4.428\n")
    out = tmp_path / "same.csv"
    runs = [_cli("simulate", "--inputs", tmp_path / name, "--duration", "0.5", "--model",
                 "reduced", "--out", out, cwd=tmp_path) for name in ("a.csv", "b.csv")]
    for run in runs:
        _, err = run.communicate(timeout=300)
        assert run.returncode == 0, err
    text = out.read_text()
    rows = [line for line in text.splitlines() if not line.startswith("#")]
    assert len(rows) == 1 + 501 and all(len(r.split(",")) == 10 for r in rows)
    alone = tmp_path / "alone.csv"
    winner = "a.csv" if ",5.0," in rows[1] or rows[1].endswith(",5,4.428") else "b.csv"
    assert main(["simulate", "--inputs", str(tmp_path / winner), "--duration", "0.5",
                 "--model", "reduced", "--out", str(alone)]) == 0
    assert alone.read_text() == text  # bit for bit one of the two runs
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "alone.csv", "b.csv",
                                                            "same.csv"]


def test_same_inputs_and_seed_give_the_same_files_bit_for_bit(tmp_path, capsys):
    """The closed loop with sensor noise, in two processes; another seed, in this one."""
    argv = ["simulate", "--route", "random", "--seed", "5", "--mass", "3", "--duration", "1.5"]
    runs = [_cli(*argv, "--out", tmp_path / f"run{i}.csv", cwd=tmp_path) for i in range(2)]
    for run in runs:
        _, err = run.communicate(timeout=300)
        assert run.returncode == 0, err
    first = (tmp_path / "run0.csv").read_bytes()
    assert first == (tmp_path / "run1.csv").read_bytes()
    other = argv[:]
    other[other.index("5")] = "6"
    assert main(other + ["--out", str(tmp_path / "other.csv")]) == 0
    assert (tmp_path / "other.csv").read_bytes() != first  # the seed does reach the noise
    capsys.readouterr()


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    from servopneu_jax.io.atomic import atomic_write_text

    path = tmp_path / "out.txt"
    atomic_write_text(path, "old\n")
    with pytest.raises(TypeError):
        atomic_write_text(path, 12345)  # the write fails after the temporary was opened
    assert path.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]

"""`servopneu simulate --route` and `servopneu reproduce`: outputs, contracts, bad input."""

import json

import pytest

from servopneu_jax.cli.main import main
from servopneu_jax.control.presets import PRESETS, gains_to_dict, preset_gains
from servopneu_jax.io.gains_json import write_gains_json
from servopneu_jax.io.trace_csv import read_trace_csv
from servopneu_jax.reproduce import BEYOND_THESIS_PRESETS, CONTROLLER_KEYS, beyond_thesis_kinds

TESTS = ("step_4kg", "scurve_2kg", "scurve_4kg", "scurve_6kg", "scurve_8kg", "sweep_4kg",
         "sweep_4kg_specific")


def test_closed_loop_simulate_writes_the_trace(tmp_path, run_cli):
    out = tmp_path / "trace.csv"
    gains = tmp_path / "gains.json"
    write_gains_json(gains, "two-valve", preset_gains("two-valve", "specific"), {"source": "test"})
    status, text, err = run_cli("simulate", "--route", "thesis", "--gains", str(gains),
                                "--duration", "1.2", "--mass", "2", "--out", str(out))
    assert status == 0, err
    columns, metadata = read_trace_csv(
        out, required=("t", "x", "xref", "uA", "uB", "xmeas", "pAmeas", "vhat", "direction"),
        optional=("vref", "v", "pA", "pB", "TA", "TB", "z", "pBmeas", "ahat"))
    assert len(columns["t"]) == 1200 and metadata["controller"] == "two-valve"
    assert abs(columns["x"][-1] - 0.05) < 1e-3  # the first 50 mm move is done by 1.2 s
    assert "1 moves: max e_ss" in text
    assert all(0.0 <= u <= 10.0 for u in columns["uA"] + columns["uB"])


@pytest.mark.parametrize("args, needle", [
    (["--route", "zigzag"], "unknown route"),
    (["--route", "thesis", "--controller", "classical", "--preset", "specific"], "no preset 'specific'"),
    (["--route", "thesis", "--controller", "classical", "--strategy", "1"],
     "scheduled, fine, volume-scaled controllers only"),
    (["--route", "thesis", "--controller", "decoupled", "--volume-scaling"],
     "--volume-scaling apply to the two-valve"),
    (["--route", "thesis", "--controller", "classical", "--gains", "GAINS_TWO_VALVE"], "not for --controller classical"),
    (["--route", "thesis", "--gains", "GAINS_MISSING"], "missing K_ep"),
    (["--route", "thesis", "--gains", "GAINS_EXTRA"], "unknown K_i"),
    (["--route", "thesis", "--gains", "GAINS_BROKEN"], "not valid JSON"),
    (["--route", "ROUTE_OUTSIDE"], "leaves the usable stroke"),
    (["--inputs", "x.csv", "--controller", "classical"], "need a closed loop"),
])
def test_bad_closed_loop_input_is_refused_without_output(tmp_path, run_cli, args, needle):
    files = {
        "GAINS_TWO_VALVE": ("two-valve", gains_to_dict(preset_gains("two-valve"))),
        "GAINS_MISSING": ("two-valve", {k: v for k, v in gains_to_dict(preset_gains("two-valve")).items() if k != "K_ep"}),
        "GAINS_EXTRA": ("two-valve", {**gains_to_dict(preset_gains("two-valve")), "K_i": 1.0}),
    }
    argv = []
    for arg in args:
        if arg in files:
            kind, gains = files[arg]
            path = tmp_path / f"{arg}.json"
            path.write_text(json.dumps({"controller": kind, "gains": gains}))
            arg = str(path)
        elif arg == "GAINS_BROKEN":
            path = tmp_path / "broken.json"
            path.write_text('{"controller": "two-valve", "gains": {')
            arg = str(path)
        elif arg == "ROUTE_OUTSIDE":
            path = tmp_path / "route.csv"
            path.write_text("t_s,xref_m\n0,0\n1,0.1\n2,0.21\n")
            arg = str(path)
        argv.append(arg)
    out = tmp_path / "trace.csv"
    status, _, err = run_cli("simulate", *argv, "--out", str(out))
    assert status == 2 and needle in err, err
    assert "Traceback" not in err and not out.exists()


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    import contextlib
    import io

    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        # one column beyond the thesis: the others run the same loop (each kind's preset is
        # checked below; every kind has its own closed-loop test)
        status = main(["reproduce", "--out", str(out), "--json", "--draws", "2",
                       "--beyond", "fine"])
    return status, json.loads(buffer.getvalue()), out


def test_every_column_beyond_the_thesis_has_its_preset():
    for kind, preset in BEYOND_THESIS_PRESETS.items():
        assert preset in PRESETS[kind], kind
    assert beyond_thesis_kinds("all") == tuple(BEYOND_THESIS_PRESETS)
    assert set(CONTROLLER_KEYS) == {"classical", "two-valve", *BEYOND_THESIS_PRESETS}


@pytest.mark.parametrize("beyond", ["lqr", "fine,fine", ""])
def test_reproduce_refuses_unknown_columns_before_running(tmp_path, run_cli, beyond):
    out = tmp_path / "report"
    status, _, err = run_cli("reproduce", "--out", str(out), "--beyond", beyond)
    assert status == 2 and "--beyond takes" in err, err
    assert "Traceback" not in err and not out.exists()


def test_reproduce_writes_report_metrics_and_figures(reproduction):
    status, printed, out = reproduction
    assert status == 0
    assert tuple(printed) == TESTS
    for test in TESTS:
        assert set(printed[test]) == {"classical", "two_valve", "fine"}
        for summary in printed[test].values():
            assert {"max_ess_m", "max_overshoot_pct", "avg_overshoot_pct", "unstable"} <= set(summary)
            assert isinstance(summary["unstable"], bool)
    assert json.loads((out / "metrics.json").read_text()) == printed
    report = (out / "report.md").read_text()
    assert "| scurve_8kg | two-valve | 1.7 /" in report and "## Diagnosis" in report
    assert "## The two-valve controller under further noise draws" in report
    for name in ("step_4kg.png", "sweep_4kg.png", "mass_robustness_two_valve.png",
                 "two_valve_switch_4kg.png"):
        assert (out / name).read_bytes()[:4] == b"\x89PNG"


def test_reproduction_numbers_with_the_thesis_gains(reproduction):
    """Measured (seed 0): the two-valve controller stable at 2-8 kg on S-curves with e_ss
    below 0.6 mm under each noise draw (0.24-0.48 mm over seeds 0-2); the classical PI-D at least five times worse
    and unstable at 6-8 kg."""
    _, metrics, _ = reproduction
    for mass in (2, 4, 6, 8):
        two_valve = metrics[f"scurve_{mass}kg"]["two_valve"]
        classical = metrics[f"scurve_{mass}kg"]["classical"]
        assert not two_valve["unstable"] and two_valve["hunting_count"] == 0
        assert max(two_valve["max_ess_m_draws"]) < 0.6e-3
        assert len(set(two_valve["max_ess_m_draws"])) == 2  # another draw, another run
        assert classical["max_ess_m"] > 5 * two_valve["max_ess_m"]
    assert metrics["scurve_6kg"]["classical"]["unstable"] and metrics["scurve_8kg"]["classical"]["unstable"]
    assert metrics["step_4kg"]["two_valve"]["max_ess_m"] < 0.6e-3

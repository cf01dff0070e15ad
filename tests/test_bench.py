"""`servopneu bench`: its JSON contract and its bad input (timings are measured, never asserted)."""

import json

import pytest


def test_bench_json_has_the_contract_keys_and_the_baseline(run_cli):
    status, out, err = run_cli("bench", "--batch", "2", "--duration", "2", "--repeats", "1",
                               "--conventional", "0.02", "--json")
    assert status == 0, err
    report = json.loads(out)
    for key in ("sim_seconds_per_second", "compile_s", "batch", "dtype"):
        assert key in report
    assert report["batch"] == 2 and report["dtype"] == "float64"
    assert report["sim_seconds_per_second"] > 0 and report["compile_s"] > 0
    baseline = report["conventional"]
    # the SciPy loop runs the same equations: 20 ms at rest agree to far below one count
    assert baseline["max_position_difference_m"] < 1e-6
    assert report["speedup_vs_conventional"] == pytest.approx(
        report["sim_seconds_per_second"] / baseline["sim_seconds_per_second"])


@pytest.mark.parametrize("args, needle", [
    (["--batch", "0"], "--batch must lie"),
    (["--duration", "1"], "--duration must lie"),
    (["--repeats", "0"], "--repeats must lie"),
    (["--conventional", "-1"], "--conventional must lie"),
    (["--gradient-batch", "0"], "--gradient-batch must lie"),
])
def test_bad_bench_input_is_refused(run_cli, args, needle):
    status, _, err = run_cli("bench", *args)
    assert status == 2 and needle in err and "Traceback" not in err

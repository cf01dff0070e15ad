"""The `servopneu` command line: outputs, contracts, and bad input (message, exit 2, no file)."""

import json
import tomllib

import pytest

from servopneu_jax.plant.params import PARAMETER_SPECS


def test_params_writes_every_key_once_and_reads_back_a_subset(tmp_path, run_cli):
    out = tmp_path / "plant.toml"
    status, _, _ = run_cli("params", "--out", str(out))
    assert status == 0
    text = out.read_text()
    document = tomllib.loads(text)
    keys = [k for table in document.values() for k in table]
    assert sorted(k for k in keys if k != "friction_model") == sorted(s.key for s in PARAMETER_SPECS)
    assert len(keys) == len(set(keys))
    assert "# [m^2] Table 2.2" in text
    subset = tmp_path / "subset.toml"
    subset.write_text("[friction]\nalpha0 = 25.0\n")
    status, out_json, _ = run_cli("equilibrium", "--uA", "4.4", "--uB", "4.428",
                                  "--params", str(subset), "--json")
    assert status == 0


def test_equilibrium_and_linearise_json_keys(run_cli):
    status, out, _ = run_cli("equilibrium", "--uA", "4.4", "--uB", "4.428", "--json")
    payload = json.loads(out)
    assert status == 0 and {"pA_Pa", "pB_Pa", "TA_K", "TB_K", "x_m"} <= set(payload)
    assert abs(payload["pA_Pa"] / 2.8e5 - 1) < 0.02 and abs(payload["pB_Pa"] / 3.0e5 - 1) < 0.02
    status, out, _ = run_cli("linearise", "--json")
    payload = json.loads(out)
    assert status == 0
    assert {"A", "B", "G_uA", "G_uB", "G_pA", "G_pB", "tau_A_s", "tau_B_s"} <= set(payload)
    assert len(payload["A"]) == 4 and len(payload["B"][0]) == 2


def test_linearise_writes_bode_plots(tmp_path, run_cli):
    bode = tmp_path / "bode.png"
    status, out, _ = run_cli("linearise", "--x", "0.1", "--bode", str(bode), "--json")
    assert status == 0 and json.loads(out)["bode_png"] == str(bode)
    assert bode.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_valve_csv(tmp_path, run_cli):
    out = tmp_path / "valve.csv"
    assert run_cli("valve", "--out", str(out))[0] == 0
    lines = out.read_text().splitlines()
    assert lines[0] == "u_V,C1_m3_per_Pa_s,b1,C2_m3_per_Pa_s,b2"
    assert len(lines) == 1002


def test_simulate_writes_one_row_per_sample(tmp_path, run_cli):
    commands = tmp_path / "cmd.csv"
    commands.write_text("t_s,uA_V,uB_V\n0,4.4,4.428\n0.1,5.5,3.8\n0.2,4.4,4.5\n")
    out = tmp_path / "trace.csv"
    status, _, err = run_cli("simulate", "--inputs", str(commands), "--mass", "4",
                             "--duration", "0.3", "--model", "reduced", "--out", str(out))
    assert status == 0, err
    lines = [line for line in out.read_text().splitlines() if not line.startswith("#")]
    assert lines[0] == "t_s,x_m,v_m_s,pA_Pa,pB_Pa,TA_K,TB_K,z_m,uA_V,uB_V"
    assert len(lines) == 1 + 301
    last = [float(v) for v in lines[-1].split(",")]
    assert last[1] > 0.01  # the 5.5 V / 3.8 V phase moved the piston forward


@pytest.mark.parametrize("argv, needle", [
    (["equilibrium", "--uA", "4.4", "--uB", "4.4", "--mass", "0"], "--mass must be > 0"),
    (["equilibrium", "--uA", "4.4", "--uB", "4.4", "--mass", "-2"], "--mass must be > 0"),
    (["equilibrium", "--uA", "11", "--uB", "4.4"], "outside the valve range"),
    (["equilibrium", "--uA", "4.4", "--uB", "4.4", "--x", "0.3"], "outside the stroke"),
    (["linearise", "--mass", "nan"], "finite"),
])
def test_bad_arguments_give_a_message_and_exit_2(run_cli, argv, needle):
    status, _, err = run_cli(*argv)
    assert status == 2
    assert needle in err and "Traceback" not in err


@pytest.mark.parametrize("content, needle", [
    ("", "empty file"),
    ("t_s,uA_V,uB_V\n", "no data rows"),
    ("t_s,uA_V\n0,4.4\n", "missing column"),
    ("t_s,uA_V,uB_V,foo_V\n0,4.4,4.4,1\n", "unknown column 'foo_V'"),
    ("t_s,uA_V,uB_V\n0,4.4,nan\n", "line 2, column 3"),
    ("t_s,uA_V,uB_V\n0,4.4,4.4\n0,4.4,4.4\n", "time does not increase"),
    ("t_s,uA_V,uB_V\n0,4.4,abc\n", "not a number"),
    ("t_s,uA_V,uB_V\n0,12,4.4\n", "outside 0-10 V"),
])
def test_malformed_command_files_are_refused(tmp_path, run_cli, content, needle):
    commands = tmp_path / "cmd.csv"
    commands.write_text(content)
    out = tmp_path / "trace.csv"
    status, _, err = run_cli("simulate", "--inputs", str(commands), "--duration", "0.1",
                             "--out", str(out))
    assert status == 2 and needle in err, err
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [commands]  # nothing half-written left behind


@pytest.mark.parametrize("content, needle", [
    ("[friction]\nalpha0 = -1.0\n", "must be >= 0"),
    ("sigma0 = \"stiff\"\n", "must be a number"),
    ("[oops]\nnot_a_key = 1.0\n", "unknown parameter 'oops.not_a_key'"),
    ("A_A = [1\n", "not valid TOML"),
    ("A_A = 1e-3\n", "areas are inconsistent"),
    ("friction_model = \"magic\"\n", "friction_model"),
])
def test_invalid_parameter_files_are_refused(tmp_path, run_cli, content, needle):
    path = tmp_path / "bad.toml"
    path.write_text(content)
    status, _, err = run_cli("equilibrium", "--uA", "4.4", "--uB", "4.4", "--params", str(path))
    assert status == 2 and needle in err, err


def test_demo_prints_a_summary_and_writes_a_png(tmp_path, run_cli):
    out = tmp_path / "demo.png"
    status, text, err = run_cli("demo", "--out", str(out))
    assert status == 0, err
    assert "two-valve controller" in text and "12 moves" in text and "stable" in text
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

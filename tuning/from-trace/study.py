"""From a recorded trace to gains, checked on the plant that made the trace (issue 10).

    python tuning/from-trace/study.py            # about 30 min on 2 cores; writes results.md

1. A hidden plant (`HIDDEN`: friction and valve unlike the thesis's) records 20 s of the
   thesis rig (two-valve loop, universal gains, 4 kg, `identify.excitation`) with the
   realistic sensors: `trace.csv` (its metadata stripped of the true values). The hidden
   values go only into `true_plant.toml`, which the workflow never reads.
2. The workflow, as a user runs it: `servopneu identify friction` and `servopneu identify
   valve` on the trace; `servopneu tune --plant fit_friction.json --plant fit_valve.json`
   (robust: over `[plant] samples` plants drawn from the fits' uncertainty).
3. References: the same tuning on the nominal fitted plant alone (`[plant] samples = 1`), on
   the true plant itself (`--params true_plant.toml`), and the thesis's universal gains.
4. Every gain set is evaluated on the true plant with `servopneu evaluate --params
   true_plant.toml` on the held-out grid (`servopneu evaluate`'s default: 2-8 kg, the usable
   stroke, 1-150 mm moves both ways, S-curves and steps, noise seed 0).
Intermediate files land in `tuning/from-trace/`; each step is skipped when its output exists
(delete a file to redo it), so an interrupted study resumes.
"""

import argparse
import csv
import json
import pathlib
import re
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
#: the hidden plant, by TOML key (thesis values in the comments)
HIDDEN = {
    "alpha0": 27.0,      # 19.985 N
    "alpha1": 12.0,      # 18.495 N
    "v_s": 0.011,        # 0.0077 m/s
    "sigma0": 1.5e7,     # 3.28625e7 N/m
    "sigma1": 8.0e-4,    # 4.1547e-4 N s/m
    "v_c": 0.0035,       # 0.0024 m/s
    "sigma2": 105.0,     # 76.63 N s/m
    "C1_leak": 1.4e-9,   # 8.63e-10 m^3/(Pa s)
    "C2_leak": 9.0e-10,  # 5.54e-10
    "C1_gain": 7.1e-9,   # 7.90e-9 m^3/(Pa s V)
    "C2_gain": 8.1e-9,   # 8.95e-9
}
TRACE_MASS = 4.0
SHAPES = ("scurve", "step")


def servopneu(*argv, log=None):
    """Run the CLI; its wall time [s]. Output goes to `log` (appended) if given."""
    started = time.perf_counter()
    with open(log, "a") if log else open("/dev/null", "w") as sink:
        subprocess.run([sys.executable, "-m", "servopneu_jax.cli.main", *map(str, argv)],
                       check=True, stdout=sink, stderr=subprocess.STDOUT)
    return time.perf_counter() - started


def make_trace():
    """trace.csv from the hidden plant, and true_plant.toml (step 1)."""
    from servopneu_jax.identify.excitation import excitation_reference, record_trace
    from servopneu_jax.io.params_toml import write_params_toml
    from servopneu_jax.io.trace_csv import write_trace_csv
    from servopneu_jax.plant.params import thesis_params, values_from_params, with_mass

    hidden = thesis_params(**HIDDEN)
    write_params_toml(HERE / "true_plant.toml", values_from_params(hidden))
    x_ref, v_ref = excitation_reference(20.0, seed=1)
    columns, metadata, _ = record_trace(with_mass(hidden, TRACE_MASS), x_ref, v_ref, seed=0)
    metadata = {key: value for key, value in metadata.items() if not key.startswith("true_")}
    write_trace_csv(HERE / "trace.csv", columns, metadata)


def step(folder, output, *argv):
    """Run `servopneu argv` unless FOLDER/output exists; its wall time [s], kept in
    FOLDER/timings.json so that a rerun that skips the step still reports it (None if never
    measured)."""
    record = folder / "timings.json"
    timings = json.loads(record.read_text()) if record.exists() else {}
    if not (folder / output).exists():
        timings[output] = servopneu(*argv, log=folder / "study_log.txt")
        record.write_text(json.dumps(timings, indent=1))
    return timings.get(output)


def evaluate(folder, gains, shape):
    """`servopneu evaluate` of a gains file on the true plant (held-out grid): its JSON
    summary, with the 50th, 90th and 99th percentiles of the scenarios' max e_ss [m] (from
    the rows it writes with --out) added under `ess_percentiles_m`."""
    out = folder / f"evaluation_{pathlib.Path(gains).stem}_{shape}.json"
    if not out.exists():
        with tempfile.TemporaryDirectory() as folder:
            rows = pathlib.Path(folder) / "rows.csv"
            printed = subprocess.run(
                [sys.executable, "-m", "servopneu_jax.cli.main", "evaluate", "--gains", gains,
                 "--params", HERE / "true_plant.toml", "--shape", shape, "--dwell", "1.5",
                 "--out", rows, "--json"], check=True, capture_output=True, text=True).stdout
            lines = [line for line in rows.read_text().splitlines() if not line.startswith("#")]
            records = list(csv.DictReader(lines))
            ess = np.array([float(record["max_ess_m"]) for record in records])
        summary = json.loads(printed)
        summary.pop("csv")
        summary["ess_percentiles_m"] = {str(q): float(np.percentile(ess, q))
                                        for q in (50, 90, 99)}
        out.write_text(json.dumps(summary, indent=1))
    return json.loads(out.read_text())


def fit_lines():
    """The identified parameters against the hidden ones (Markdown table rows)."""
    from servopneu_jax.plant.params import default_values

    lines = ["| parameter | hidden | identified | error | std. error | identified? |",
             "|---|---|---|---|---|---|"]
    for name in ("fit_friction.json", "fit_valve.json"):
        document = json.loads((HERE / name).read_text())
        for key, value in document["params"].items():
            if key in default_values():  # plant parameters (not the mass or the offset)
                truth = HIDDEN.get(key, default_values()[key])
                se = document["stderr"].get(key)
                lines.append(f"| {key} | {truth:.4g} | {value:.4g} | "
                             f"{100 * (value / truth - 1):+.1f} % | "
                             f"{'-' if se is None else f'{se:.2g}'} | "
                             f"{'yes' if document['identifiable'][key] else 'no'} |")
    return lines


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--controller", default="two-valve",
                        help="the controller kind tuned (default two-valve; another kind's "
                             "tunings and results go to tuning/from-trace/KIND/)")
    parser.add_argument("--volume-scaling", action="store_true",
                        help="tune the controller on the volume-scaled loop ([tune] "
                             "volume_scaling; results in tuning/from-trace/KIND-volume-scaled/)")
    parser.add_argument("--preset",
                        help="the preset the tuning starts from and the thesis row's settings "
                             "(default universal; a preset named here puts the results in "
                             "tuning/from-trace/KIND-PRESET[-volume-scaled]/)")
    options = parser.parse_args()
    kind, preset = options.controller, options.preset or "universal"
    name = (kind + (f"-{options.preset}" if options.preset else "")
            + ("-volume-scaled" if options.volume_scaling else ""))
    folder = HERE if name == "two-valve" else HERE / name
    folder.mkdir(exist_ok=True)
    if not (HERE / "trace.csv").exists():
        make_trace()
    timings = {
        "identify friction": step(HERE, "fit_friction.json", "identify", "friction", "--trace",
                                  HERE / "trace.csv", "--mass", TRACE_MASS, "--out",
                                  HERE / "fit_friction.json"),
        "identify valve": step(HERE, "fit_valve.json", "identify", "valve", "--trace",
                               HERE / "trace.csv", "--out", HERE / "fit_valve.json"),
    }
    fits = ["--plant", HERE / "fit_friction.json", "--plant", HERE / "fit_valve.json"]
    base = re.sub(r'^controller = "[a-z-]+"',
                  f'controller = "{kind}"' + ("\nvolume_scaling = true" if options.volume_scaling
                                              else ""),
                  (HERE / "config.toml").read_text(), flags=re.M)
    base = re.sub(r'^preset = "[a-z-]+"', f'preset = "{preset}"', base, flags=re.M)
    flags = (f"--controller {kind}{' --volume-scaling' if options.volume_scaling else ''}"
             f"{f' --preset {options.preset}' if options.preset else ''}")
    header = (f"# Written by tuning/from-trace/study.py {flags} from config.toml "
              "(its comments below).\n")
    config, nominal_config = folder / "config_robust.toml", folder / "config_nominal.toml"
    config.write_text(header + base)
    nominal_config.write_text(header + re.sub(r"^samples = \d+.*$",
                                              "samples = 1              # the fitted plant alone",
                                              base, flags=re.M))
    timings["tune from the trace"] = step(
        folder, "gains_from_trace.json", "tune", "--config", config, *fits, "--out",
        folder / "gains_from_trace.json")
    timings["tune on the nominal fit"] = step(
        folder, "gains_nominal_fit.json", "tune", "--config", nominal_config, *fits, "--out",
        folder / "gains_nominal_fit.json")
    timings["tune on the true plant"] = step(
        folder, "gains_true_plant.json", "tune", "--config", config, "--params",
        HERE / "true_plant.toml", "--out", folder / "gains_true_plant.json")
    thesis = folder / "gains_thesis.json"
    if not thesis.exists():
        from servopneu_jax.control.presets import preset_gains
        from servopneu_jax.io.gains_json import write_gains_json

        write_gains_json(thesis, kind, preset_gains(kind, preset),
                         {"settings": {"volume_scaling": True}} if options.volume_scaling
                         else None)
    rows = {
        "from the 20-s trace (robust, 24 plants from the fits)":
            folder / "gains_from_trace.json",
        "from the 20-s trace (nominal fitted plant only)": folder / "gains_nominal_fit.json",
        "tuned on the true plant": folder / "gains_true_plant.json",
        "thesis (universal gains)": thesis,
    }
    table = ["| gains | shape | scenarios | max e_ss mm | e_ss p50 / p90 / p99 mm | mean e_ss mm "
             "| max overshoot % | unstable | hunting |", "|---|---|---|---|---|---|---|---|---|"]
    results = {}
    for label, gains in rows.items():
        for shape in SHAPES:
            s = evaluate(folder, gains, shape)
            results[(label, shape)] = s
            p = s["ess_percentiles_m"]
            table.append(f"| {label} | {shape} | {s['scenarios']} | {1e3 * s['max_ess_m']:.3f} | "
                         f"{1e3 * p['50']:.3f} / {1e3 * p['90']:.3f} / {1e3 * p['99']:.3f} | "
                         f"{1e3 * s['mean_ess_m']:.3f} | {s['max_overshoot_pct']:.1f} | "
                         f"{s['unstable_count']} | {s['hunting_count']} |")
    labels = list(rows)
    ratio = {shape: results[(labels[0], shape)]["max_ess_m"]
             / results[(labels[2], shape)]["max_ess_m"] for shape in SHAPES}
    text = "\n".join([
        f"# From a 20-s trace to gains, {name} controller: results", "",
        f"Made by `python tuning/from-trace/study.py {flags}` (see README.md). "
        "All rows are evaluated "
        "on the hidden true plant with `servopneu evaluate --params true_plant.toml` on the "
        "held-out grid (2-8 kg, the usable stroke, 1-150 mm moves both ways, dwell 1.5 s, "
        "noise seed 0).", "",
        "## Identification from the trace", "", *fit_lines(), "",
        "## Gains on the true plant", "", *table, "",
        "Max e_ss of the trace-tuned (robust) gains over the true-plant tuning: "
        + ", ".join(f"{shape} {ratio[shape]:.2f}x" for shape in SHAPES)
        + " (target: at most 1.5x, and at most 0.15 mm). The worst scenario of every row: "
        + ", ".join(sorted({f"{w['mass_kg']:g} kg from {1e3 * w['x0_m']:+g} mm, move "
                            f"{1e3 * w['amplitude_m']:+g} mm" for w in
                            (r["worst"] for r in results.values())})) + ".", "",
        "Wall times [s] on this 2-core machine: "
        + ", ".join(f"{k} {'?' if v is None else f'{v:.0f}'}" for k, v in timings.items()),
        ""])
    (folder / "results.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()

"""The friction identification study: what is recovered from realistic recordings, and how well.

    python identification/friction/study.py --make-traces   # the example traces (about 20 s)
    python identification/friction/study.py                 # every fit below; writes results.md

The example traces (committed): `rig_4kg.csv`, 20 s of the thesis rig (two-valve loop, universal
tuning, 4 kg) along `identify.excitation.excitation_reference(20, seed=1)`, sensor seed 0, with
the realistic sensors (5 um encoder, noisy pressures through the 100 Hz low-pass), and
`actuator.csv`, 20 s of a force-driven actuator (F_N column, LuGre friction with visible
presliding: sigma0 = 1e6 N/m, sigma1 = 300 N s/m, 2 kg, 1.5 N offset, 1 um encoder, 0.2 N
force noise). Every fit goes through `servopneu identify friction` (the CLI), timed.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
RIG_TRUTH = {"alpha0": 19.985, "alpha1": 18.495, "v_s": 0.0077, "sigma0": 3.28625e7,
             "sigma1": 4.1547e-4, "v_c": 0.0024, "sigma2": 76.63}
ACTUATOR_TRUTH = {"alpha0": 12.0, "alpha1": 6.0, "v_s": 0.01, "sigma0": 1e6, "sigma1": 300.0,
                  "v_c": 0.01, "sigma2": 40.0}
#: initial guesses off by 50 %, alternating up and down
OFF_BY_HALF = {"alpha0": 1.5, "alpha1": 0.5, "v_s": 1.5, "sigma0": 0.5, "sigma1": 1.5,
               "v_c": 0.5, "sigma2": 0.5, "mass": 1.5}


def rig_trace(path, mass=4.0, sensor_seed=0, duration=20.0):
    from servopneu_jax.identify.excitation import excitation_reference, record_trace
    from servopneu_jax.io.trace_csv import write_trace_csv
    from servopneu_jax.plant.params import thesis_params, with_mass

    x_ref, v_ref = excitation_reference(duration, seed=1)
    columns, metadata, _ = record_trace(with_mass(thesis_params(), mass), x_ref, v_ref,
                                        seed=sensor_seed)
    write_trace_csv(path, columns, metadata)


def actuator_trace(path):
    from servopneu_jax.identify.excitation import force_driven_trace
    from servopneu_jax.io.trace_csv import write_trace_csv

    columns, metadata = force_driven_trace(ACTUATOR_TRUTH, 2.0, offset=1.5, duration=20.0,
                                           seed=3)
    write_trace_csv(path, columns, metadata)


def identify(trace, *options):
    """Run the CLI; (result JSON, wall seconds)."""
    with tempfile.TemporaryDirectory() as folder:
        out = os.path.join(folder, "fit.json")
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "servopneu_jax.cli.main", "identify", "friction",
                        "--trace", trace, "--out", out, *options], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        seconds = time.perf_counter() - start
        with open(out) as handle:
            return json.load(handle), seconds


def guess_file(folder, truth, names, factors=OFF_BY_HALF):
    path = os.path.join(folder, f"guess_{len(names)}.json")
    with open(path, "w") as handle:
        json.dump({n: (truth[n] if n in truth else 4.0) * factors[n] for n in names}, handle)
    return path


def error_row(label, document, truth, seconds):
    cells = []
    for name in ("alpha0", "alpha1", "v_s", "sigma2", "mass", "offset", "sigma0", "sigma1"):
        if name not in document["params"]:
            cells.append("")
            continue
        value, known = document["params"][name], truth.get(name)
        flag = "" if document["identifiable"][name] else " (n.i.)"
        cells.append(f"{100 * (value / known - 1):+.2f} %{flag}" if known else f"{value:.4g}")
    fit = document["fit"]
    return (f"| {label} | " + " | ".join(cells) + f" | {fit['validation_nrmse']:.4f} | "
            f"{1e6 * fit['validation_rms_m']:.2f} | {seconds:.0f} |")


HEADER = ("| fit | alpha0 | alpha1 | v_s | sigma2 | mass | offset | sigma0 | sigma1 | "
          "held-out NRMSE | held-out r.m.s. [um] | wall [s] |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--make-traces", action="store_true")
    parser.add_argument("--seeds", type=int, default=5, help="noise draws of the spread study")
    args = parser.parse_args()
    rig, actuator = os.path.join(HERE, "rig_4kg.csv"), os.path.join(HERE, "actuator.csv")
    if args.make_traces:
        rig_trace(rig)
        actuator_trace(actuator)
        print(f"wrote {rig} and {actuator}")
        return
    lines = ["# Friction identification: results", "",
             "Made by `python identification/friction/study.py` (see its docstring and "
             "`identification/README.md`). Relative errors against the parameters that made "
             "each trace; (n.i.) = judged not identified by the fit itself (held at its guess, "
             "or moved by the held-parameter check). Wall time of the whole CLI call on this "
             "machine (2 cores), compile included.", ""]
    rig_names = ("alpha0", "alpha1", "v_s", "sigma0", "sigma1", "v_c", "sigma2")
    with tempfile.TemporaryDirectory() as folder:
        rows = [HEADER]
        runs = [
            ("rig, LuGre, --mass 4", rig, ("--mass", "4"), RIG_TRUTH),
            ("rig, LuGre, --fit-mass", rig, ("--fit-mass",), dict(RIG_TRUTH, mass=4.0)),
            ("rig, LuGre, --mass 4, guesses 50 % off, --init given", rig,
             ("--mass", "4", "--init", "given", "--initial",
              guess_file(folder, RIG_TRUTH, rig_names)), RIG_TRUTH),
            ("rig, LuGre, --fit-mass, guesses 50 % off, --init given", rig,
             ("--fit-mass", "--init", "given", "--initial",
              guess_file(folder, RIG_TRUTH, rig_names + ("mass",))),
             dict(RIG_TRUTH, mass=4.0)),
            ("rig, Stribeck (static) model, --mass 4", rig,
             ("--mass", "4", "--model", "stribeck"), RIG_TRUTH),
            ("rig, Coulomb-viscous model, --mass 4", rig,
             ("--mass", "4", "--model", "coulomb-viscous"), RIG_TRUTH),
            ("actuator (F_N), LuGre, --fit-mass --fit-offset, sigma0/sigma1/v_c guessed x3",
             actuator, ("--fit-mass", "--fit-offset", "--initial",
                        _scaled_guess(folder, ACTUATOR_TRUTH, 3.0)),
             dict(ACTUATOR_TRUTH, mass=2.0, offset=1.5)),
            ("same, --window 0.02", actuator,
             ("--fit-mass", "--fit-offset", "--window", "0.02", "--initial",
              _scaled_guess(folder, ACTUATOR_TRUTH, 3.0)),
             dict(ACTUATOR_TRUTH, mass=2.0, offset=1.5)),
        ]
        for label, trace, options, truth in runs:
            document, seconds = identify(trace, *options)
            rows.append(error_row(label, document, truth, seconds))
            print(rows[-1], flush=True)
        lines += ["## Fits", "", *rows, ""]

        rows = [HEADER]
        for window in (0.01, 0.02, 0.05, 0.1):
            document, seconds = identify(rig, "--mass", "4", "--window", str(window))
            rows.append(error_row(f"rig, --mass 4, --window {window:g}", document, RIG_TRUTH,
                                  seconds))
            print(rows[-1], flush=True)
        lines += ["## Shooting window length", "", *rows, ""]

        rows, estimates, stderrs = [HEADER], {}, {}
        for seed in range(args.seeds):
            path = os.path.join(folder, f"rig_seed{seed}.csv")
            rig_trace(path, sensor_seed=100 + seed)
            document, seconds = identify(path, "--mass", "4")
            rows.append(error_row(f"rig, sensor seed {100 + seed}", document, RIG_TRUTH,
                                  seconds))
            print(rows[-1], flush=True)
            for name in ("alpha0", "alpha1", "v_s", "sigma2"):
                estimates.setdefault(name, []).append(document["params"][name])
                stderrs.setdefault(name, []).append(document["stderr"][name])
        spread = ["| parameter | mean error | spread (s.d.) over seeds | mean reported stderr | "
                  "spread / stderr |", "|---|---|---|---|---|"]
        for name, values in estimates.items():
            values, reported = np.array(values), np.array(stderrs[name], dtype=float)
            spread.append(f"| {name} | {100 * (values.mean() / RIG_TRUTH[name] - 1):+.2f} % | "
                          f"{np.std(values, ddof=1):.4g} | {reported.mean():.4g} | "
                          f"{np.std(values, ddof=1) / reported.mean():.2f} |")
        lines += ["## Noise draws (same motion, new sensor noise)", "", *rows, "", *spread, ""]

        rows = [HEADER]
        for mass in (2.0, 8.0):
            path = os.path.join(folder, f"rig_{mass:g}kg.csv")
            rig_trace(path, mass=mass)
            document, seconds = identify(path, "--fit-mass")
            rows.append(error_row(f"rig {mass:g} kg, --fit-mass", document,
                                  dict(RIG_TRUTH, mass=mass), seconds))
            print(rows[-1], flush=True)
        lines += ["## Other payloads", "", *rows, ""]
    with open(os.path.join(HERE, "results.md"), "w") as handle:
        handle.write("\n".join(lines))
    print(f"wrote {os.path.join(HERE, 'results.md')}")


def _scaled_guess(folder, truth, factor):
    path = os.path.join(folder, "actuator_guess.json")
    with open(path, "w") as handle:
        json.dump({n: truth[n] * factor for n in ("sigma0", "sigma1", "v_c")}, handle)
    return path


if __name__ == "__main__":
    main()

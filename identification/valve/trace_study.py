"""Valve identification from a recorded trace: what the chamber balances recover.

    python identification/valve/trace_study.py      # writes trace_results.md (about 3 min)

The trace is `identification/friction/rig_4kg.csv` (20 s of the thesis rig in closed loop,
realistic sensors; made by `identification/friction/study.py --make-traces`), whose valves are
the shipped calibration (`servopneu_jax/data/valve_calibration.json`): that is the truth the
fits are compared with. Every fit goes through `servopneu identify valve` (the CLI), timed.
"""

import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
TRACE = os.path.join(HERE, "..", "friction", "rig_4kg.csv")
NAMES = ("C1_leak", "kappa1", "u1_edge", "C1_gain", "C1_max", "C2_leak", "kappa2", "u2_edge",
         "C2_gain", "C2_max")


def identify(*options):
    with tempfile.TemporaryDirectory() as folder:
        out = os.path.join(folder, "valve.json")
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "servopneu_jax.cli.main", "identify", "valve",
                        "--out", out, *options], check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        seconds = time.perf_counter() - start
        with open(out) as handle:
            return json.load(handle), seconds


def main():
    from servopneu_jax.identify.valve_fit import valve_values
    from servopneu_jax.plant.params import thesis_params

    truth = valve_values(thesis_params().valve)
    off = {n: truth[n] + (0.2 if k % 2 else -0.2) if "edge" in n else
           truth[n] * (1.5 if k % 2 else 0.5) for k, n in enumerate(NAMES)}
    header = ("| fit | " + " | ".join(NAMES) + " | held-out r.m.s. [Pa] | wall [s] |\n|---|"
              + "---|" * (len(NAMES) + 2))
    rows = [header]
    with tempfile.TemporaryDirectory() as folder:
        guess = os.path.join(folder, "off.json")
        with open(guess, "w") as handle:
            json.dump(off, handle)
        runs = [("full model, from the truth", ("--trace", TRACE)),
                ("full model, guesses 50 % (edges 0.2 V) off", ("--trace", TRACE, "--initial",
                                                                  guess)),
                ("reduced (polytropic) model, from the truth", ("--trace", TRACE, "--model",
                                                                 "reduced")),
                ("full model, --window 0.05", ("--trace", TRACE, "--window", "0.05"))]
        for label, options in runs:
            document, seconds = identify(*options)
            cells = [f"{100 * (document['params'][n] / truth[n] - 1):+.2f} %"
                     + ("" if document["identifiable"][n] else " (n.i.)") for n in NAMES]
            rows.append(f"| {label} | " + " | ".join(cells) + f" | "
                        f"{document['fit']['validation_rms_Pa']:.0f} | {seconds:.0f} |")
            print(rows[-1], flush=True)
    tables, seconds = identify("--tables", HERE)
    verdicts = ", ".join(f"{n} {'yes' if tables['identifiable'][n] else 'no'}" for n in NAMES)
    text = "\n".join([
        "# Valve identification from a trace: results", "",
        "Made by `python identification/valve/trace_study.py`. Relative errors against the "
        "shipped characteristic that made the trace; (n.i.) = judged not identified by the fit "
        "(held at its guess, or moved by the held-parameter check). The raw pressure noise is "
        "286 Pa r.m.s. (eq 2.124), so a held-out r.m.s. near it means the balance explains the "
        "rest.", "", *rows, "",
        "## The thesis's tables through the same API", "",
        f"`servopneu identify valve --tables identification/valve` ({seconds:.0f} s): weighted "
        f"residual r.m.s. {tables['fit']['weighted_rms']:.3g} over {tables['fit']['residuals']} "
        f"residuals, at the shipped calibration. Identified: {verdicts}.", ""])
    with open(os.path.join(HERE, "trace_results.md"), "w") as handle:
        handle.write(text)
    print(text)


if __name__ == "__main__":
    main()

"""Fit the valve characteristic to the thesis's tables and write the shipped default.

Run from the repository root:

    python identification/valve/fit_valve.py

It reads `config.toml` and the thesis tables (`thesis_*.csv`) beside this file, fits with
Levenberg-Marquardt (`servopneu_jax.identify.valve_calibration`), and writes
`servopneu_jax/data/valve_calibration.json` (the default every command uses) and
`identification/valve/results.md` (target against achieved for every number).
"""

import json
import pathlib
import sys

import numpy as np

import servopneu_jax  # noqa: F401  (enables float64)
from servopneu_jax.identify.valve_calibration import (
    SLPM_TO_KG_S,
    calibration_report,
    fit_valve_characteristic,
    load_calibration_study,
    valve_values,
)
from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.plant.params import THESIS_VALUES, params_from_values

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent


def results_table(targets, before, after):
    def rows(label, target, b, a, scale=1.0, fmt="{:.4g}"):
        out = []
        for i, t in enumerate(np.atleast_1d(target)):
            bi, ai = np.atleast_1d(b)[i], np.atleast_1d(a)[i]
            err = 100.0 * (ai - t) / abs(t)
            out.append(f"| {label[i] if isinstance(label, list) else label} | "
                       f"{fmt.format(t * scale)} | {fmt.format(bi * scale)} | "
                       f"{fmt.format(ai * scale)} | {err:+.1f} % |")
        return out

    lines = ["| quantity | thesis | initial guess | fitted | fitted error |", "|---|---|---|---|---|"]
    lines += rows([f"rest p [bar] at u = {u:.3f} V" for u in targets.rest_u], targets.rest_p,
                  before["rest_p"], after["rest_p"], 1e-5)
    lines += rows(["G_uA [kg/(V s)]", "G_uB [kg/(V s)]"], targets.G_u, before["G_u"], after["G_u"])
    lines += rows(["G_pA [kg/(Pa s)]", "G_pB [kg/(Pa s)]"], targets.G_p, before["G_p"], after["G_p"])
    lines += rows([f"T2.8 u_B [V] at v = {v:.2f} m/s" for v in targets.motion_v],
                  targets.motion_u, before["motion_u"], after["motion_u"])
    lines += rows([f"T2.8 m_B1/m_B2 [%] at v = {v:.2f} m/s" for v in targets.motion_v],
                  targets.motion_ratio, before["motion_ratio"], after["motion_ratio"], 100.0)
    lines += rows([f"T2.8 C_1 [1e-10 m^3/(Pa s)] at u = {u:.2f} V" for u in targets.motion_u],
                  targets.motion_C1, before["motion_C1"], after["motion_C1"], 1e10)
    lines += rows(["nominal flow R1 (u = 10 V) [SLPM]", "nominal flow R2 (u = 0 V) [SLPM]"],
                  np.full(2, targets.nominal_flow), before["nominal_flow"], after["nominal_flow"],
                  1.0 / SLPM_TO_KG_S)
    return "\n".join(lines)


def main():
    targets, weights, start = load_calibration_study(HERE)
    values = dict(THESIS_VALUES)
    values.update(start)
    initial = params_from_values(values)
    fitted, residuals, steps = fit_valve_characteristic(initial, targets, weights)
    before = {k: np.asarray(v) for k, v in calibration_report(initial, targets).items()}
    after = {k: np.asarray(v) for k, v in calibration_report(fitted, targets).items()}
    fitted_values = valve_values(fitted.valve)
    payload = {
        "note": "fitted by identification/valve/fit_valve.py; see identification/valve/results.md",
        "cost": float(0.5 * np.sum(np.asarray(residuals) ** 2)),
        "steps": steps,
        "params": fitted_values,
    }
    atomic_write_text(ROOT / "servopneu_jax" / "data" / "valve_calibration.json",
                      json.dumps(payload, indent=2) + "\n")
    table = results_table(targets, before, after)
    params_table = "\n".join(f"| `{k}` | {v:.6g} |" for k, v in fitted_values.items())
    atomic_write_text(HERE / "results.md", (
        "# Valve calibration: target against achieved\n\n"
        "Made by `python identification/valve/fit_valve.py` "
        f"(Levenberg-Marquardt, {steps} steps, cost {payload['cost']:.4g}).\n\n"
        f"{table}\n\n## Fitted characteristic\n\n| key | value (SI) |\n|---|---|\n{params_table}\n"
    ))
    print(table)
    print(f"steps {steps}, cost {payload['cost']:.4g}")


if __name__ == "__main__":
    sys.exit(main())

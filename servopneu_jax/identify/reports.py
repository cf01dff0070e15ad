"""Markdown reports of the identification fits, with their figures (`servopneu identify ... --report`)."""

import os

import numpy as np

from servopneu_jax.identify.friction_fit import friction_from_values
from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.plant.friction import static_friction_force
from servopneu_jax.plot.identification_figures import (
    characteristic_figure,
    friction_map_figure,
    residual_figure,
)


def steady_friction(values, model):
    """v -> steady-state friction force [N] (LuGre's sliding steady state is Stribeck's).

    Example (Coulomb 20 N and viscous 60 N s/m at +-0.1 m/s; a Stribeck map at creep speed
    is the static level alpha0 + alpha1):

    >>> steady_friction({"alpha0": 20.0, "sigma2": 60.0}, "coulomb-viscous")(np.array([-0.1, 0.1]))
    array([-26.,  26.])
    >>> stribeck = steady_friction({"alpha0": 20.0, "alpha1": 18.5, "v_s": 0.01, "sigma2": 60.0},
    ...                            "stribeck")
    >>> round(float(stribeck(np.array(1e-6))), 3)
    38.5
    """
    static = "coulomb-viscous" if model == "coulomb-viscous" else "stribeck"
    friction = friction_from_values(values, model)
    return lambda v: np.asarray(static_friction_force(np.asarray(v), friction, static))


def _number(value):
    return "-" if value is None else f"{value:.5g}"


def parameter_table(document):
    """Markdown table of a fit's parameters: value, standard error, verdict and reason.

    Example (a hand-made result document):

    >>> document = {"params": {"alpha0": 20.0, "sigma2": 60.0},
    ...             "stderr": {"alpha0": 0.2, "sigma2": None},
    ...             "identifiable": {"alpha0": True, "sigma2": False},
    ...             "reasons": {"alpha0": "relative standard error 1 %", "sigma2": "held"},
    ...             "initial": {"alpha0": 19.0, "sigma2": 50.0},
    ...             "units": {"alpha0": "N", "sigma2": "N s/m"},
    ...             "correlation": {"names": ["alpha0", "sigma2"],
    ...                             "matrix": [[1.0, 0.95], [0.95, 1.0]]}}
    >>> print(parameter_table(document))
    | parameter | value | unit | std. error | rel. | identified | initial guess | verdict |
    |---|---|---|---|---|---|---|---|
    | alpha0 | 20 | N | 0.2 | 1 % | yes | 19 | relative standard error 1 % |
    | sigma2 | 60 | N s/m | - | - | **no** | 50 | held |
    """
    lines = ["| parameter | value | unit | std. error | rel. | identified | initial guess | verdict |",
             "|---|---|---|---|---|---|---|---|"]
    for name, value in document["params"].items():
        se = document["stderr"][name]
        relative = "-" if se is None or value == 0 else f"{100 * se / abs(value):.3g} %"
        identified = "yes" if document["identifiable"][name] else "**no**"
        lines.append(f"| {name} | {_number(value)} | {document['units'][name]} | {_number(se)} | {relative} "
                     f"| {identified} | {_number(document['initial'][name])} "
                     f"| {document['reasons'][name]} |")
    return "\n".join(lines)


def correlation_lines(document, threshold=0.9):
    """Markdown lines naming the pairs of fitted parameters correlated beyond `threshold`.

    Example (the document of `parameter_table`'s example):

    >>> document = {"params": {"alpha0": 20.0, "sigma2": 60.0},
    ...             "stderr": {"alpha0": 0.2, "sigma2": None},
    ...             "identifiable": {"alpha0": True, "sigma2": False},
    ...             "reasons": {"alpha0": "relative standard error 1 %", "sigma2": "held"},
    ...             "initial": {"alpha0": 19.0, "sigma2": 50.0},
    ...             "units": {"alpha0": "N", "sigma2": "N s/m"},
    ...             "correlation": {"names": ["alpha0", "sigma2"],
    ...                             "matrix": [[1.0, 0.95], [0.95, 1.0]]}}
    >>> correlation_lines(document), correlation_lines(document, 0.99)
    (['- alpha0 / sigma2: r = +0.950'], ['No pair of identified parameters is correlated beyond |r| = 0.99.'])
    """
    names = document["correlation"]["names"]
    matrix = np.asarray(document["correlation"]["matrix"])
    pairs = [(names[i], names[j], matrix[i, j]) for i in range(len(names))
             for j in range(i + 1, len(names)) if abs(matrix[i, j]) >= threshold]
    if not pairs:
        return [f"No pair of identified parameters is correlated beyond |r| = {threshold}."]
    return [f"- {a} / {b}: r = {r:+.3f}" for a, b, r in pairs]


def write_friction_report(out_dir, fit, document):
    """Write `out_dir/report.md`, `residuals.png` and `friction_map.png`.

    Example (the report of a friction fit of 4 s of a simulated actuator):

    >>> import pathlib, tempfile
    >>> from servopneu_jax.identify.excitation import force_driven_trace
    >>> from servopneu_jax.identify.friction_fit import FrictionSettings, fit_friction
    >>> from servopneu_jax.identify.traces import load_trace
    >>> from servopneu_jax.io.trace_csv import write_trace_csv
    >>> from servopneu_jax.plant.params import thesis_params
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> columns, metadata = force_driven_trace({"alpha0": 20.0, "sigma2": 60.0}, 4.0,
    ...                                        duration=4.0, model="coulomb-viscous")
    >>> write_trace_csv(folder / "trace.csv", columns, metadata)
    >>> fit = fit_friction(load_trace(folder / "trace.csv"), thesis_params(),
    ...                    FrictionSettings(model="coulomb-viscous", mass=4.0, check_held=False))
    >>> write_friction_report(folder / "report", fit, fit.to_json(folder / "trace.csv"))
    >>> sorted(p.name for p in (folder / "report").iterdir())
    ['friction_map.png', 'report.md', 'residuals.png']
    """
    os.makedirs(out_dir, exist_ok=True)
    details, settings = document["details"], document["settings"]
    residual_figure(os.path.join(out_dir, "residuals.png"), fit,
                    details["encoder_resolution_m"])
    friction_map_figure(os.path.join(out_dir, "friction_map.png"), fit,
                        steady_friction(fit.result.values, fit.settings.model),
                        steady_friction(fit.initial, fit.settings.model))
    fixed = ", ".join(f"{k} = {v:g}" for k, v in document["fixed"].items()) or "none"
    text = "\n".join([
        f"# Friction identification: {document['model']}",
        "",
        f"Trace `{document['trace']}`; {details['windows_train']} training and "
        f"{details['windows_validation']} held-out shooting windows of "
        f"{details['window_samples']} samples of {details['sample_time_s']:g} s; encoder "
        f"resolution {1e6 * details['encoder_resolution_m']:.3g} um; pressure low-pass undone: "
        f"{details['pressure_lowpass_hz'] or 'none'} Hz; force smoothing +-"
        f"{settings['force_smoothing']} samples. Held known: {fixed}.",
        "",
        "## Parameters",
        "",
        parameter_table(document),
        "",
        f"A parameter is identified when its relative standard error is at most "
        f"{100 * settings['max_relative_stderr']:g} % (and, for sigma0, when the bristle "
        "deflection at breakaway exceeds the encoder resolution). Unidentified parameters are "
        "held at their initial guess and the others refitted: their value is the guess, not "
        "a measurement. Standard errors are Gauss-Newton ones, inflated for the residuals' "
        f"autocorrelation (lag-1 rho = {details['residual_rho']:.3f}, variance x "
        f"{details['stderr_inflation']:.3g}); they cover the noise, not a model that is wrong.",
        "",
        "## Correlations",
        "",
        *correlation_lines(document),
        "",
        "## Fit",
        "",
        "NRMSE = |x_sim - x| / |x - x_start| pooled over the windows (the error relative to the "
        "motion each window had to predict from its start); fit = 100 (1 - NRMSE) %. Held-out "
        "windows are predicted with the identified parameters fixed, only their initial states "
        "estimated.",
        "",
        *_fit_lines(document),
        f"- residual r.m.s. {1e6 * details['residual_rms_m']:.3g} um",
        "",
        *_optimisation_lines(document),
        "",
        "![residuals](residuals.png)",
        "",
        "![friction map](friction_map.png)",
        "",
    ])
    atomic_write_text(os.path.join(out_dir, "report.md"), text)


def _fit_lines(document):
    """Markdown lines of the fit quality (trace fits)."""
    f, details = document["fit"], document["details"]
    unit, scale, key = ("um", 1e6, "rms_m") if "train_rms_m" in f else ("Pa", 1.0, "rms_Pa")
    lines = [f"- training windows: {details['windows_train']}, NRMSE {f['train_nrmse']:.4f} "
             f"(fit {f['train_fit_pct']:.2f} %), r.m.s. {scale * f['train_' + key]:.3g} {unit}"]
    if "validation_nrmse" in f:
        lines.append(f"- held-out windows: {details['windows_validation']}, NRMSE "
                     f"{f['validation_nrmse']:.4f} (fit {f['validation_fit_pct']:.2f} %), "
                     f"r.m.s. {scale * f['validation_' + key]:.3g} {unit}")
    return lines


def _optimisation_lines(document):
    """Markdown lines of the passes and of the held-parameter check (trace fits)."""
    lines = ["## Optimisation", ""]
    for entry in document["details"]["passes"]:
        if "steps" in entry:
            lines.append(f"- {entry.get('role', 'fit')}: free "
                         f"{', '.join(entry['free']) or '(window states only)'}; "
                         f"{entry['steps']} steps, "
                         f"{'converged' if entry['converged'] else 'NOT converged'}, cost "
                         f"{entry['cost']:.4g}, {entry['seconds']} s")
        else:
            shifts = "; ".join(f"{name} {100 * s['max_relative_shift']:.3g} % (when {s['when']})"
                               for name, s in entry["shifts"].items())
            lines.append(f"- {entry['role']}: largest shift of each kept parameter: {shifts}")
    return lines


def write_valve_report(out_dir, document, params, commands=None):
    """Write `out_dir/report.md` and `characteristic.png` of a valve fit (trace or tables);
    `commands` (u_A, u_B) of a trace are histogrammed under the characteristic."""
    from servopneu_jax.identify.valve_fit import valve_with_values

    os.makedirs(out_dir, exist_ok=True)
    fitted = valve_with_values(params.valve, document["params"])
    initial = valve_with_values(params.valve, document["initial"])
    characteristic_figure(os.path.join(out_dir, "characteristic.png"), fitted, initial, commands)
    if document["kind"] == "valve-trace":
        quality = ["## Fit", "", "NRMSE = |p_sim - p| / |p - p_start| pooled over the windows "
                   "and both chambers; held-out windows with the parameters fixed, only their "
                   "start pressures and temperatures estimated.", "", *_fit_lines(document), "",
                   *_optimisation_lines(document)]
    else:
        f = document["fit"]
        quality = ["## Fit", "", f"- {f['residuals']} weighted residuals: r.m.s. "
                   f"{f['weighted_rms']:.3g}, largest {f['largest_weighted_residual']:.3g} "
                   "(each residual is (achieved - target) / its scale in config.toml)",
                   f"- {document['details']['steps']} steps, cost {document['details']['cost']:.6g}"]
    text = "\n".join([
        f"# Valve identification ({document['kind']})", "",
        f"Source: `{document['source']}`.", "", "## Parameters", "", parameter_table(document),
        "", "Verdicts as for friction: relative standard error at most "
        f"{100 * document['settings']['max_relative_stderr']:g} %, not at the edge of the "
        "range, and (trace fits) not moved beyond that by halving or doubling a held "
        "parameter. The characteristic is identified only where the commands went: see the "
        "histogram under the curves.", "", "## Correlations", "", *correlation_lines(document),
        "", *quality, "", "![characteristic](characteristic.png)", ""])
    atomic_write_text(os.path.join(out_dir, "report.md"), text)

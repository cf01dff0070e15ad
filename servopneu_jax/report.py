"""The `reproduce` report: DIR/report.md, DIR/metrics.json and the PNG figures."""

import json
import os

import numpy as np

from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.plot.closed_loop_figures import (
    controller_signals_figure,
    mass_robustness_figure,
    route_response_figure,
    trace_from_result,
)
from servopneu_jax.reproduce import THESIS_RESULTS, metrics_document
from servopneu_jax.routes import SWEEP_TARGETS_MM, THESIS_TARGETS_MM

LABELS = {"classical": "classical PI-D", "two_valve": "two-valve",
          "state_feedback": "state feedback (beyond the thesis)",
          "scheduled": "payload-scheduled two-valve (beyond the thesis)",
          "decoupled": "decoupled force/level loops (beyond the thesis)",
          "fine": "two-valve + fine positioning (beyond the thesis)",
          "volume_scaled": "volume-scaled two-valve (beyond the thesis)"}


def _mm(value):
    return "-" if value is None else f"{1e3 * value:.2f}"


def _pct(value):
    return "-" if value is None else f"{value:.1f}"


def _factor(ours, theirs):
    if theirs is None or theirs == 0:
        return "-"
    ratio = ours / theirs
    return f"{ratio:.2f} ({'within' if 0.5 <= ratio <= 2.0 else 'outside'} x2)"


def comparison_table(document):
    """Markdown table: the thesis's figures beside ours for every test and controller.

    Example (a hand-made document: 0.30 mm against the thesis's 0.22 mm, Table 4.2):

    >>> summary = {"max_overshoot_pct": 0.0, "avg_overshoot_pct": 0.0, "max_ess_m": 3e-4,
    ...            "unstable": False, "hunting_count": 0}
    >>> document = {"scurve_4kg": {"two_valve": summary,
    ...                            "classical": dict(summary, max_ess_m=2.4e-3)}}
    >>> comparison_table(document).splitlines()[2]
    '| scurve_4kg | two-valve | 0.0 / 0.0 | - / 0.0 | 0.22 / 0.30 | 1.36 (within x2) | no / no | 0 |'
    """
    lines = [
        "| test | controller | max OS % (thesis / ours) | avg OS % (thesis / ours) | "
        "max e_ss mm (thesis / ours) | ours / thesis | unstable (thesis / ours) | hunting moves |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for test, by_controller in document.items():
        for key, summary in by_controller.items():
            thesis = THESIS_RESULTS[test].get(key)  # none beyond the thesis
            if thesis is None:
                t_os, t_avg, t_ess, t_unstable = None, None, None, None
            else:
                t_os, t_avg, t_ess, t_unstable = thesis
            lines.append(
                f"| {test} | {LABELS[key]} | {_pct(t_os)} / {_pct(summary['max_overshoot_pct'])} | "
                f"{_pct(t_avg)} / {_pct(summary['avg_overshoot_pct'])} | "
                f"{_mm(t_ess)} / {_mm(summary['max_ess_m'])} | "
                f"{_factor(summary['max_ess_m'], t_ess)} | "
                f"{'-' if t_unstable is None else ('yes' if t_unstable else 'no')} / "
                f"{'yes' if summary['unstable'] else 'no'} | {summary['hunting_count']} |")
    return "\n".join(lines)


def ratio_table(document):
    """Classical over two-valve max e_ss, thesis against ours.

    Example (the document of `comparison_table`'s example: 8.0 against the thesis's 12.7):

    >>> summary = {"max_overshoot_pct": 0.0, "avg_overshoot_pct": 0.0, "max_ess_m": 3e-4,
    ...            "unstable": False, "hunting_count": 0}
    >>> document = {"scurve_4kg": {"two_valve": summary,
    ...                            "classical": dict(summary, max_ess_m=2.4e-3)}}
    >>> ratio_table(document).splitlines()[2]
    '| scurve_4kg | 12.7 | 8.0 (0.63 (within x2)) |'
    """
    lines = ["| test | thesis classical / two-valve | ours |", "|---|---|---|"]
    for test, by_controller in document.items():
        thesis = THESIS_RESULTS[test]
        if thesis["classical"] is None:
            continue
        theirs = thesis["classical"][2] / thesis["two_valve"][2]
        ours = by_controller["classical"]["max_ess_m"] / by_controller["two_valve"]["max_ess_m"]
        lines.append(f"| {test} | {theirs:.1f} | {ours:.1f} ({_factor(ours, theirs)}) |")
    return "\n".join(lines)


def draws_table(document):
    """Two-valve max e_ss under each noise draw, with its range against the thesis.

    Example:

    >>> document = {"scurve_4kg": {"two_valve": {"max_ess_m_draws": [3e-4, 2.4e-4, 4.8e-4]}}}
    >>> draws_table(document).splitlines()[2]
    '| scurve_4kg | 0.22 | 0.30, 0.24, 0.48 | 1.36 | 1.09-2.18 |'
    """
    lines = ["| test | thesis mm | ours, per noise draw mm | median / thesis | range / thesis |",
             "|---|---|---|---|---|"]
    for test, by_controller in document.items():
        values = by_controller.get("two_valve", {}).get("max_ess_m_draws")
        if not values:
            continue
        theirs = THESIS_RESULTS[test]["two_valve"][2]
        lines.append(f"| {test} | {_mm(theirs)} | {', '.join(_mm(v) for v in values)} | "
                     f"{float(np.median(values)) / theirs:.2f} | "
                     f"{min(values) / theirs:.2f}-{max(values) / theirs:.2f} |")
    return "\n".join(lines)


def moves_table(moves):
    """Markdown table of a route's per-move metrics (targets, overshoot, e_ss, settling,
    hunting).

    Example (one settled move of 10 mm):

    >>> move = {"from_m": 0.0, "to_m": 0.01, "overshoot_pct": 1.5, "ess_m": 2e-5,
    ...         "settling_time_s": 0.42, "tail_ptp_m": 0.0, "hunting": False, "unstable": False}
    >>> moves_table([move]).splitlines()[2]
    '| 0.0 | 10.0 | 1.5 | 0.020 | 0.420 | 0.000 | no | no |'
    """
    lines = ["| from mm | to mm | overshoot % | e_ss mm | settling s | tail p-p mm | hunting | unstable |",
             "|---|---|---|---|---|---|---|---|"]
    for m in moves:
        settle = "not settled" if m["settling_time_s"] is None else f"{m['settling_time_s']:.3f}"
        lines.append(f"| {1e3 * m['from_m']:.1f} | {1e3 * m['to_m']:.1f} | {m['overshoot_pct']:.1f} | "
                     f"{1e3 * m['ess_m']:.3f} | {settle} | {1e3 * m['tail_ptp_m']:.3f} | "
                     f"{'yes' if m['hunting'] else 'no'} | {'yes' if m['unstable'] else 'no'} |")
    return "\n".join(lines)


def write_figures(out_dir, runs):
    """PNG figures; returns their file names."""
    names = []

    def trace(test, key):
        return trace_from_result(runs[test][key][0])

    for test in runs:
        name = f"{test}.png"
        route_response_figure(os.path.join(out_dir, name),
                              {LABELS[k]: trace(test, k) for k in runs[test]},
                              f"{test}: position and error (Figs 4.1-4.14)")
        names.append(name)
    for key in ("classical", "two_valve"):
        masses = {m: trace(f"scurve_{m}kg", key) for m in (2, 4, 6, 8) if f"scurve_{m}kg" in runs}
        if masses:
            name = f"mass_robustness_{key}.png"
            mass_robustness_figure(os.path.join(out_dir, name), masses,
                                   f"{LABELS[key]}: S-curve errors over payloads (Table 4.3)")
            names.append(name)
    if "scurve_4kg" in runs:
        two_valve = trace("scurve_4kg", "two_valve")
        controller_signals_figure(os.path.join(out_dir, "two_valve_signals_4kg.png"), two_valve,
                                  "two-valve, S-curves, 4 kg: pressures, commands, switching "
                                  "(Figs 3.4-3.11)")
        controller_signals_figure(os.path.join(out_dir, "two_valve_switch_4kg.png"), two_valve,
                                  "two-valve: the reversal 148 -> -2 mm (Figs 3.18, 3.19)",
                                  window=(6.3, 7.8))
        names += ["two_valve_signals_4kg.png", "two_valve_switch_4kg.png"]
    return names


def write_reproduction(out_dir, runs, seed, model, notes="", draws=None):
    """Write metrics.json, the figures and report.md into out_dir; returns the metrics document.

    `draws`: the further noise draws of `reproduce.noise_draws`, reported as a spread table.
    """
    os.makedirs(out_dir, exist_ok=True)
    document = metrics_document(runs, draws)
    figures = write_figures(out_dir, runs)
    sections = [
        "# Reproduction of the thesis's chapter 4",
        "",
        f"Plant: `{model}` model, LuGre friction, the fitted valve characteristic; sensors as in "
        f"section 2.7.2 (5 um encoder, pressure noise 81957.9 Pa^2 + 100 Hz filter), noise seed "
        f"{seed}; Kalman filter as in `servopneu_jax/sensors/kalman.py`. Gains: Tables 3.1-3.3 "
        "(universal) and Table 4.4 (`sweep_4kg_specific`, two-valve only; the classical PI-D has "
        "one tuning and runs its universal gains there).",
        "",
        f"Routes: `thesis` = set-points {', '.join(f'{t:g}' for t in THESIS_TARGETS_MM)} mm from 0, "
        "2 s apart (steps for `step_4kg`, 0.6 s S-curves otherwise); `sweep` = "
        f"{', '.join(f'{t:g}' for t in SWEEP_TARGETS_MM)} mm. Metric definitions: "
        "`servopneu_jax/metrics.py` (e_ss = max |x - target| over the last 0.1 s before the "
        "next move; overshoot relative to the move's amplitude; average overshoot over all moves).",
        "",
        "## The thesis's tables beside ours",
        "",
        comparison_table(document),
        "",
        "## Classical over two-valve steady-state error",
        "",
        ratio_table(document),
        "",
    ]
    if draws:
        sections += [
            "## The two-valve controller under further noise draws",
            "",
            "Through stick-slip the closed loop is sensitive to its sensor noise: the same test "
            "under another noise draw moves max e_ss by about +-0.15 mm. The first value is the "
            "run of the tables above; the others draw their noise from the seed + 1 "
            "(`reproduce.noise_draws`). The classical PI-D reads only the encoder and has no "
            "noise to draw.",
            "",
            draws_table(document),
            "",
        ]
    if notes:
        sections += [notes, ""]
    for test in runs:
        for key in runs[test]:
            sections += [f"### {test}, {LABELS[key]}: per move", "", moves_table(runs[test][key][1]), ""]
    sections += ["## Figures", ""] + [f"![{name}]({name})" for name in figures] + [""]
    atomic_write_text(os.path.join(out_dir, "metrics.json"), json.dumps(document, indent=2) + "\n")
    atomic_write_text(os.path.join(out_dir, "report.md"), "\n".join(sections))
    return document


def diagnosis_section(studies, out_dir):
    """Markdown tables and figures (written to out_dir) of `diagnosis_studies`."""
    lines = ["## Diagnosis: where this plant departs from the thesis", ""]
    for index, (title, variants) in enumerate(studies.items(), start=1):
        figure = f"diagnosis_{index}.png"
        route_response_figure(os.path.join(out_dir, figure),
                              {name: trace_from_result(v[0]) for name, v in variants.items()},
                              title)
        lines += [f"### {title}", "", f"![{figure}]({figure})", "",
                  "| variant | max e_ss mm | max overshoot % | hunting moves | tail p-p of last move mm | unstable |",
                  "|---|---|---|---|---|---|"]
        for name, (_, moves, summary) in variants.items():
            lines.append(f"| {name} | {1e3 * summary['max_ess_m']:.3f} | "
                         f"{summary['max_overshoot_pct']:.1f} | {summary['hunting_count']} | "
                         f"{1e3 * moves[-1]['tail_ptp_m']:.3f} | "
                         f"{'yes' if summary['unstable'] else 'no'} |")
        lines.append("")
    return "\n".join(lines)


def diagnosis_findings(studies):
    """One measured sentence per study: the baseline against each variant.

    Example (hand-made outcomes of a study with one variant):

    >>> move = {"tail_ptp_m": 1e-4}
    >>> studies = {"Stribeck peak": {"thesis": (None, [move], {"max_ess_m": 2e-3, "unstable": False}),
    ...                              "alpha1 = 0": (None, [move], {"max_ess_m": 5e-4, "unstable": False})}}
    >>> print(diagnosis_findings(studies))
    - Stribeck peak: with the thesis's values max e_ss 2.00 mm, tail p-p 0.10 mm, stable; alpha1 = 0: 0.50 mm, tail p-p 0.10 mm, stable.
    """
    lines = []
    for title, variants in studies.items():
        names = list(variants)
        _, base_moves, base = variants[names[0]]
        parts = []
        for name in names[1:]:
            _, moves, summary = variants[name]
            parts.append(f"{name}: {1e3 * summary['max_ess_m']:.2f} mm, tail p-p "
                         f"{1e3 * moves[-1]['tail_ptp_m']:.2f} mm, "
                         f"{'unstable' if summary['unstable'] else 'stable'}")
        lines.append(f"- {title}: with the thesis's values max e_ss {1e3 * base['max_ess_m']:.2f} mm, "
                     f"tail p-p {1e3 * base_moves[-1]['tail_ptp_m']:.2f} mm, "
                     f"{'unstable' if base['unstable'] else 'stable'}; " + "; ".join(parts) + ".")
    return "\n".join(lines)

"""`servopneu identify friction|valve`: fit model parameters to a recorded trace."""

import dataclasses
import math
import os
import sys

from servopneu_jax.io.errors import InputError
from servopneu_jax.io.json_file import read_json_object, write_json


def read_initial_guess(path, names):
    """name -> value from a JSON file: a flat object, or a result file's "params".

    Example (a guess of the LuGre static levels [N]; an unknown name is refused):

    >>> import json, pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "guess.json"
    >>> _ = path.write_text(json.dumps({"params": {"alpha0": 20, "alpha1": 18.5}}))
    >>> read_initial_guess(path, ("alpha0", "alpha1", "v_s"))
    {'alpha0': 20.0, 'alpha1': 18.5}
    >>> read_initial_guess(path, ("alpha0",))
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: ...guess.json: unknown parameter(s) alpha1 (known: alpha0)
    """
    document = read_json_object(path)
    values = document["params"] if isinstance(document.get("params"), dict) else document
    unknown = sorted(set(values) - set(names))
    if unknown:
        raise InputError(f"{path}: unknown parameter(s) {', '.join(unknown)} "
                         f"(known: {', '.join(names)})")
    for name, value in values.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise InputError(f"{path}: {name} must be a finite number, got {value!r}")
    return {name: float(value) for name, value in values.items()}


def check_output_path(path):
    """Refuse an output path that is a directory (InputError).

    Example:

    >>> import tempfile
    >>> check_output_path("fit.json")
    >>> check_output_path(tempfile.gettempdir())
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: --out ... is a directory; give a file name
    """
    if os.path.isdir(path):
        raise InputError(f"--out {path} is a directory; give a file name")


def open_journal(args, trace, settings, initial, params):
    """The checkpoint of a trace fit (--checkpoint, default OUT.checkpoint), keyed by the
    trace's samples, the settings, the initial guess and the plant (`identify.journal`).

    Example (a first run of a fit on a 0.1-s trace: a fresh journal beside its output):

    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> from servopneu_jax.cli.main import build_parser
    >>> from servopneu_jax.identify.friction_fit import FrictionSettings
    >>> from servopneu_jax.identify.traces import load_trace
    >>> from servopneu_jax.io.trace_csv import write_trace_csv
    >>> from servopneu_jax.plant.params import thesis_params
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> t = np.arange(100) * 1e-3
    >>> write_trace_csv(folder / "rig.csv", {"t_s": t, "x_m": 0.01 * t,
    ...                 "pA_bar": np.full(100, 3.0), "pB_bar": np.full(100, 3.0)})
    >>> args = build_parser().parse_args(["identify", "friction", "--trace", "rig.csv",
    ...                                   "--mass", "4", "--out", str(folder / "fit.json")])
    >>> journal = open_journal(args, load_trace(folder / "rig.csv"), FrictionSettings(mass=4.0),
    ...                        None, thesis_params())
    >>> pathlib.Path(journal.path).name, journal.resumed_solves
    ('fit.json.checkpoint', 0)
    """
    from servopneu_jax.identify.journal import FitJournal, run_digest

    digest = run_digest({k: v for k, v in vars(trace).items() if k != "path"},
                        dataclasses.asdict(settings), initial, params)
    journal = FitJournal(args.checkpoint or f"{args.out}.checkpoint", digest)
    if journal.resumed_solves:
        print(f"resuming from {journal.path} ({journal.resumed_solves} solve(s) saved)")
    return journal


def _progress(label):
    def report(stage, step, cost):
        if step % 20 == 0:
            print(f"  {label} pass {stage}, step {step}: cost {cost:.4g}", file=sys.stderr)
    return report


def print_friction_summary(document, out):
    """Print a friction fit's parameters, standard errors, verdicts and fit quality.

    Example (two parameters of a result file's document, `FrictionFit.to_json`'s keys):

    >>> print_friction_summary({
    ...     "model": "lugre", "trace": "rig.csv", "units": {"alpha0": "N", "sigma0": "N/m"},
    ...     "params": {"alpha0": 20.1, "sigma0": 2.3e6}, "stderr": {"alpha0": 0.2, "sigma0": None},
    ...     "identifiable": {"alpha0": True, "sigma0": False}, "held": ["sigma0"],
    ...     "fit": {"train_nrmse": 0.0123, "train_rms_m": 4.1e-6}}, "fit.json")
    wrote fit.json: lugre friction from rig.csv
      alpha0  = 20.1 +- 0.2 N  identified
      sigma0  = 2.3e+06 N/m  NOT identified (held)
      training NRMSE 0.0123 (r.m.s. 4.1 um)
    """
    fit = document["fit"]
    print(f"wrote {out}: {document['model']} friction from {document['trace']}")
    for name, value in document["params"].items():
        se = document["stderr"][name]
        verdict = "identified" if document["identifiable"][name] else (
            "NOT identified (held)" if name in document["held"] else "NOT identified")
        spread = f" +- {se:.3g}" if se is not None else ""
        print(f"  {name:7s} = {value:.6g}{spread} {document['units'][name]}  {verdict}")
    line = f"  training NRMSE {fit['train_nrmse']:.4f} (r.m.s. {1e6 * fit['train_rms_m']:.3g} um)"
    if "validation_nrmse" in fit:
        line += (f", held-out NRMSE {fit['validation_nrmse']:.4f} "
                 f"(r.m.s. {1e6 * fit['validation_rms_m']:.3g} um)")
    print(line)


def run_identify_friction(args):
    """`servopneu identify friction`: load the trace, fit, write the result JSON (and the
    report)."""
    from servopneu_jax.cli.commands import NumericalFailure
    from servopneu_jax.cli.main import print_json
    from servopneu_jax.identify.friction_fit import UNITS, FrictionSettings, fit_friction
    from servopneu_jax.identify.reports import write_friction_report
    from servopneu_jax.identify.traces import load_trace
    from servopneu_jax.io.params_toml import load_params

    check_output_path(args.out)
    settings = FrictionSettings(
        model=args.model, mass=args.mass, fit_mass=args.fit_mass, fit_offset=args.fit_offset,
        window=args.window, validation_every=args.validation_every, substeps=args.substeps,
        pressure_lowpass_hz=args.pressure_lowpass_hz, force_smoothing=args.force_smoothing,
        encoder_resolution=args.encoder_resolution, init=args.init,
        max_relative_stderr=args.max_relative_stderr, max_steps=args.max_steps,
        check_held=args.check_held)
    params = load_params(args.params)
    initial = read_initial_guess(args.initial, tuple(UNITS)) if args.initial else None
    trace = load_trace(args.trace)
    journal = open_journal(args, trace, settings, initial, params)
    try:
        fit = fit_friction(trace, params, settings, initial=initial,
                           progress=_progress("friction"), journal=journal)
    except (FloatingPointError, ArithmeticError) as error:
        raise NumericalFailure(f"the fit failed: {error}") from None
    document = fit.to_json(args.trace)
    write_json(args.out, document)
    journal.remove()
    if args.report:
        write_friction_report(args.report, fit, document)
    if args.json:
        print_json(document)
    else:
        print_friction_summary(document, args.out)
        if args.report:
            print(f"  report: {os.path.join(args.report, 'report.md')}")
    return 0


def print_valve_summary(document, out):
    """Print a valve fit's parameters, standard errors, verdicts and fit quality.

    Example (one parameter of a trace fit's document, `valve_fit.fit_valve_trace`'s keys):

    >>> print_valve_summary({
    ...     "kind": "valve-trace", "source": "rig.csv", "units": {"C1_gain": "m^3/(Pa s V)"},
    ...     "params": {"C1_gain": 7.9e-9}, "stderr": {"C1_gain": 2.4e-11},
    ...     "identifiable": {"C1_gain": True}, "held": [],
    ...     "fit": {"train_nrmse": 0.021, "train_rms_Pa": 850.0, "validation_nrmse": 0.025,
    ...             "validation_rms_Pa": 990.0}}, "valve.json")
    wrote valve.json: valve characteristic (valve-trace) from rig.csv
      C1_gain  = 7.9e-09 +- 2.4e-11 m^3/(Pa s V)  identified
      training NRMSE 0.0210 (r.m.s. 850 Pa), held-out NRMSE 0.0250 (r.m.s. 990 Pa)
    """
    print(f"wrote {out}: valve characteristic ({document['kind']}) from {document['source']}")
    for name, value in document["params"].items():
        se = document["stderr"][name]
        spread = f" +- {se:.3g}" if se is not None else ""
        verdict = "identified" if document["identifiable"][name] else (
            "NOT identified (held)" if name in document["held"] else "NOT identified")
        print(f"  {name:8s} = {value:.6g}{spread} {document['units'][name]}  {verdict}")
    fit = document["fit"]
    if "train_nrmse" in fit:
        line = (f"  training NRMSE {fit['train_nrmse']:.4f} (r.m.s. {fit['train_rms_Pa']:.0f} "
                "Pa)")
        if "validation_nrmse" in fit:
            line += (f", held-out NRMSE {fit['validation_nrmse']:.4f} (r.m.s. "
                     f"{fit['validation_rms_Pa']:.0f} Pa)")
        print(line)
    else:
        print(f"  weighted residual r.m.s. {fit['weighted_rms']:.3g} over {fit['residuals']}")


def run_identify_valve(args):
    """`servopneu identify valve`: fit the valve characteristic to a trace or to the thesis's
    tables."""
    from servopneu_jax.cli.commands import NumericalFailure
    from servopneu_jax.cli.main import print_json
    from servopneu_jax.identify.reports import write_valve_report
    from servopneu_jax.identify.traces import load_trace
    from servopneu_jax.identify.valve_calibration import load_calibration_study
    from servopneu_jax.identify.valve_fit import (
        VALVE_PARAMETERS,
        ValveSettings,
        fit_valve_tables,
        fit_valve_trace,
    )
    from servopneu_jax.io.params_toml import load_params

    check_output_path(args.out)
    fitted = tuple(n.strip() for n in args.fit.split(",")) if args.fit else VALVE_PARAMETERS
    settings = ValveSettings(
        model=args.model, window=args.window, validation_every=args.validation_every,
        substeps=args.substeps, pressure_lowpass_hz=args.pressure_lowpass_hz, fitted=fitted,
        max_relative_stderr=args.max_relative_stderr, max_steps=args.max_steps,
        check_held=args.check_held)
    params = load_params(args.params)
    initial = read_initial_guess(args.initial, VALVE_PARAMETERS) if args.initial else None
    commands = None
    try:
        if args.tables:
            if args.fit:
                raise InputError("--fit applies to trace fits; --tables fits all ten")
            targets, weights, _ = load_calibration_study(args.tables)
            document = fit_valve_tables(params, targets, weights, initial,
                                        args.max_relative_stderr, args.max_steps)
        else:
            trace = load_trace(args.trace, need_commands=True)
            journal = open_journal(args, trace, settings, initial, params)
            document, _ = fit_valve_trace(trace, params, settings, initial=initial,
                                          progress=_progress("valve"), journal=journal)
            commands = (trace.u_A, trace.u_B)
    except (FloatingPointError, ArithmeticError) as error:
        raise NumericalFailure(f"the fit failed: {error}") from None
    write_json(args.out, document)
    if not args.tables:
        journal.remove()
    if args.report:
        write_valve_report(args.report, document, params, commands)
    if args.json:
        print_json(document)
    else:
        print_valve_summary(document, args.out)
    return 0


def run_identify_command(args):
    """`servopneu identify`: dispatch to the friction or the valve fit."""
    if args.target == "friction":
        return run_identify_friction(args)
    return run_identify_valve(args)

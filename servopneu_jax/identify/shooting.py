"""Multiple-shooting output-error identification, shared by the friction and the valve fits.

A `WindowProblem` is a model of one shooting window, model(values, correction, *inputs) ->
the predicted outputs of that window, with `correction` the window's own unknowns (its
initial state, `local_count` numbers) and `inputs` the window's measured data. `fit_windows`
solves the least-squares problem over the free parameters and every window's correction with
the block-arrow Levenberg-Marquardt of `least_squares`. `identify_parameters` is the
procedure both identifications follow:

1. fit every free parameter (with the windows' corrections);
2. judge each (`verdicts(values, stderr, free)`); hold the unidentified ones at their initial
   guess and refit the others, so that an unconstrained parameter cannot bend the rest;
3. optionally refit with every held parameter halved and doubled (`held_sensitivity`): a
   kept parameter that then moves by more than `max_relative_stderr` is not identified on its
   own, whatever its (conditional) standard error says;
4. predict the held-out windows with the parameters fixed and only their corrections fitted.
"""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax.identify.least_squares import (
    BlockArrowSystem,
    gauss_newton_uncertainty,
    levenberg_marquardt,
)


@dataclasses.dataclass(frozen=True, eq=False)
class WindowProblem:
    """`model(values, correction, *inputs) -> outputs (n,)` for one window; `measured`
    (windows, n); `inputs` (arrays with a leading windows axis); `local_count` unknowns per
    window.

    Example (a stand-in model: a line plus a held curvature, each window with its own start
    correction; the plant's is `friction_fit.window_problem`):

    >>> import jax.numpy as jnp
    >>> from servopneu_jax.identify.parameters import ParameterMap
    >>> t = jnp.arange(1, 6) * 1e-3  # three windows of 5 samples after their starts x0
    >>> def model(values, correction, x0):
    ...     return x0 + correction[0] + values["slope"] * t + values["curvature"] * t**2
    >>> x0 = jnp.array([0.0, 1.0, 2.0])
    >>> offsets = np.array([0.1, -0.2, 0.05])  # each window's start is off by this much
    >>> measured = np.asarray(x0[:, None] + offsets[:, None] + 2.0 * t + 100.0 * t**2)
    >>> problem = WindowProblem(model=model, measured=measured, inputs=(x0,), local_count=1)
    >>> mapping = ParameterMap(("slope",), {"curvature": 100.0}, {"slope": 1.0})
    >>> problem.windows
    3
    """

    model: object
    measured: np.ndarray
    inputs: tuple
    local_count: int = 2

    @property
    def windows(self):
        return self.measured.shape[0]


def fit_windows(mapping, start, problem, max_steps, progress=None, journal=None):
    """Levenberg-Marquardt over `mapping.free` and every window's correction (zero at start).
    With a `journal.FitJournal` the solve is checkpointed after every step and resumed.

    Each correction enters one window only, so the Jacobian is block-arrow shaped; it is
    computed window by window (`vmap` of `jacfwd`, p + local_count tangents each). With no free
    parameters this fits the windows' corrections alone.

    **Returns:** (values, `LeastSquaresResult`, corrections (windows, q), `Uncertainty`).

    Example (the slope and the three start corrections come back):

    >>> import jax.numpy as jnp
    >>> from servopneu_jax.identify.parameters import ParameterMap
    >>> t = jnp.arange(1, 6) * 1e-3  # three windows of 5 samples after their starts x0
    >>> def model(values, correction, x0):
    ...     return x0 + correction[0] + values["slope"] * t + values["curvature"] * t**2
    >>> x0 = jnp.array([0.0, 1.0, 2.0])
    >>> offsets = np.array([0.1, -0.2, 0.05])  # each window's start is off by this much
    >>> measured = np.asarray(x0[:, None] + offsets[:, None] + 2.0 * t + 100.0 * t**2)
    >>> problem = WindowProblem(model=model, measured=measured, inputs=(x0,), local_count=1)
    >>> mapping = ParameterMap(("slope",), {"curvature": 100.0}, {"slope": 1.0})
    >>> values, solution, corrections, _ = fit_windows(mapping, {"slope": 1.0}, problem, 50)
    >>> round(values["slope"], 6), corrections.ravel().round(6).tolist(), solution.converged
    (2.0, [0.1, -0.2, 0.05], True)
    """
    p, windows, q = len(mapping.free), problem.windows, problem.local_count
    measured = jnp.asarray(problem.measured)
    inputs = tuple(jnp.asarray(a) for a in problem.inputs)
    axes = (None, 0, 0) + (0,) * len(inputs)

    def window_residual(theta, correction, measured_window, *window):
        return problem.model(mapping.values(theta), correction, *window) - measured_window

    def residuals(vector):
        theta, corrections = vector[:p], vector[p:].reshape(windows, q)
        return jax.vmap(window_residual, in_axes=axes)(theta, corrections, measured, *inputs)

    blocks = jax.jit(jax.vmap(
        jax.jacfwd(lambda *a: (window_residual(*a),) * 2, argnums=(0, 1), has_aux=True),
        in_axes=axes))

    def linearise(vector):
        theta, corrections = vector[:p], vector[p:].reshape(windows, q)
        (J_global, J_local), r = blocks(jnp.asarray(theta), jnp.asarray(corrections),
                                        measured, *inputs)
        return BlockArrowSystem(np.asarray(J_global), np.asarray(J_local), np.asarray(r))

    vector0 = np.concatenate([mapping.theta(start), np.zeros(q * windows)])
    solution = levenberg_marquardt(residuals, vector0, linearise, max_steps, progress=progress,
                                   **(journal.solve_options() if journal else {}))
    values = {k: float(v) for k, v in mapping.values(jnp.asarray(solution.theta[:p])).items()}
    corrections = solution.theta[p:].reshape(windows, q)
    return values, solution, corrections, gauss_newton_uncertainty(solution.system)


def held_sensitivity(mapping, values, held, problem, max_steps, journal=None):
    """name -> (largest relative change, which held change caused it) of each free parameter of
    `mapping` over refits with every `held` parameter halved and doubled.

    Example (the slope takes up 30 % when the held curvature is doubled: it is not identified
    independently of it):

    >>> import jax.numpy as jnp
    >>> from servopneu_jax.identify.parameters import ParameterMap
    >>> t = jnp.arange(1, 6) * 1e-3  # three windows of 5 samples after their starts x0
    >>> def model(values, correction, x0):
    ...     return x0 + correction[0] + values["slope"] * t + values["curvature"] * t**2
    >>> x0 = jnp.array([0.0, 1.0, 2.0])
    >>> offsets = np.array([0.1, -0.2, 0.05])  # each window's start is off by this much
    >>> measured = np.asarray(x0[:, None] + offsets[:, None] + 2.0 * t + 100.0 * t**2)
    >>> problem = WindowProblem(model=model, measured=measured, inputs=(x0,), local_count=1)
    >>> mapping = ParameterMap(("slope",), {"curvature": 100.0}, {"slope": 1.0})
    >>> values, *_ = fit_windows(mapping, {"slope": 1.0}, problem, 50)
    >>> shift, cause = held_sensitivity(mapping, values, ("curvature",), problem, 50)["slope"]
    >>> round(shift, 6), cause
    (0.3, 'curvature is x2')
    """
    shifts = {name: (0.0, "") for name in mapping.free}
    for name in held:
        for factor in (0.5, 2.0):
            changed = mapping.with_free(mapping.free, dict(mapping.held,
                                                           **{name: mapping.held[name] * factor}))
            refit, *_ = fit_windows(changed, values, problem, max_steps, journal=journal)
            for other in mapping.free:
                if other in mapping.linear:
                    change = abs(refit[other] - values[other]) / max(abs(values[other]), 1.0)
                else:
                    change = abs(refit[other] / values[other] - 1.0)
                if change > shifts[other][0]:
                    shifts[other] = (float(change), f"{name} is x{factor:g}")
    return shifts


def pass_summary(free, solution, **extra):
    """The record of one fitting pass: free parameters, steps, convergence, cost, seconds.

    Example:

    >>> import types
    >>> solution = types.SimpleNamespace(steps=12, converged=True, cost=1e-9, seconds=0.812)
    >>> pass_summary(("slope",), solution, role="free fit")
    {'free': ['slope'], 'steps': 12, 'converged': True, 'cost': 1e-09, 'seconds': 0.81, 'role': 'free fit'}
    """
    return dict({"free": list(free), "steps": solution.steps, "converged": solution.converged,
                 "cost": solution.cost, "seconds": round(solution.seconds, 2)}, **extra)


@dataclasses.dataclass(frozen=True, eq=False)
class ShootingResult:
    """`values` (every parameter), `free` (fitted in the last pass), `held` (name -> reason),
    `stderr` (None for held ones), `identifiable`, `reasons`, `correlation` (free x free),
    `uncertainty` (of the last pass), `passes` (summaries), `train_outputs`,
    `validation_outputs` (None without held-out windows).

    Example (`identify_parameters`' result on the stand-in problem of `WindowProblem`):

    >>> import jax.numpy as jnp
    >>> from servopneu_jax.identify.parameters import ParameterMap
    >>> t = jnp.arange(1, 6) * 1e-3  # three windows of 5 samples after their starts x0
    >>> def model(values, correction, x0):
    ...     return x0 + correction[0] + values["slope"] * t + values["curvature"] * t**2
    >>> x0 = jnp.array([0.0, 1.0, 2.0])
    >>> offsets = np.array([0.1, -0.2, 0.05])  # each window's start is off by this much
    >>> measured = np.asarray(x0[:, None] + offsets[:, None] + 2.0 * t + 100.0 * t**2)
    >>> problem = WindowProblem(model=model, measured=measured, inputs=(x0,), local_count=1)
    >>> mapping = ParameterMap(("slope",), {"curvature": 100.0}, {"slope": 1.0})
    >>> def verdicts(values, stderr, free):
    ...     return {n: True for n in free}, {n: "identified" for n in free}
    >>> result = identify_parameters(mapping, {"slope": 1.0}, problem, None, verdicts, 50, 0.1)
    >>> result.free, result.held, result.train_outputs.shape, result.validation_outputs
    (('slope',), {}, (3, 5), None)
    """

    values: dict
    free: tuple
    held: dict
    stderr: dict
    identifiable: dict
    reasons: dict
    correlation: np.ndarray
    uncertainty: object
    passes: list
    train_outputs: np.ndarray
    validation_outputs: np.ndarray | None


def identify_parameters(mapping, guess, train, validation, verdicts, max_steps,
                        max_relative_stderr, check_held=True, progress=None, journal=None):
    """The procedure of the module docstring. `mapping` holds the free names and the fixed
    values; `guess` the initial values; `verdicts(values, stderr, free) -> (identifiable,
    reasons)`; `progress(pass, step, cost)`; `journal` a `journal.FitJournal` (every solve
    checkpointed; a rerun resumes) or None.

    Example (the stand-in problem of `WindowProblem`, every verdict positive: one pass):

    >>> import jax.numpy as jnp
    >>> from servopneu_jax.identify.parameters import ParameterMap
    >>> t = jnp.arange(1, 6) * 1e-3  # three windows of 5 samples after their starts x0
    >>> def model(values, correction, x0):
    ...     return x0 + correction[0] + values["slope"] * t + values["curvature"] * t**2
    >>> x0 = jnp.array([0.0, 1.0, 2.0])
    >>> offsets = np.array([0.1, -0.2, 0.05])  # each window's start is off by this much
    >>> measured = np.asarray(x0[:, None] + offsets[:, None] + 2.0 * t + 100.0 * t**2)
    >>> problem = WindowProblem(model=model, measured=measured, inputs=(x0,), local_count=1)
    >>> mapping = ParameterMap(("slope",), {"curvature": 100.0}, {"slope": 1.0})
    >>> def verdicts(values, stderr, free):
    ...     return {n: True for n in free}, {n: "identified" for n in free}
    >>> result = identify_parameters(mapping, {"slope": 1.0}, problem, None, verdicts, 50, 0.1)
    >>> round(result.values["slope"], 6), len(result.passes)
    (2.0, 1)
    """

    def report(stage):
        return None if progress is None else (lambda step, cost: progress(stage, step, cost))

    free = mapping.free
    values, solution, _, uncertainty = fit_windows(mapping, guess, train, max_steps, report(1),
                                                   journal)
    stderr = mapping.physical_stderr(values, uncertainty.stderr)
    identifiable, reasons = verdicts(values, stderr, free)
    passes = [pass_summary(free, solution)]
    held = {}
    kept = tuple(n for n in free if identifiable[n])
    if kept and len(kept) < len(free):
        held = {n: f"held at the initial guess {guess[n]:.6g}: in the free fit, {reasons[n]}"
                for n in free if not identifiable[n]}
        first = {n: (values[n], stderr[n]) for n in held}
        mapping = mapping.with_free(kept, dict(mapping.held, **{n: guess[n] for n in held}))
        values, solution, _, uncertainty = fit_windows(mapping, values, train, max_steps,
                                                       report(2), journal)
        stderr = mapping.physical_stderr(values, uncertainty.stderr)
        identifiable, reasons = verdicts(values, stderr, kept)
        for n in held:
            identifiable[n], reasons[n], stderr[n] = False, held[n], None
        passes.append(pass_summary(kept, solution, free_fit_value_and_stderr_of_held=first))
        free = kept
        if check_held:
            shifts = held_sensitivity(mapping, values, held, train, max_steps, journal)
            for name, (worst, label) in shifts.items():
                if worst > max_relative_stderr:
                    identifiable[name] = False
                    reasons[name] = (f"{reasons[name]}, but it moves by {100 * worst:.3g} % when "
                                     f"the held {label}: not identified independently of the "
                                     "held parameters")
            passes.append({"role": "held-parameter check (refits with each held value halved "
                                   "and doubled)",
                           "shifts": {n: {"max_relative_shift": w, "when": label}
                                      for n, (w, label) in shifts.items()}})
    # the outputs at the solution are its residuals plus the data: no further simulation
    train_outputs = np.asarray(train.measured) + solution.system.residuals
    validation_outputs = None
    if validation is not None:
        states_only = mapping.with_free((), values)
        _, checked, _, _ = fit_windows(states_only, values, validation, max_steps,
                                       journal=journal)
        validation_outputs = np.asarray(validation.measured) + checked.system.residuals
        passes.append(pass_summary((), checked, role="validation: window states only"))
    return ShootingResult(values=values, free=free, held=held, stderr=stderr,
                          identifiable=identifiable, reasons=reasons,
                          correlation=uncertainty.correlation, uncertainty=uncertainty,
                          passes=passes, train_outputs=train_outputs,
                          validation_outputs=validation_outputs)


def pooled_nrmse(predicted, measured, start):
    """(NRMSE, r.m.s. error): |predicted - measured| / |measured - start| pooled over windows;
    `start` (windows, ...) the value at each window's start (broadcast along the window).

    Example (one window moving 1 and 2 from its start, predicted 0.1 off at the end):

    >>> nrmse, rms = pooled_nrmse(np.array([[1.0, 2.1]]), np.array([[1.0, 2.0]]), np.array([[0.0]]))
    >>> round(nrmse, 4), round(rms, 4)
    (0.0447, 0.0707)
    """
    error = np.asarray(predicted) - np.asarray(measured)
    motion = np.asarray(measured) - np.asarray(start)
    norm = float(np.linalg.norm(motion))
    rms = float(np.sqrt(np.mean(np.square(error))))
    return (float(np.linalg.norm(error)) / norm if norm > 0 else float("inf")), rms



def fit_summary(train, validation, rms_key):
    """The result's `fit`: `train_nrmse`, `train_<rms_key>`, `train_fit_pct` = 100 (1 - NRMSE),
    and the same for validation; `train`, `validation` are (predicted, measured, start) for
    `pooled_nrmse`, validation None without held-out windows.

    Example:

    >>> train = (np.array([[1.0, 2.1]]), np.array([[1.0, 2.0]]), np.array([[0.0]]))
    >>> {key: round(value, 2) for key, value in fit_summary(train, None, "rms_m").items()}
    {'train_nrmse': 0.04, 'train_rms_m': 0.07, 'train_fit_pct': 95.53}
    """
    fit = {}
    for name, triple in (("train", train), ("validation", validation)):
        if triple is not None:
            nrmse, rms = pooled_nrmse(*triple)
            fit.update({f"{name}_nrmse": nrmse, f"{name}_{rms_key}": rms,
                        f"{name}_fit_pct": 100.0 * (1.0 - nrmse)})
    return fit


def result_document(result, names, guess, fixed, units, fit, settings, details):
    """The keys every trace fit's result JSON shares (issue 6: params, stderr, identifiable,
    fit, ...) for the parameters `names` of a `ShootingResult`; the caller puts what the fit
    was of (model and trace, or kind and source) in front.

    Example (on the stand-in problem of `WindowProblem`):

    >>> import jax.numpy as jnp
    >>> from servopneu_jax.identify.parameters import ParameterMap
    >>> t = jnp.arange(1, 6) * 1e-3  # three windows of 5 samples after their starts x0
    >>> def model(values, correction, x0):
    ...     return x0 + correction[0] + values["slope"] * t + values["curvature"] * t**2
    >>> x0 = jnp.array([0.0, 1.0, 2.0])
    >>> offsets = np.array([0.1, -0.2, 0.05])  # each window's start is off by this much
    >>> measured = np.asarray(x0[:, None] + offsets[:, None] + 2.0 * t + 100.0 * t**2)
    >>> problem = WindowProblem(model=model, measured=measured, inputs=(x0,), local_count=1)
    >>> mapping = ParameterMap(("slope",), {"curvature": 100.0}, {"slope": 1.0})
    >>> def verdicts(values, stderr, free):
    ...     return {n: True for n in free}, {n: "identified" for n in free}
    >>> result = identify_parameters(mapping, {"slope": 1.0}, problem, None, verdicts, 50, 0.1)
    >>> document = result_document(result, ("slope",), {"slope": 1.0}, {}, {"slope": "m/s"},
    ...                            {}, {}, {})
    >>> round(document["params"]["slope"], 6), document["identifiable"], document["units"]
    (2.0, {'slope': True}, {'slope': 'm/s'})
    """
    return {
        "params": {n: result.values[n] for n in names},
        "stderr": {n: result.stderr.get(n) for n in names},
        "identifiable": {n: result.identifiable[n] for n in names},
        "reasons": {n: result.reasons[n] for n in names},
        "held": result.held, "fixed": fixed,
        "correlation": {"names": list(result.free),
                        "matrix": np.round(result.correlation, 4).tolist()},
        "fit": fit, "initial": {n: guess[n] for n in names},
        "units": {n: units[n] for n in names}, "settings": settings, "details": details,
    }

"""Friction identification from a recorded trace: inverse-model guess, output-error refinement
by multiple shooting, Gauss-Newton uncertainty and a verdict per parameter.

The model is the mechanics of `servopneu_jax.identify.mechanics`, m a = F - F_friction -
offset, with the friction of `servopneu_jax.plant.friction` (LuGre eqs 2.7-2.10, Stribeck, or
Coulomb-viscous). The procedure:

1. Initial guess by inverse-model least squares (`inverse_model_guess`): velocity and
   acceleration from a local quadratic fit of the encoder position; on the sliding samples
   (|v| > `sliding_speed`) the steady friction map F - m a - offset = sign(v) g(v) + sigma2 v is
   linear in alpha0, alpha1, sigma2 (and m, offset when fitted) for a fixed v_s, which is
   found on a logarithmic grid. The LuGre presliding parameters (sigma0, sigma1, v_c) are not
   seen by a steady map: they start from the given guess (the plant's values by default).
2. Output-error refinement by multiple shooting (`shooting.identify_parameters`): the
   training blocks are cut into windows of `window` seconds (10 ms by default: see
   identification/README.md for why); each is simulated from its start (smoothed position
   and velocity plus a fitted correction each, the bristle deflection from the force balance,
   `initial_bristle`) and the residual is the simulated minus the measured position at every
   sample. Levenberg-Marquardt (block-arrow, `least_squares`), positive parameters through a
   bounded log (`parameters.ParameterMap`), the offset linear; Jacobians by forward-mode AD.
3. Uncertainty and verdicts (`verdicts`): Gauss-Newton standard errors, inflated for the
   residuals' autocorrelation. A parameter is identified when its relative standard error is
   at most `max_relative_stderr` (10 % by default), it has not run to its range's edge and,
   for sigma0, when the bristle deflection at breakaway, (alpha0 + alpha1) / sigma0, is at
   least the encoder resolution (below it the position record cannot see the presliding
   spring, whatever a local standard error says). Unidentified parameters are held at their
   initial guess and the others refitted; then each held one is halved and doubled, and a
   parameter that moves by more than the tolerance is not identified on its own.
4. Fit quality on the held-out windows (parameters fixed, only the windows' start states
   fitted): NRMSE = |x_sim - x| / |x - x_window_start| pooled over the windows (the error
   relative to the motion each window had to predict) and the fit index 100 (1 - NRMSE) %.
"""

import dataclasses

import jax.numpy as jnp
import numpy as np

from servopneu_jax.identify.mechanics import simulate_window
from servopneu_jax.identify.parameters import ParameterMap, relative_stderr_verdicts
from servopneu_jax.identify.shooting import (
    ShootingResult,
    WindowProblem,
    fit_summary,
    identify_parameters,
    result_document,
)
from servopneu_jax.identify.traces import (
    driving_force,
    estimate_resolution,
    local_quadratic_fit,
    metadata_float,
    split_windows,
)
from servopneu_jax.io.errors import InputError
from servopneu_jax.plant.friction import stribeck_level
from servopneu_jax.plant.params import Friction

#: friction parameters of each model (the names of the result JSON)
MODEL_PARAMETERS = {
    "lugre": ("alpha0", "alpha1", "v_s", "sigma0", "sigma1", "v_c", "sigma2"),
    "stribeck": ("alpha0", "alpha1", "v_s", "sigma2"),
    "coulomb-viscous": ("alpha0", "sigma2"),
}
#: parameters fitted on a linear scale (every other one is positive: fitted as a log)
LINEAR_PARAMETERS = ("offset",)
UNITS = {"alpha0": "N", "alpha1": "N", "v_s": "m/s", "sigma0": "N/m", "sigma1": "N s/m",
         "v_c": "m/s", "sigma2": "N s/m", "mass": "kg", "offset": "N"}
#: the logarithmic grid of the inverse model's Stribeck velocity [m/s]
STRIBECK_GRID = np.geomspace(2e-4, 0.2, 61)


@dataclasses.dataclass(frozen=True)
class FrictionSettings:
    """Options of a friction fit (the CLI's flags).

    **Fields:** `model`; `mass` [kg], the known moving mass (None when fitted); `fit_mass`;
    `fit_offset`; `window` [s] of each shooting window; `validation_every`,
    `validation_block` [s] (see `traces.validation_mask`); `substeps` of the mechanics per
    sample; `pressure_lowpass_hz` (None: the trace's metadata, else none; 0: none);
    `force_smoothing` half-width [samples] of the zero-phase smoothing of the force (0: none);
    `encoder_resolution` [m] (None: the metadata, else the smallest position step in the
    trace); `init` 'inverse' (step 1 of the module docstring) or 'given' (start from the given
    guess); `sliding_speed` [m/s] of the inverse model; `max_relative_stderr` of the verdict;
    `max_steps` of Levenberg-Marquardt; `check_held`: refit with each held parameter halved
    and doubled (`shooting.held_sensitivity`).

    Example (the mass is either known or fitted, never both):

    >>> FrictionSettings(mass=4.0).window, FrictionSettings(fit_mass=True).fitted_names()[-1]
    (0.01, 'mass')
    >>> FrictionSettings()
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: give exactly one of --mass KG and --fit-mass
    """

    model: str = "lugre"
    mass: float | None = None
    fit_mass: bool = False
    fit_offset: bool = False
    window: float = 0.01
    validation_every: int = 4
    validation_block: float = 1.0
    substeps: int = 10
    pressure_lowpass_hz: float | None = None
    force_smoothing: int = 3
    encoder_resolution: float | None = None
    init: str = "inverse"
    sliding_speed: float = 5e-4
    max_relative_stderr: float = 0.1
    max_steps: int = 200
    check_held: bool = True

    def __post_init__(self):
        if self.model not in MODEL_PARAMETERS:
            raise InputError(f"unknown friction model {self.model!r}; expected one of "
                             f"{', '.join(MODEL_PARAMETERS)}")
        if self.fit_mass == (self.mass is not None):
            raise InputError("give exactly one of --mass KG and --fit-mass")
        if self.mass is not None and not (np.isfinite(self.mass) and self.mass > 0):
            raise InputError(f"--mass must be a positive number of kg, got {self.mass}")
        if self.init not in ("inverse", "given"):
            raise InputError(f"--init must be 'inverse' or 'given', got {self.init!r}")
        if not 1 <= self.substeps <= 100:
            raise InputError(f"--substeps must lie in 1..100, got {self.substeps}")
        if not 0 < self.max_relative_stderr <= 10:
            raise InputError("--max-relative-stderr must lie in (0, 10]")
        if not 0 <= self.force_smoothing <= 50:
            raise InputError(f"--force-smoothing must lie in 0..50 samples, got "
                             f"{self.force_smoothing}")
        if not (np.isfinite(self.window) and 0 < self.window <= 10):
            raise InputError(f"--window must lie in (0, 10] s, got {self.window}")
        if self.max_steps < 1:
            raise InputError(f"--max-steps must be at least 1, got {self.max_steps}")

    def fitted_names(self):
        """The names fitted in the first pass, in the result's order.

        Example:

        >>> FrictionSettings(model="stribeck", mass=4.0, fit_offset=True).fitted_names()
        ('alpha0', 'alpha1', 'v_s', 'sigma2', 'offset')
        """
        return MODEL_PARAMETERS[self.model] + (("mass",) if self.fit_mass else ()) + (
            ("offset",) if self.fit_offset else ())


def friction_from_values(values, model):
    """A `Friction` for `model` from a name -> value mapping (absent LuGre terms: inert).

    Example (Coulomb and viscous only: no Stribeck excess, no bristle damping):

    >>> friction = friction_from_values({"alpha0": 20.0, "sigma2": 60.0}, "coulomb-viscous")
    >>> float(friction.alpha0), float(friction.alpha1), float(friction.sigma1), friction.model
    (20.0, 0.0, 0.0, 'coulomb-viscous')
    """
    def get(name, inert):
        return jnp.asarray(values.get(name, inert), dtype=float)

    return Friction(alpha0=get("alpha0", 0.0), alpha1=get("alpha1", 0.0), v_s=get("v_s", 1.0),
                    sigma0=get("sigma0", 1.0), sigma1=get("sigma1", 0.0), v_c=get("v_c", 1.0),
                    sigma2=get("sigma2", 0.0), k_a=jnp.asarray(0.0), model=model)


def initial_bristle(v0, a0, F0, friction, m, offset):
    """Bristle deflection z0 [m] at a window's start, from the measured force balance.

    sigma0 z + sigma2 v = F - m a - offset with dz/dt ~ 0, clipped to the sliding steady state
    |z| <= g(v) / sigma0 (eq 2.7). Zero for the static models.

    Example (at rest under 10 N the bristles carry it: z = 10 N / sigma0; under 100 N they
    are clipped to the breakaway deflection (alpha0 + alpha1) / sigma0):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> friction = thesis_params().friction
    >>> [round(float(initial_bristle(0.0, 0.0, F, friction, 4.0, 0.0) * friction.sigma0), 3)
    ...  for F in (10.0, 100.0)]
    [10.0, 38.48]
    """
    if friction.model != "lugre":
        return jnp.zeros_like(v0)
    bound = stribeck_level(v0, friction) / friction.sigma0
    z = (F0 - m * a0 - offset - friction.sigma2 * v0) / friction.sigma0
    return jnp.clip(z, -bound, bound)


@dataclasses.dataclass(frozen=True, eq=False)
class ShootingData:
    """The windows' measured samples: `x`, `force`, shape (windows, length + 1); the restart
    state `x0`, `v0`, `a0`, `F0`, shape (windows,); `starts` (sample index of each window).

    Example (two windows of 3 samples, the start state from the smoothed signals):

    >>> x = np.arange(10.0)
    >>> data = shooting_data(x, 2 * x, np.ones(10), np.zeros(10), x, np.array([0, 5]), 3)
    >>> data.x.tolist(), data.F0.tolist()
    ([[0.0, 1.0, 2.0, 3.0], [5.0, 6.0, 7.0, 8.0]], [0.0, 10.0])
    """

    starts: np.ndarray
    x: np.ndarray
    force: np.ndarray
    x0: np.ndarray
    v0: np.ndarray
    a0: np.ndarray
    F0: np.ndarray


def shooting_data(x, force, v, a, x_smooth, starts, length):
    """`ShootingData`: each window's positions and forces, and its start x0, v0, a0, F0.

    Example:

    >>> x = np.arange(10.0)
    >>> data = shooting_data(x, 2 * x, np.ones(10), np.zeros(10), x, np.array([0, 5]), 3)
    >>> data.force.shape, data.x0.tolist(), data.v0.tolist()
    ((2, 4), [0.0, 5.0], [1.0, 1.0])
    """
    index = starts[:, None] + np.arange(length + 1)[None, :]
    return ShootingData(starts=starts, x=x[index], force=force[index], x0=x_smooth[starts], v0=v[starts],
                        a0=a[starts], F0=force[starts])


#: units of the per-window initial-state corrections (x0 [m], v0 [m/s]) in the fit vector
STATE_UNITS = np.array([1e-6, 1e-3])


def _window_positions(values, correction, x0, v0, a0, F0, force, model, sample_time, substeps):
    """One window's simulated positions from its corrected initial state (x0, v0 + correction,
    bristle from the force balance)."""
    friction = friction_from_values(values, model)
    m, offset = values["mass"], values.get("offset", jnp.asarray(0.0))
    x0 = x0 + STATE_UNITS[0] * correction[0]
    v0 = v0 + STATE_UNITS[1] * correction[1]
    z0 = initial_bristle(v0, a0, F0, friction, m, offset)
    return simulate_window(x0, v0, z0, force, friction, m, offset, sample_time, substeps)


def inverse_model_guess(v, a, force, use, model, mass, fit_mass, fit_offset, sliding_speed):
    """Static parameters (and mass, offset) by linear least squares on the sliding samples.

    Example (force = 20 sign(v) + 60 v + 4 a exactly: the Coulomb-viscous model is recovered):

    >>> rng = np.random.default_rng(0)
    >>> v, a = rng.uniform(-0.1, 0.1, 500), rng.uniform(-1.0, 1.0, 500)
    >>> force = 20.0 * np.sign(v) + 60.0 * v + 4.0 * a
    >>> guess = inverse_model_guess(v, a, force, np.ones(500, bool), "coulomb-viscous", 4.0,
    ...                             False, False, 5e-4)
    >>> {name: round(value, 6) for name, value in guess.items()}
    {'alpha0': 20.0, 'sigma2': 60.0}
    """
    sliding = use & (np.abs(v) > sliding_speed)
    if np.count_nonzero(sliding) < 50:
        raise InputError(f"the trace slides (|v| > {1e3 * sliding_speed:g} mm/s) in only "
                         f"{np.count_nonzero(sliding)} training samples: too little motion to "
                         "identify friction")
    v, a, y, s = v[sliding], a[sliding], force[sliding], np.sign(v[sliding])
    if not fit_mass:
        y = y - mass * a
    base = [s, v] + ([a] if fit_mass else []) + ([np.ones_like(v)] if fit_offset else [])
    names = ["alpha0", "sigma2"] + (["mass"] if fit_mass else []) + (
        ["offset"] if fit_offset else [])
    grid = STRIBECK_GRID if model != "coulomb-viscous" else [None]
    best = None
    for v_s in grid:
        columns = base + ([s * np.exp(-np.square(v / v_s))] if v_s is not None else [])
        design = np.stack(columns, axis=1)
        coefficients, *_ = np.linalg.lstsq(design, y, rcond=None)
        rss = float(np.sum(np.square(design @ coefficients - y)))
        if best is None or rss < best[0]:
            best = (rss, coefficients, v_s)
    _, coefficients, v_s = best
    guess = dict(zip(names, coefficients))
    if v_s is not None:
        guess["alpha1"], guess["v_s"] = coefficients[-1], v_s
    for name in ("alpha0", "alpha1", "sigma2", "mass"):  # a positive start for the log fit
        if name in guess and not guess[name] > 0:
            guess[name] = 1e-3 * max(abs(guess.get("alpha0", 1.0)), 1.0)
    return {k: float(v) for k, v in guess.items()}


def verdicts(values, stderr, free, settings, resolution, scales):
    """identifiable (bool) and a reason per free parameter (module docstring, step 3).

    Example (a bristle stiffness whose breakaway deflection, 38 N / 1e8 N/m = 0.38 um, is
    below a 1-um encoder cannot be seen, whatever its standard error):

    >>> values = {"alpha0": 20.0, "alpha1": 18.0, "sigma0": 1e8}
    >>> identifiable, reasons = verdicts(values, {"alpha0": 0.1, "alpha1": 0.1, "sigma0": 1e6},
    ...                                  ("alpha0", "sigma0"), FrictionSettings(mass=4.0), 1e-6,
    ...                                  {"alpha0": 20.0, "sigma0": 1e8})
    >>> identifiable
    {'alpha0': True, 'sigma0': False}
    """
    identifiable, reasons = relative_stderr_verdicts(
        values, stderr, free, settings.max_relative_stderr, scales, LINEAR_PARAMETERS)
    if "sigma0" in free and resolution > 0:
        deflection = (values["alpha0"] + values["alpha1"]) / values["sigma0"]
        if deflection < resolution:
            identifiable["sigma0"] = False
            reasons["sigma0"] = (
                f"the bristle deflection at breakaway, (alpha0 + alpha1) / sigma0 = "
                f"{1e6 * deflection:.3g} um, is below the encoder resolution "
                f"{1e6 * resolution:.3g} um: the position record cannot see it")
    return identifiable, reasons


@dataclasses.dataclass(frozen=True, eq=False)
class FrictionFit:
    """The result: `result` (`shooting.ShootingResult`: values, verdicts, standard errors, the
    windows' simulated positions), `fit` (NRMSE etc.), `initial` (the guess), `settings`,
    `details` (iterations, timings, residual statistics), the measured windows (`train`,
    `validation`) and the trace's preprocessed `samples` (t, v, a, force, held_out), for the
    report.

    Example (a Coulomb-viscous actuator, 4 s of force-driven motion):

    >>> import pathlib, tempfile
    >>> from servopneu_jax.identify.excitation import force_driven_trace
    >>> from servopneu_jax.identify.traces import load_trace
    >>> from servopneu_jax.io.trace_csv import write_trace_csv
    >>> from servopneu_jax.plant.params import thesis_params
    >>> columns, metadata = force_driven_trace({"alpha0": 20.0, "sigma2": 60.0}, 4.0,
    ...                                        duration=4.0, model="coulomb-viscous")
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "actuator.csv"
    >>> write_trace_csv(path, columns, metadata)
    >>> settings = FrictionSettings(model="coulomb-viscous", mass=4.0, check_held=False)
    >>> fit = fit_friction(load_trace(path), thesis_params(), settings)
    >>> sorted(fit.fit)[:2], len(fit.train.starts) > 10
    (['train_fit_pct', 'train_nrmse'], True)
    """

    result: ShootingResult
    fit: dict
    initial: dict
    settings: FrictionSettings
    details: dict
    train: ShootingData
    validation: ShootingData | None
    samples: dict

    def to_json(self, trace_path):
        """The result JSON (keys of issue 6): params, stderr, identifiable, fit, and context.

        Example:

        >>> import pathlib, tempfile
        >>> from servopneu_jax.identify.excitation import force_driven_trace
        >>> from servopneu_jax.identify.traces import load_trace
        >>> from servopneu_jax.io.trace_csv import write_trace_csv
        >>> from servopneu_jax.plant.params import thesis_params
        >>> columns, metadata = force_driven_trace({"alpha0": 20.0, "sigma2": 60.0}, 4.0,
        ...                                        duration=4.0, model="coulomb-viscous")
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "actuator.csv"
        >>> write_trace_csv(path, columns, metadata)
        >>> settings = FrictionSettings(model="coulomb-viscous", mass=4.0, check_held=False)
        >>> fit = fit_friction(load_trace(path), thesis_params(), settings)
        >>> document = fit.to_json(path)
        >>> document["model"], document["identifiable"]
        ('coulomb-viscous', {'alpha0': True, 'sigma2': True})
        """
        names = self.settings.fitted_names()
        fixed = {} if self.settings.fit_mass else {"mass": self.settings.mass}
        return {"model": self.settings.model, "trace": str(trace_path),
                **result_document(self.result, names, self.initial, fixed, UNITS, self.fit,
                                  dataclasses.asdict(self.settings), self.details)}


def window_problem(data, settings, sample_time):
    """The `shooting.WindowProblem` of the windows in `data`: positions after each start.

    Example (the measured positions exclude each window's start sample):

    >>> x = np.arange(10.0) * 1e-6
    >>> data = shooting_data(x, np.zeros(10), np.zeros(10), np.zeros(10), x, np.array([0, 5]), 3)
    >>> problem = window_problem(data, FrictionSettings(mass=4.0), 1e-3)
    >>> problem.measured.shape
    (2, 3)
    """
    def model(values, correction, x0, v0, a0, F0, force):
        return _window_positions(values, correction, x0, v0, a0, F0, force, settings.model,
                                 sample_time, settings.substeps)[1:]

    return WindowProblem(model=model, measured=data.x[:, 1:],
                         inputs=(data.x0, data.v0, data.a0, data.F0, data.force))


def check_trace_for_friction(trace, params):
    """Refuse what the mechanics model cannot fit: a pneumatic trace that reaches an end stop.

    Example:

    >>> import types
    >>> from servopneu_jax.plant.params import thesis_params
    >>> trace = types.SimpleNamespace(p_A=np.zeros(3), x=np.array([0.0, 0.1, 0.2]), path="rig.csv")
    >>> check_trace_for_friction(trace, thesis_params())
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: rig.csv: the position reaches an end stop (|x| >= 0.1999 m); cut the trace before the stop
    """
    if trace.p_A is not None:
        half = 0.5 * float(params.geometry.l)
        if np.max(np.abs(trace.x)) >= half - 1e-4:
            raise InputError(f"{trace.path}: the position reaches an end stop (|x| >= "
                             f"{half - 1e-4:g} m); cut the trace before the stop")


def fit_friction(trace, params, settings, initial=None, progress=None, journal=None):
    """Identify the friction (and mass, offset) from a `RecordedTrace`; returns `FrictionFit`.

    **Arguments:** `trace`; `params` (`PlantParams`: the geometry for pressure traces, and the
    default initial guess of the friction parameters); `settings` (`FrictionSettings`);
    `initial` name -> value overriding the guess; `progress(pass, step, cost)`; `journal` a
    `journal.FitJournal` (checkpoint after every solver step; a rerun resumes) or None.

    Example (a simulated Coulomb-viscous actuator at 4 kg: 20 N and 60 N s/m come back):

    >>> import pathlib, tempfile
    >>> from servopneu_jax.identify.excitation import force_driven_trace
    >>> from servopneu_jax.identify.traces import load_trace
    >>> from servopneu_jax.io.trace_csv import write_trace_csv
    >>> from servopneu_jax.plant.params import thesis_params
    >>> columns, metadata = force_driven_trace({"alpha0": 20.0, "sigma2": 60.0}, 4.0,
    ...                                        duration=4.0, model="coulomb-viscous")
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "actuator.csv"
    >>> write_trace_csv(path, columns, metadata)
    >>> settings = FrictionSettings(model="coulomb-viscous", mass=4.0, check_held=False)
    >>> fit = fit_friction(load_trace(path), thesis_params(), settings)
    >>> {name: round(float(value), 1) for name, value in fit.result.values.items()}
    {'mass': 4.0, 'offset': 0.0, 'alpha0': 20.0, 'sigma2': 59.9}
    """
    check_trace_for_friction(trace, params)
    T = trace.sample_time
    lowpass = settings.pressure_lowpass_hz
    if lowpass is None:
        lowpass = metadata_float(trace, "pressure_lowpass_hz", 0.0, low=0.0, high=1e5)
    resolution = settings.encoder_resolution
    if resolution is None:
        resolution = metadata_float(trace, "encoder_resolution_m", None, low=0.0, high=1.0)
        if resolution is None:
            resolution = estimate_resolution(trace.x)
    force = driving_force(trace, params, lowpass)
    if settings.force_smoothing:
        force = local_quadratic_fit(force, T, settings.force_smoothing)[0]
    smooth, v, a = local_quadratic_fit(trace.x, T)
    held_out, train, validation = split_windows(
        trace, settings, lambda starts, length: shooting_data(trace.x, force, v, a, smooth,
                                                             starts, length))

    guess = {n: float(getattr(params.friction, n)) for n in MODEL_PARAMETERS[settings.model]}
    guess["mass"] = settings.mass if settings.mass is not None else float(params.m)
    guess["offset"] = 0.0
    guess.update(initial or {})
    if settings.init == "inverse":
        guess.update(inverse_model_guess(v, a, force, ~held_out, settings.model, guess["mass"],
                                         settings.fit_mass, settings.fit_offset,
                                         settings.sliding_speed))
    if not settings.fit_offset:
        guess["offset"] = 0.0
    for name in settings.fitted_names():
        if name not in LINEAR_PARAMETERS and not (np.isfinite(guess[name]) and guess[name] > 0):
            raise InputError(f"the initial guess of {name} must be positive, got {guess[name]}")
    scales = {n: (abs(guess[n]) if n not in LINEAR_PARAMETERS else 1.0)
              for n in settings.fitted_names()}
    fixed = {"mass": guess["mass"]} if not settings.fit_mass else {}
    if not settings.fit_offset:
        fixed["offset"] = 0.0

    mapping = ParameterMap(settings.fitted_names(), fixed, scales, LINEAR_PARAMETERS)
    result = identify_parameters(
        mapping, guess, window_problem(train, settings, T),
        None if validation is None else window_problem(validation, settings, T),
        lambda values, stderr, free: verdicts(values, stderr, free, settings, resolution, scales),
        settings.max_steps, settings.max_relative_stderr, settings.check_held, progress,
        journal)
    fit = fit_summary(
        (result.train_outputs, train.x[:, 1:], train.x[:, :1]),
        None if validation is None else (result.validation_outputs, validation.x[:, 1:],
                                         validation.x[:, :1]), "rms_m")
    uncertainty = result.uncertainty
    details = {
        "passes": result.passes, "windows_train": int(train.x.shape[0]),
        "windows_validation": 0 if validation is None else int(validation.x.shape[0]),
        "window_samples": train.x.shape[1] - 1, "sample_time_s": T,
        "encoder_resolution_m": resolution, "pressure_lowpass_hz": lowpass,
        "residual_rho": uncertainty.rho, "stderr_inflation": uncertainty.inflation,
        "residual_rms_m": float(np.sqrt(uncertainty.s2)),
    }
    return FrictionFit(result=result, fit=fit, initial=guess, settings=settings,
                       details=details, train=train, validation=validation,
                       samples={"t": trace.t, "v": v, "a": a, "force": force,
                                "held_out": held_out})

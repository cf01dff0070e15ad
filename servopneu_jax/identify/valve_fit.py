"""Valve identification: the characteristic C(u) of both restrictions from recorded traces, and
the calibration to the thesis's steady-state tables, through one API.

From a trace (`fit_valve_trace`): the chamber mass and energy balances (the plant's
`chamber_rates`, full or reduced model) are driven by the measured position (volumes and
their rates from the encoder's local quadratic fit) and the valve commands (held over each
sample), and the simulated chamber pressures are compared with the measured ones (the DAQ's
low-pass undone). Multiple shooting as for friction (`shooting.identify_parameters`): windows
of `window` seconds (0.1 s by default) restart from the measured pressures and the polytropic
temperatures of those pressures (eq 2.43), each corrected by four fitted numbers (the energy
model's temperature is not measured: starting from the polytropic one alone left 728 Pa
r.m.s. of model error on the rig trace; identification/README.md).
Both valves are the same model (Table 2.1), so one characteristic is fitted for both.

From the tables (`fit_valve_tables`): the residuals of `valve_calibration` (Tables 2.4-2.6,
2.8, the ISO 6358 nominal flow), solved by the same Levenberg-Marquardt with the same
uncertainty and verdicts, and reported in the same JSON shape.

Parameters (per restriction i = 1 supply, 2 exhaust; `plant.valve`): C{i}_leak, kappa{i},
u{i}_edge, C{i}_gain, C{i}_max. The corner widths w{i} and critical ratios b{i} are held.
"""

import dataclasses

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax.identify.least_squares import gauss_newton_uncertainty, levenberg_marquardt
from servopneu_jax.identify.parameters import ParameterMap, relative_stderr_verdicts
from servopneu_jax.identify.shooting import (
    WindowProblem,
    fit_summary,
    identify_parameters,
    result_document,
)
from servopneu_jax.identify.traces import (
    local_quadratic_fit,
    metadata_float,
    split_windows,
    undo_pressure_lowpass,
)
from servopneu_jax.io.errors import InputError
from servopneu_jax.plant.chambers import polytropic_temperature
from servopneu_jax.plant.models import PlantState, get_model

FIELD_OF_KEY = {"C{i}_leak": "C_leak", "kappa{i}": "leak_slope", "u{i}_edge": "u_edge",
                "C{i}_gain": "C_gain", "C{i}_max": "C_max"}
VALVE_PARAMETERS = tuple(key.format(i=i) for i in (1, 2) for key in FIELD_OF_KEY)
LINEAR_PARAMETERS = ("u1_edge", "u2_edge")
UNITS = {name: unit for i in (1, 2) for name, unit in (
    (f"C{i}_leak", "m^3/(Pa s)"), (f"kappa{i}", "1/V"), (f"u{i}_edge", "V"),
    (f"C{i}_gain", "m^3/(Pa s V)"), (f"C{i}_max", "m^3/(Pa s)"))}
PRESSURE_UNIT = 1e3  # [Pa]: residuals and window corrections in kPa


def valve_values(valve):
    """The fitted fields of a `ValveCharacteristic` as name -> float.

    Example (5 fitted fields per restriction):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> values = valve_values(thesis_params().valve)
    >>> len(values), sorted(values)[:3]
    (10, ['C1_gain', 'C1_leak', 'C1_max'])
    """
    values = {}
    for i, restriction in ((1, valve.supply), (2, valve.exhaust)):
        for key, field in FIELD_OF_KEY.items():
            values[key.format(i=i)] = float(getattr(restriction, field))
    return values


def valve_with_values(valve, values):
    """`valve` with the fields named in `values` replaced (names of `VALVE_PARAMETERS`).

    Example (the supply edge moved to 6.5 V, the rest kept):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> valve = thesis_params().valve
    >>> moved = valve_with_values(valve, {"u1_edge": 6.5})
    >>> float(moved.supply.u_edge), float(moved.exhaust.u_edge) == float(valve.exhaust.u_edge)
    (6.5, True)
    """
    restrictions = []
    for i, restriction in ((1, valve.supply), (2, valve.exhaust)):
        fields = [(field, values[key.format(i=i)]) for key, field in FIELD_OF_KEY.items()
                  if key.format(i=i) in values]
        if fields:
            restriction = eqx.tree_at(
                lambda r: tuple(getattr(r, f) for f, _ in fields), restriction,
                tuple(jnp.asarray(v, dtype=float) for _, v in fields))
        restrictions.append(restriction)
    return dataclasses.replace(valve, supply=restrictions[0], exhaust=restrictions[1])


@dataclasses.dataclass(frozen=True)
class ValveSettings:
    """Options of a valve fit from a trace: `model` ('full' energy or 'reduced' polytropic);
    `window` [s]; `validation_every`, `validation_block` [s] (see `traces.validation_mask`);
    `substeps` per sample; `pressure_lowpass_hz` (None: the trace's metadata); `fitted` names;
    `max_relative_stderr`, `max_steps`, `check_held` (as for friction).

    Example:

    >>> ValveSettings(fitted=("u1_edge", "u2_edge")).window
    0.1
    >>> ValveSettings(fitted=("u3_edge",))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: --fit names unknown valve parameter(s) u3_edge; ...
    """

    model: str = "full"
    window: float = 0.1
    validation_every: int = 4
    validation_block: float = 1.0
    substeps: int = 10
    pressure_lowpass_hz: float | None = None
    fitted: tuple = VALVE_PARAMETERS
    max_relative_stderr: float = 0.1
    max_steps: int = 200
    check_held: bool = True

    def __post_init__(self):
        if self.model not in ("full", "reduced"):
            raise InputError(f"--model must be 'full' or 'reduced', got {self.model!r}")
        unknown = sorted(set(self.fitted) - set(VALVE_PARAMETERS))
        if unknown or not self.fitted:
            raise InputError(f"--fit names unknown valve parameter(s) {', '.join(unknown)}; "
                             f"known: {', '.join(VALVE_PARAMETERS)}")
        if not 1 <= self.substeps <= 100:
            raise InputError(f"--substeps must lie in 1..100, got {self.substeps}")
        if not 0 < self.max_relative_stderr <= 10:
            raise InputError("--max-relative-stderr must lie in (0, 10]")
        if not (np.isfinite(self.window) and 0 < self.window <= 10):
            raise InputError(f"--window must lie in (0, 10] s, got {self.window}")
        if self.max_steps < 1:
            raise InputError(f"--max-steps must be at least 1, got {self.max_steps}")


def chamber_window(values, correction, p0, x, v, u_A, u_B, params, model, sample_time,
                   substeps):
    """Chamber pressures [Pa], shape (n, 2), after each of the window's n samples.

    Heun's method on the model's chamber rates with the position and velocity linear between
    the samples and the commands held; the start is the measured pressures plus `correction`
    [0:2] [kPa], the start temperatures the polytropic ones of those pressures plus
    `correction` [2:4] [K] (the energy model's temperature is not measured; the reduced
    model's temperatures are algebraic, so there these two corrections have no effect).

    Example (10 ms at mid-stroke, the piston held, valve A opened to 6 V from 2.75 bar:
    chamber A fills by about 0.02 bar, chamber B stays):

    >>> from servopneu_jax.plant.models import FullModel
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> pressures = chamber_window(valve_values(params.valve), jnp.zeros(4),
    ...                            jnp.array([2.75e5, 3.01e5]), jnp.zeros(11), jnp.zeros(11),
    ...                            jnp.full(10, 6.0), jnp.full(10, 4.428), params, FullModel(),
    ...                            1e-3, 10)
    >>> pressures.shape, bool(pressures[-1, 0] > 2.76e5), abs(float(pressures[-1, 1]) - 3.01e5) < 1e3
    ((10, 2), True, True)
    """
    plant = dataclasses.replace(params, valve=valve_with_values(params.valve, values))
    air, h = plant.air, sample_time / substeps
    p_A, p_B = p0[0] + PRESSURE_UNIT * correction[0], p0[1] + PRESSURE_UNIT * correction[1]
    start = (p_A, p_B, polytropic_temperature(p_A, air.p_A0, air) + correction[2],
             polytropic_temperature(p_B, air.p_B0, air) + correction[3])
    fractions = jnp.arange(substeps + 1) / substeps

    def rates(chambers, x_now, v_now, commands):
        state = PlantState(x=x_now, v=v_now, p_A=chambers[0], p_B=chambers[1],
                           T_A=chambers[2], T_B=chambers[3], z=jnp.zeros_like(x_now))
        return model.chamber_rates(state, commands[0], commands[1], plant)

    def sample(chambers, inputs):
        x_a, x_b, v_a, v_b, commands = inputs
        xs, vs = x_a + (x_b - x_a) * fractions, v_a + (v_b - v_a) * fractions

        def substep(i, c):
            r0 = rates(c, xs[i], vs[i], commands)
            predicted = tuple(ci + h * ri for ci, ri in zip(c, r0))
            r1 = rates(predicted, xs[i + 1], vs[i + 1], commands)
            return tuple(ci + 0.5 * h * (a + b) for ci, a, b in zip(c, r0, r1))

        chambers = jax.lax.fori_loop(0, substeps, substep, chambers)
        return chambers, jnp.stack([chambers[0], chambers[1]])

    _, pressures = jax.lax.scan(sample, start, (x[:-1], x[1:], v[:-1], v[1:],
                                                jnp.stack([u_A, u_B], axis=1)))
    return pressures


@dataclasses.dataclass(frozen=True, eq=False)
class ValveWindows:
    """Measured windows: `starts`; `p` (windows, n + 1, 2) chamber pressures [Pa]; `x`, `v`
    (windows, n + 1); `u_A`, `u_B` (windows, n).

    Example (two windows of 5 samples, in kPa for the solver):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> windows = ValveWindows(starts=np.array([0, 5]), p=np.full((2, 6, 2), 3e5),
    ...                        x=np.zeros((2, 6)), v=np.zeros((2, 6)), u_A=np.full((2, 5), 4.4),
    ...                        u_B=np.full((2, 5), 4.428))
    >>> problem = windows.problem(thesis_params(), ValveSettings(), 1e-3)
    >>> problem.measured.shape, float(problem.measured[0, 0]), problem.local_count
    ((2, 10), 300.0, 4)
    """

    starts: np.ndarray
    p: np.ndarray
    x: np.ndarray
    v: np.ndarray
    u_A: np.ndarray
    u_B: np.ndarray

    def problem(self, params, settings, sample_time):
        """The `WindowProblem` of these windows (chamber pressures predicted from the valve
        values).

        Example (the model predicts a window's pressures, flattened, in kPa):

        >>> from servopneu_jax.plant.params import thesis_params
        >>> params = thesis_params()
        >>> windows = ValveWindows(starts=np.array([0]), p=np.full((1, 6, 2), 3e5),
        ...                        x=np.zeros((1, 6)), v=np.zeros((1, 6)),
        ...                        u_A=np.full((1, 5), 4.4), u_B=np.full((1, 5), 4.428))
        >>> problem = windows.problem(params, ValveSettings(), 1e-3)
        >>> inputs = [a[0] for a in problem.inputs]
        >>> problem.model(valve_values(params.valve), jnp.zeros(4), *inputs).shape
        (10,)
        """
        model = get_model(settings.model)

        def window(values, correction, p0, x, v, u_A, u_B):
            pressures = chamber_window(values, correction, p0, x, v, u_A, u_B, params, model,
                                       sample_time, settings.substeps)
            return pressures.ravel() / PRESSURE_UNIT

        return WindowProblem(model=window, measured=self.p[:, 1:].reshape(len(self.starts), -1)
                             / PRESSURE_UNIT, inputs=(self.p[:, 0], self.x, self.v, self.u_A,
                                                      self.u_B), local_count=4)


def _windows(p, x, v, u_A, u_B, starts, length):
    index = starts[:, None] + np.arange(length + 1)[None, :]
    return ValveWindows(starts=starts, p=p[index], x=x[index], v=v[index],
                        u_A=u_A[index[:, :-1]], u_B=u_B[index[:, :-1]])


def fit_valve_trace(trace, params, settings, initial=None, progress=None, journal=None):
    """Identify the valve characteristic from a trace with x, pA, pB, uA, uB; returns the
    result document (`shooting.result_document` behind kind and source) and the
    `ShootingResult`. `journal`: a `journal.FitJournal` (checkpoints, resume) or None."""
    if trace.p_A is None or trace.u_A is None:
        raise InputError(f"{trace.path}: valve identification needs the chamber pressures "
                         "(pA_*, pB_*) and the commands (uA_V, uB_V)")
    half = 0.5 * float(params.geometry.l)
    if np.max(np.abs(trace.x)) > half:
        raise InputError(f"{trace.path}: the position leaves the stroke [{-half:g}, {half:g}] m "
                         "of the plant geometry (--params)")
    T = trace.sample_time
    lowpass = settings.pressure_lowpass_hz
    if lowpass is None:
        lowpass = metadata_float(trace, "pressure_lowpass_hz", 0.0, low=0.0, high=1e5)
    p = np.stack([trace.p_A, trace.p_B], axis=1)
    if lowpass:
        p = np.stack([undo_pressure_lowpass(p[:, k], lowpass, T) for k in (0, 1)], axis=1)
    if np.any(trace.u_A < 0) or np.any(trace.u_A > 10) or np.any(trace.u_B < 0) or np.any(
            trace.u_B > 10):
        raise InputError(f"{trace.path}: valve commands outside 0-10 V")
    _, v, _ = local_quadratic_fit(trace.x, T)
    _, train, validation = split_windows(
        trace, settings, lambda starts, length: _windows(p, trace.x, v, trace.u_A, trace.u_B,
                                                        starts, length))
    guess = dict(valve_values(params.valve), **(initial or {}))
    for name, value in guess.items():
        if name not in LINEAR_PARAMETERS and not value > 0:
            raise InputError(f"the initial guess of {name} must be positive, got {value}")
    scales = {n: (abs(guess[n]) if n not in LINEAR_PARAMETERS else 1.0) for n in guess}
    fixed = {n: guess[n] for n in VALVE_PARAMETERS if n not in settings.fitted}
    mapping = ParameterMap(settings.fitted, fixed, scales, LINEAR_PARAMETERS)
    result = identify_parameters(
        mapping, guess, train.problem(params, settings, T),
        None if validation is None else validation.problem(params, settings, T),
        lambda values, stderr, free: relative_stderr_verdicts(
            values, stderr, free, settings.max_relative_stderr, scales, LINEAR_PARAMETERS),
        settings.max_steps, settings.max_relative_stderr, settings.check_held, progress,
        journal)
    def pressure_fit(data, outputs):
        predicted = np.asarray(outputs).reshape(data.p[:, 1:].shape) * PRESSURE_UNIT
        return predicted, data.p[:, 1:], data.p[:, :1]

    fit = fit_summary(pressure_fit(train, result.train_outputs),
                      None if validation is None else pressure_fit(
                          validation, result.validation_outputs), "rms_Pa")
    details = {"passes": result.passes, "windows_train": len(train.starts),
               "windows_validation": 0 if validation is None else len(validation.starts),
               "window_samples": train.x.shape[1] - 1, "sample_time_s": T, "pressure_lowpass_hz": lowpass,
               "residual_rho": result.uncertainty.rho,
               "stderr_inflation": result.uncertainty.inflation,
               "residual_rms_Pa": float(PRESSURE_UNIT * np.sqrt(result.uncertainty.s2))}
    document = {"kind": "valve-trace", "source": str(trace.path),
                **result_document(result, settings.fitted, guess, fixed, UNITS, fit,
                                  dataclasses.asdict(settings), details)}
    return document, result


def fit_valve_tables(params, targets, weights, initial=None, max_relative_stderr=0.1,
                     max_steps=200):
    """The calibration of `valve_calibration` (thesis tables) through this module's solver,
    uncertainty and verdicts, from `params.valve` (the shipped calibration by default) or the
    `initial` values; returns the result document (as `fit_valve_trace`)."""
    from servopneu_jax.identify.valve_calibration import calibration_residuals_of_valve

    guess = dict(valve_values(params.valve), **(initial or {}))
    scales = {n: (abs(guess[n]) if n not in LINEAR_PARAMETERS else 1.0) for n in guess}
    mapping = ParameterMap(VALVE_PARAMETERS, {}, scales, LINEAR_PARAMETERS)

    def residuals(theta):
        valve = valve_with_values(params.valve, mapping.values(theta))
        return calibration_residuals_of_valve(valve, params, targets, weights)

    solution = levenberg_marquardt(residuals, mapping.theta(guess), max_steps=max_steps)
    values = {k: float(v) for k, v in mapping.values(jnp.asarray(solution.theta)).items()}
    uncertainty = gauss_newton_uncertainty(solution.system, serial=False)
    stderr = mapping.physical_stderr(values, uncertainty.stderr)
    identifiable, reasons = relative_stderr_verdicts(values, stderr, VALVE_PARAMETERS,
                                                     max_relative_stderr, scales,
                                                     LINEAR_PARAMETERS)
    r = np.asarray(solution.system.residuals)
    document = {
        "kind": "valve-tables", "source": "thesis Tables 2.4-2.6, 2.8 and the 700 SLPM nominal "
                                          "flow (identify.valve_calibration)",
        "params": values, "stderr": stderr, "identifiable": identifiable, "reasons": reasons,
        "held": {}, "fixed": {},
        "correlation": {"names": list(VALVE_PARAMETERS),
                        "matrix": np.round(uncertainty.correlation, 4).tolist()},
        "fit": {"weighted_rms": float(np.sqrt(np.mean(r * r))),
                "largest_weighted_residual": float(np.max(np.abs(r))), "residuals": len(r)},
        "initial": guess, "units": UNITS, "settings": {"max_relative_stderr": max_relative_stderr},
        "details": {"steps": solution.steps, "converged": solution.converged,
                    "cost": solution.cost, "seconds": round(solution.seconds, 2),
                    "note": "standard errors from the weighted residuals (s^2 = RSS / (N - p)); "
                            "no autocorrelation inflation (the residuals are not a time "
                            "series); they scale with the chosen residual weights"},
    }
    return document

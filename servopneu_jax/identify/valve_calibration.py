"""Calibrating the valve characteristic to the thesis's steady-state numbers, as an identification.

The thesis's C(u) curves are unpublished (FACTS.md). What it does print constrains them:
- the rest pressures of Tables 2.4-2.5 (one valve, three commands near the null);
- the valve coefficients G_u, G_p of Table 2.6 at the forward equilibrium;
- Table 2.8: the command u_B, the leak ratio m_B1/m_B2 and C_1 at steady forward velocity;
- the 700 SLPM nominal flow of Table 2.1 (ISO 6358 conditions: 7 bar absolute upstream,
  1 bar drop), for both restrictions fully open.
`calibration_residuals` turns all of them into weighted, dimensionless residuals of the
characteristic's parameters (in an unconstrained space: logs of the positive ones), and
`fit_valve_characteristic` solves the least-squares problem with optimistix's
Levenberg-Marquardt. `identification/valve/fit_valve.py` is the study that runs it.

Table 2.8 is modelled as the steady state of chamber B moving at v with p_B held: constant p
and V-rate force the chamber temperature to T_s exactly (eq 2.11 with dp/dt = 0 and the mass
balance gives gamma R m_in (T_s - T) + (gamma - 1) Q = 0), so the net outflow is
p_B A_B v / (R T_s). The thesis's ratios imply a colder chamber (244-274 K), i.e. readings in a
transient; the residual report shows the consequence.
"""

from __future__ import annotations

import csv
import dataclasses
import pathlib
import tomllib

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx

from servopneu_jax.io.errors import InputError
from servopneu_jax.plant.equilibrium import (
    chamber_net_flow,
    rest_pressure,
    solve_increasing,
    valve_coefficients,
)
from servopneu_jax.plant.valve import restriction_conductance, restriction_mass_flow

#: fitted fields of each restriction. The corner width w is held at its configured value: the
#: thesis's numbers near the null are too sparse to identify it, and a free fit drives it to
#: ~1e-6 V, a kink placed exactly on a data point (measured: G_u then jumps 2.5x within 3 mV),
#: which is overfitting and would spoil gradients through the characteristic.
FITTED_FIELDS = ("C_leak", "leak_slope", "u_edge", "C_gain", "C_max")
LOG_FIELDS = ("C_leak", "leak_slope", "C_gain", "C_max")
KEY_NAMES = {"C_leak": "C{i}_leak", "leak_slope": "kappa{i}", "u_edge": "u{i}_edge",
             "width": "w{i}", "C_gain": "C{i}_gain", "C_max": "C{i}_max", "b": "b{i}"}


@dataclasses.dataclass(frozen=True)
class CalibrationTargets:
    """The thesis numbers the characteristic must reproduce (arrays, SI units): rest pressures
    `rest_p` [Pa] at commands `rest_u` [V] (Tables 2.4, 2.5); the valve coefficients `G_u`
    [kg/(V s)], `G_p` [kg/(Pa s)] at (`coeff_u`, `coeff_p`) (Table 2.6); the steady-motion
    points of Table 2.8 (`motion_v` [m/s], `motion_u` [V], `motion_ratio`, `motion_C1`
    [m^3/(Pa s)] at `motion_p_B` [Pa]); the `nominal_flow` [kg/s] (700 SLPM).

    Example (from the repository's calibration folder):

    >>> targets, weights, initial = load_calibration_study("identification/valve")
    >>> len(targets.rest_u), len(targets.coeff_u), len(targets.motion_v)
    (3, 2, 12)
    """

    rest_u: np.ndarray
    rest_p: np.ndarray
    coeff_u: np.ndarray
    coeff_p: np.ndarray
    G_u: np.ndarray
    G_p: np.ndarray
    motion_v: np.ndarray
    motion_ratio: np.ndarray
    motion_u: np.ndarray
    motion_C1: np.ndarray
    motion_p_B: float
    nominal_flow: float


@dataclasses.dataclass(frozen=True)
class CalibrationWeights:
    """Scales of the residuals: each residual is (achieved - target) / scale.

    Example (a rest pressure off by 0.5 % weighs as much as a Table 2.8 command off by
    30 mV):

    >>> weights = CalibrationWeights()
    >>> weights.rest_rel, weights.motion_u_V
    (0.005, 0.03)
    """

    rest_rel: float = 0.005
    coeff_rel: float = 0.05
    motion_u_V: float = 0.03
    motion_ratio_rel: float = 0.15
    motion_C1_log: float = 0.05
    nominal_rel: float = 0.02


def to_unconstrained(valve):
    """Map the fitted fields of both restrictions to an unconstrained vector (logs of positives).

    Example (5 fitted fields per restriction, both restrictions):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> to_unconstrained(thesis_params().valve).shape
    (10,)
    """
    values = []
    for restriction in (valve.supply, valve.exhaust):
        for name in FITTED_FIELDS:
            value = getattr(restriction, name)
            values.append(jnp.log(value) if name in LOG_FIELDS else value)
    return jnp.stack(values)


def from_unconstrained(theta, valve):
    """Inverse of `to_unconstrained`: the valve characteristic with the fitted fields of theta.

    Example (the round trip gives the characteristic back):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> valve = thesis_params().valve
    >>> back = from_unconstrained(to_unconstrained(valve), valve)
    >>> abs(float(back.supply.C_gain) / float(valve.supply.C_gain) - 1.0) < 1e-12
    True
    """
    restrictions = []
    for k, restriction in enumerate((valve.supply, valve.exhaust)):
        chunk = theta[k * len(FITTED_FIELDS):(k + 1) * len(FITTED_FIELDS)]
        new = [jnp.exp(t) if name in LOG_FIELDS else t for name, t in zip(FITTED_FIELDS, chunk)]
        restrictions.append(
            eqx.tree_at(lambda r: tuple(getattr(r, n) for n in FITTED_FIELDS), restriction,
                        tuple(new))
        )
    return dataclasses.replace(valve, supply=restrictions[0], exhaust=restrictions[1])


def nominal_flows(params):
    """Mass flows [kg/s] of R1 at u = 10 V and R2 at u = 0 V under ISO 6358 nominal conditions.

    Example (the shipped calibration gives the data sheet's 700 SLPM both ways):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> [round(float(flow) / SLPM_TO_KG_S) for flow in nominal_flows(thesis_params())]
    [700, 700]
    """
    air, valve = params.air, params.valve
    p_up, p_down, T = jnp.asarray(7.0e5), jnp.asarray(6.0e5), air.T_amb
    C1 = restriction_conductance(jnp.asarray(10.0), valve.supply)
    C2 = restriction_conductance(jnp.asarray(0.0), valve.exhaust)
    return (
        restriction_mass_flow(C1, valve.supply.b, p_up, T, p_down, T, air.rho0),
        restriction_mass_flow(C2, valve.exhaust.b, p_up, T, p_down, T, air.rho0),
    )


def steady_motion_point(v, p_B, params):
    """Command u_B [V] and leak ratio m_B1/m_B2 at steady forward velocity v [m/s], p_B held [Pa].

    The chamber sits at T_s (see module docstring); its valve must pass a net outflow of
    p_B A_B v / (R T_s). The command follows from `solve_increasing` (differentiable).

    Example (0.1 m/s forward at 3 bar in chamber B):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> u_B, ratio = steady_motion_point(0.1, 3e5, thesis_params())
    >>> round(float(u_B), 3), round(float(ratio), 3)
    (4.266, 0.538)
    """
    air = params.air
    T = air.T_s
    outflow = p_B * params.geometry.A_B * v / (air.R * T)

    def balance(u):
        return chamber_net_flow(u, p_B, T, params) + outflow

    u = solve_increasing(balance, jnp.asarray(0.0), jnp.asarray(10.0))
    C1 = restriction_conductance(u, params.valve.supply)
    C2 = restriction_conductance(u, params.valve.exhaust)
    m1 = restriction_mass_flow(C1, params.valve.supply.b, air.p_s, air.T_s, p_B, T, air.rho0)
    m2 = restriction_mass_flow(C2, params.valve.exhaust.b, p_B, T, air.p_atm, air.T_amb, air.rho0)
    return u, m1 / m2


def calibration_report(params, targets: CalibrationTargets):
    """Achieved values of every target, as a dict of numpy arrays keyed like the targets."""
    rest = jax.vmap(lambda u: rest_pressure(u, params))(jnp.asarray(targets.rest_u))
    coeffs = [valve_coefficients(jnp.asarray(u), jnp.asarray(p), params)
              for u, p in zip(targets.coeff_u, targets.coeff_p)]
    motion = jax.vmap(lambda v: steady_motion_point(v, targets.motion_p_B, params))(
        jnp.asarray(targets.motion_v)
    )
    C1_at_table_u = jax.vmap(lambda u: restriction_conductance(u, params.valve.supply))(
        jnp.asarray(targets.motion_u)
    )
    nominal = nominal_flows(params)
    return {
        "rest_p": rest,
        "G_u": jnp.stack([c[0] for c in coeffs]),
        "G_p": jnp.stack([c[1] for c in coeffs]),
        "motion_u": motion[0],
        "motion_ratio": motion[1],
        "motion_C1": C1_at_table_u,
        "nominal_flow": jnp.stack(nominal),
    }


def calibration_residuals(theta, params, targets: CalibrationTargets, weights: CalibrationWeights):
    """Weighted residual vector of all calibration targets for unconstrained parameters theta.

    Example (45 residuals: 3 rest pressures, 2 + 2 coefficients, 3 x 12 motion points, 2
    nominal flows):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> targets, weights, initial = load_calibration_study("identification/valve")
    >>> calibration_residuals(to_unconstrained(params.valve), params, targets, weights).shape
    (45,)
    """
    return calibration_residuals_of_valve(from_unconstrained(theta, params.valve), params,
                                          targets, weights)


def calibration_residuals_of_valve(valve, params, targets: CalibrationTargets,
                                   weights: CalibrationWeights):
    """Weighted residual vector of all calibration targets for the characteristic `valve`.

    Example (the shipped calibration: r.m.s. 1.44 weighted units; its largest, 4.3, is a
    Table 2.8 point, `identification/valve/README.md`):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> targets, weights, initial = load_calibration_study("identification/valve")
    >>> r = calibration_residuals_of_valve(params.valve, params, targets, weights)
    >>> round(float(jnp.sqrt(jnp.mean(r**2))), 2), round(float(jnp.max(jnp.abs(r))), 1)
    (1.44, 4.3)
    """
    fitted = eqx.tree_at(lambda p: p.valve, params, valve)
    achieved = calibration_report(fitted, targets)
    w = weights
    return jnp.concatenate([
        (achieved["rest_p"] / targets.rest_p - 1.0) / w.rest_rel,
        (achieved["G_u"] / targets.G_u - 1.0) / w.coeff_rel,
        (achieved["G_p"] / targets.G_p - 1.0) / w.coeff_rel,
        (achieved["motion_u"] - targets.motion_u) / w.motion_u_V,
        (achieved["motion_ratio"] / (targets.motion_ratio) - 1.0) / w.motion_ratio_rel,
        jnp.log(achieved["motion_C1"] / targets.motion_C1) / w.motion_C1_log,
        (achieved["nominal_flow"] / targets.nominal_flow - 1.0) / w.nominal_rel,
    ])


def fit_valve_characteristic(params, targets, weights=CalibrationWeights(), max_steps=400):
    """Least-squares fit of the valve characteristic (Levenberg-Marquardt, optimistix).

    **Returns:** (fitted `PlantParams`, final residual vector, number of steps).
    """
    theta0 = to_unconstrained(params.valve)
    solver = optx.LevenbergMarquardt(rtol=1e-8, atol=1e-8)
    solution = optx.least_squares(
        lambda theta, _: calibration_residuals(theta, params, targets, weights),
        solver, theta0, max_steps=max_steps, throw=False,
    )
    fitted = eqx.tree_at(lambda p: p.valve, params, from_unconstrained(solution.value, params.valve))
    residuals = calibration_residuals(solution.value, params, targets, weights)
    return fitted, residuals, int(solution.stats["num_steps"])


def valve_values(valve) -> dict[str, float]:
    """The characteristic as TOML keys (C1_leak, kappa1, ..., b2) -> float.

    Example (7 numbers per restriction):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> values = valve_values(thesis_params().valve)
    >>> len(values), round(values["u1_edge"], 2)
    (14, 6.67)
    """
    values = {}
    for index, restriction in ((1, valve.supply), (2, valve.exhaust)):
        for name, key in KEY_NAMES.items():
            values[key.format(i=index)] = float(getattr(restriction, name))
    return values


SLPM_TO_KG_S = 1.2926 / 60000.0  # rho0 [kg/m^3] x (1 L/min in m^3/s)
CALIBRATION_FILES = ("config.toml", "thesis_rest_pressures.csv", "thesis_table_2_6.csv",
                     "thesis_table_2_8.csv")


def _read_table(path):
    with open(path) as handle:
        rows = [line for line in handle if not line.startswith("#")]
    return list(csv.DictReader(rows))


def load_calibration_study(folder):
    """(targets, weights, initial values) of a calibration folder such as identification/valve:
    `config.toml` ([targets], [weights], [initial]) and the thesis tables as CSV.

    Example:

    >>> targets, weights, initial = load_calibration_study("identification/valve")
    >>> weights.nominal_rel, sorted(initial)[:2]
    (0.02, ['C1_gain', 'C1_leak'])
    >>> load_calibration_study("tuning")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: tuning: missing config.toml, ...
    """
    folder = pathlib.Path(folder)
    missing = [name for name in CALIBRATION_FILES if not (folder / name).is_file()]
    if missing:
        raise InputError(f"{folder}: missing {', '.join(missing)} (a calibration folder holds "
                         f"{', '.join(CALIBRATION_FILES)})")
    try:
        config = tomllib.loads((folder / "config.toml").read_text())
        rest = _read_table(folder / "thesis_rest_pressures.csv")
        coeff = _read_table(folder / "thesis_table_2_6.csv")
        motion = _read_table(folder / "thesis_table_2_8.csv")

        def column(rows, key):
            return np.array([float(r[key]) for r in rows])

        targets = CalibrationTargets(
            rest_u=column(rest, "u_V"), rest_p=column(rest, "p_Pa"),
            coeff_u=column(coeff, "u_V"), coeff_p=column(coeff, "p_Pa"),
            G_u=column(coeff, "G_u_kg_per_V_s"), G_p=column(coeff, "G_p_kg_per_Pa_s"),
            motion_v=column(motion, "v_m_s"), motion_ratio=column(motion, "ratio_pct") / 100.0,
            motion_u=column(motion, "u_B_V"), motion_C1=column(motion, "C1_m3_per_Pa_s"),
            motion_p_B=float(config["targets"]["motion_p_B_Pa"]),
            nominal_flow=float(config["targets"]["nominal_flow_SLPM"]) * SLPM_TO_KG_S)
        weights = CalibrationWeights(**config["weights"])
        initial = {k: float(v) for k, v in config["initial"].items()}
    except (KeyError, ValueError, TypeError, tomllib.TOMLDecodeError) as error:
        raise InputError(f"{folder}: malformed calibration input ({type(error).__name__}: "
                         f"{error})") from None
    return targets, weights, initial

"""The two plant models as functions of (state, commands, parameters).

- `FullModel`: 7 states (x, v, p_A, p_B, T_A, T_B, z): the thesis's 6th-order model (eqs
  2.29-2.34) plus the LuGre bristle state z.
- `ReducedModel`: 5 states (x, v, p_A, p_B, z): the polytropic 4th-order model (eqs
  2.42-2.47) plus z. Its T_A, T_B are the algebraic polytropic temperatures, carried in the
  same `PlantState` (with their exact rates) so that both models share one layout.

`plant_rates` is the continuous-time right-hand side (no end stops: they are a constraint,
applied by the integrators). The mechanics are eq 2.5: m a = p_A A_A - p_B A_B - p_atm A_h
- F_fr - F_ext, with F_ext > 0 opposing positive x as in the thesis.
"""

import equinox as eqx
import jax.numpy as jnp

from servopneu_jax.plant.chambers import (
    eichelberg_heat_flow,
    energy_model_rates,
    polytropic_model_rates,
    polytropic_temperature,
)
from servopneu_jax.plant.friction import bristle_deflection_rate
from servopneu_jax.plant.friction import friction_force as model_friction_force
from servopneu_jax.plant.geometry import (
    chamber_volume_rates,
    chamber_volumes,
    heat_transfer_areas,
)
from servopneu_jax.plant.valve import chamber_streams, valve_mass_flows


class PlantState(eqx.Module):
    """Plant state (SI): `x` position [m], `v` velocity [m/s], `p_A`, `p_B` absolute chamber
    pressures [Pa], `T_A`, `T_B` chamber temperatures [K], `z` LuGre bristle deflection [m].

    Example (at rest at mid-stroke, 3 bar in both chambers, ambient temperature):

    >>> state = PlantState(x=0.0, v=0.0, p_A=3e5, p_B=3e5, T_A=293.15, T_B=293.15, z=0.0)
    >>> [name for name in STATE_FIELDS if getattr(state, name) == 0.0]
    ['x', 'v', 'z']
    """

    x: jnp.ndarray
    v: jnp.ndarray
    p_A: jnp.ndarray
    p_B: jnp.ndarray
    T_A: jnp.ndarray
    T_B: jnp.ndarray
    z: jnp.ndarray


STATE_FIELDS = ("x", "v", "p_A", "p_B", "T_A", "T_B", "z")


def pneumatic_force(p_A, p_B, params):
    """Net pneumatic force on the piston [N] (eqs 2.2-2.4): p_A A_A - p_B A_B - p_atm A_h.

    Example (both chambers at 3 bar):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> round(float(pneumatic_force(3e5, 3e5, params)), 2)
    22.62
    """
    g = params.geometry
    return p_A * g.A_A - p_B * g.A_B - params.air.p_atm * g.A_h


def friction_force(v, z, params):
    """Friction force [N] of the selected model (LuGre eq 2.9, or a static one for v != 0).

    Example (LuGre at 0.1 m/s with the bristles undeflected: only the damping terms act,
    odd in v):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> [round(float(friction_force(v, 0.0, params)), 3) for v in (0.1, -0.1)]
    [7.663, -7.663]
    """
    return model_friction_force(v, z, params.friction)


def chamber_flows(state, u_A, u_B, params):
    """Restriction flows ((m_A1, m_A2), (m_B1, m_B2)) [kg/s] at the state's pressures and temperatures.

    Example: at the rest state of the commands each chamber's supply inflow equals its
    exhaust outflow (eqs 2.13-2.15, Table 2.4):

    >>> from servopneu_jax.plant.equilibrium import rest_state
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> rest = rest_state(4.4, 4.428, params).state
    >>> (m_A1, m_A2), (m_B1, m_B2) = chamber_flows(rest, 4.4, 4.428, params)
    >>> bool(jnp.isclose(m_A1, m_A2)), bool(jnp.isclose(m_B1, m_B2)), f"{float(m_A1):.3g}"
    (True, True, '0.000303')
    """
    flows_A = valve_mass_flows(u_A, state.p_A, state.T_A, params.valve, params.air)
    flows_B = valve_mass_flows(u_B, state.p_B, state.T_B, params.valve, params.air)
    return flows_A, flows_B


class FullModel(eqx.Module):
    """Energy model of both chambers with Eichelberg heat transfer (eqs 2.29-2.32).

    Example: from the rest state, valve A opened to 6 V fills chamber A at 2.2 bar/s
    and warms it; chamber B does not move:

    >>> from servopneu_jax.plant.equilibrium import rest_state
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> rest = rest_state(4.4, 4.428, params).state
    >>> dp_A, dp_B, dT_A, dT_B = FullModel().chamber_rates(rest, 6.0, 4.428, params)
    >>> round(float(dp_A) / 1e5, 2), abs(float(dp_B)) < 1e-6, round(float(dT_A), 1)
    (2.19, True, 66.5)
    """

    name = "full"

    def chamber_rates(self, state, u_A, u_B, params):
        """(dp_A, dp_B, dT_A, dT_B) [Pa/s, K/s] at the state, commands held.

        Example (at the rest state of the commands every rate vanishes):

        >>> from servopneu_jax.plant.equilibrium import rest_state
        >>> from servopneu_jax.plant.params import thesis_params
        >>> params = thesis_params()
        >>> rest = rest_state(4.4, 4.428, params).state
        >>> rates = FullModel().chamber_rates(rest, 4.4, 4.428, params)
        >>> max(abs(float(rate)) for rate in rates) < 1e-6
        True
        """
        V_A, V_B = chamber_volumes(state.x, params.geometry)
        dV_A, dV_B = chamber_volume_rates(state.v, params.geometry)
        area_A, area_B = heat_transfer_areas(state.x, params.geometry)
        (m_A1, m_A2), (m_B1, m_B2) = chamber_flows(state, u_A, u_B, params)
        air = params.air
        rates = []
        for p, T, V, dV, area, m1, m2 in (
            (state.p_A, state.T_A, V_A, dV_A, area_A, m_A1, m_A2),
            (state.p_B, state.T_B, V_B, dV_B, area_B, m_B1, m_B2),
        ):
            m_in, enthalpy_in, m_out = chamber_streams(m1, m2, air)
            Q = eichelberg_heat_flow(p, T, area, air)
            rates.append(energy_model_rates(p, T, V, dV, m_in, enthalpy_in, m_out, Q, air))
        (dp_A, dT_A), (dp_B, dT_B) = rates
        return dp_A, dp_B, dT_A, dT_B


class ReducedModel(eqx.Module):
    """Polytropic model of both chambers, n = 1.35, constant conductance k0 (eqs 2.42-2.45).

    Example (valve A opened to 6 V from the full model's rest state: about the full
    model's rate, 2.18 against 2.19 bar/s):

    >>> from servopneu_jax.plant.equilibrium import rest_state
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> rest = rest_state(4.4, 4.428, params).state
    >>> dp_A, _, _, _ = ReducedModel().chamber_rates(rest, 6.0, 4.428, params)
    >>> round(float(dp_A) / 1e5, 2)
    2.18
    """

    name = "reduced"

    def chamber_rates(self, state, u_A, u_B, params):
        """(dp_A, dp_B, dT_A, dT_B) [Pa/s, K/s]; the temperatures are the polytropic ones.

        Example (the rest state of the energy model is not quite the polytropic model's:
        it drifts slowly, by about 1 mbar/s [Pa/s]):

        >>> from servopneu_jax.plant.equilibrium import rest_state
        >>> from servopneu_jax.plant.params import thesis_params
        >>> params = thesis_params()
        >>> rest = rest_state(4.4, 4.428, params).state
        >>> dp_A, dp_B, _, _ = ReducedModel().chamber_rates(rest, 4.4, 4.428, params)
        >>> round(float(dp_A)), round(float(dp_B))
        (-121, 40)
        """
        air = params.air
        V_A, V_B = chamber_volumes(state.x, params.geometry)
        dV_A, dV_B = chamber_volume_rates(state.v, params.geometry)
        T_A = polytropic_temperature(state.p_A, air.p_A0, air)
        T_B = polytropic_temperature(state.p_B, air.p_B0, air)
        polytropic = eqx.tree_at(lambda s: (s.T_A, s.T_B), state, (T_A, T_B))
        (m_A1, m_A2), (m_B1, m_B2) = chamber_flows(polytropic, u_A, u_B, params)
        dp_A, dT_A = polytropic_model_rates(state.p_A, air.p_A0, V_A, dV_A, m_A1 - m_A2, air)
        dp_B, dT_B = polytropic_model_rates(state.p_B, air.p_B0, V_B, dV_B, m_B1 - m_B2, air)
        return dp_A, dp_B, dT_A, dT_B


MODELS = {"full": FullModel(), "reduced": ReducedModel()}


def get_model(name):
    """The model object for 'full' or 'reduced'.

    Example:

    >>> get_model("reduced").name
    'reduced'
    """
    if name not in MODELS:
        raise ValueError(f"unknown plant model {name!r}; expected 'full' or 'reduced'")
    return MODELS[name]


def plant_rates(model, state, u_A, u_B, F_ext, params):
    """Time derivative of the whole `PlantState` (continuous time, end stops not applied).

    Valid for the LuGre and viscous friction models, whose force is a function of the state;
    the static Coulomb/Stribeck models need the stick logic of the fixed-step integrator.

    Example: at the rest state the piston does not accelerate; the bristles carry the net
    force, so z does not change either:

    >>> from servopneu_jax.plant.equilibrium import rest_state
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> rest = rest_state(4.4, 4.428, params).state
    >>> rates = plant_rates(FullModel(), rest, 4.4, 4.428, 0.0, params)
    >>> float(rates.x), abs(float(rates.v)) < 1e-9, float(rates.z)
    (0.0, True, 0.0)
    """
    dp_A, dp_B, dT_A, dT_B = model.chamber_rates(state, u_A, u_B, params)
    force = pneumatic_force(state.p_A, state.p_B, params) - friction_force(state.v, state.z, params)
    dv = (force - F_ext) / params.m
    dz = bristle_deflection_rate(state.v, state.z, params.friction)
    return PlantState(x=state.v, v=dv, p_A=dp_A, p_B=dp_B, T_A=dT_A, T_B=dT_B, z=dz)


def air_masses(state, params):
    """Air mass in each chamber (m_A, m_B) [kg] by the ideal gas law, p V / (R T).

    Example (at the forward rest state at mid-stroke: about 0.7 g each):

    >>> from servopneu_jax.plant.equilibrium import rest_state
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> [round(float(m) * 1e3, 3) for m in air_masses(rest_state(4.4, 4.428, params).state, params)]
    [0.695, 0.679]
    """
    V_A, V_B = chamber_volumes(state.x, params.geometry)
    R = params.air.R
    return state.p_A * V_A / (R * state.T_A), state.p_B * V_B / (R * state.T_B)

"""Chamber thermodynamics: the full energy model (eqs 2.11-2.16) and the polytropic model (2.39-2.41)."""

import jax.numpy as jnp


def eichelberg_heat_flow(p, T, area, air):
    """Heat flow into the air Q [W] (eqs 2.13-2.14): lambda0 sqrt(p T / (p0 T0)) A_q (T_amb - T).

    The reference (p0, T0) of eq 2.14 is open in the thesis; `air.p0_heat`, `air.T0_heat`
    (default p_atm, T_amb) set it.

    Example (air at 3 bar, 10 K warmer than the wall, 100 cm^2 of wall: 4 W leave the air):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> round(float(eichelberg_heat_flow(3e5, 303.15, 0.01, params.air)), 2)
    -4.01
    """
    coefficient = air.lambda0 * jnp.sqrt(p * T / (air.p0_heat * air.T0_heat))
    return coefficient * area * (air.T_amb - T)


def energy_model_rates(p, T, V, dV, m_in, enthalpy_in, m_out, Q, air):
    """(dp/dt [Pa/s], dT/dt [K/s]) of one chamber, the full model (eqs 2.11-2.12, 2.15-2.16).

    dp/dt = -gamma p/V dV/dt + gamma R/V (sum m_in T_in - m_out T) + (gamma - 1)/V Q
    dT/dt = (1 - gamma) T/V dV/dt + R T/(V p) (gamma sum m_in T_in - m_in T)
            - (gamma - 1) R T^2/(V p) m_out + (gamma - 1) T/(p V) Q
    with stream magnitudes m_in, m_out >= 0 (erratum of 2.29-2.32, FACTS.md). For a single
    in-stream, sum m_in T_in = m_in T_in and the thesis's form is recovered.

    Example (a sealed chamber of 212 cm^3 at 3 bar compressed at 100 cm^3/s, no heat flow:
    dp/dt = gamma p |dV/dt| / V, and the air heats):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> dp, dT = energy_model_rates(3e5, 293.15, 2.124e-4, -1e-4, 0.0, 0.0, 0.0, 0.0, params.air)
    >>> round(float(dp)), round(float(dT), 2)
    (197740, 55.21)
    """
    g = air.gamma
    dp = -g * p / V * dV + g * air.R / V * (enthalpy_in - m_out * T) + (g - 1.0) / V * Q
    dT = (
        (1.0 - g) * T / V * dV
        + air.R * T / (V * p) * (g * enthalpy_in - m_in * T)
        - (g - 1.0) * air.R * T * T / (V * p) * m_out
        + (g - 1.0) * T / (p * V) * Q
    )
    return dp, dT


def polytropic_temperature(p, p_ref, air):
    """Chamber temperature [K] of the polytropic law (eq 2.39/2.43): T_amb (p / p_ref)^((n-1)/n).

    Example (doubling the pressure with n = 1.35):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> round(float(polytropic_temperature(6e5, 3e5, params.air)), 2)
    350.86
    """
    return air.T_amb * (p / p_ref) ** ((air.n - 1.0) / air.n)


def polytropic_model_rates(p, p_ref, V, dV, m_net, air):
    """(dp/dt [Pa/s], dT/dt [K/s]) of one chamber, the reduced model (eq 2.41).

    dp/dt = -gamma p/V dV/dt + gamma R/V T m_net + (gamma - 1)/V k0 (T_amb - T), with
    T = T(p) polytropic (mixing heat neglected, constant conductance k0). dT/dt is the rate of
    the algebraic T(p), reported so that one state layout serves both models.

    Example (1 g/s into a still chamber of 212 cm^3 at its reference pressure, T = T_amb):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> dp, dT = polytropic_model_rates(3e5, 3e5, 2.124e-4, 0.0, 1e-3, params.air)
    >>> round(float(dp)), round(float(dT), 2)
    (554749, 140.54)
    """
    g = air.gamma
    T = polytropic_temperature(p, p_ref, air)
    dp = -g * p / V * dV + g * air.R / V * T * m_net + (g - 1.0) / V * air.k0 * (air.T_amb - T)
    dT = T * (air.n - 1.0) / (air.n * p) * dp
    return dp, dT

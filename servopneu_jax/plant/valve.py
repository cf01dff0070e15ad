"""Servo-valve: ISO 6358 restriction flow (eqs 2.17-2.28) and the valve characteristic C(u), b(u).

Each FESTO MPYE-5-1/8-HF-010-B drives one chamber as a 3-way valve with two restrictions
(Fig. 2.8): R1 between the supply port P and the chamber, R2 between the chamber and the
exhaust R. The net flow into the chamber is m1 - m2 (eqs 2.19-2.20).

The thesis never prints C_i(u), r_i(u) (FACTS.md, "the one big gap"). Our characteristic for
each restriction, in terms of its opening coordinate d [V] (d = u - u_edge for R1, which opens
as u rises; d = u_edge - u for R2, which opens as u falls):

    C(d) = C_leak exp(-kappa w softplus(-d / w)) + sat(C_gain w softplus(d / w), C_max)

- the first term is the leakage floor: C_leak at and past the edge, decaying as exp(kappa d)
  as the spool overlap grows (d < 0);
- the second is the metering edge: a ramp of slope C_gain [m^3/(Pa s V)] that starts smoothly
  (corner width w) at the edge and saturates at the port's conductance C_max through
  sat(c, c_max) = c / sqrt(1 + (c / c_max)^2).
Every piece is smooth and monotone in u, so gradients flow through it. The critical ratio b of
each restriction is a constant: every table of the thesis is taken at choked flow, which leaves
b unidentified; the thesis's value "about 0.5" (section 2.6) is the default. The numbers are
fitted, not typed in: `identification/valve/` holds the fit.
"""

import jax
import jax.numpy as jnp

ISO_REFERENCE_TEMPERATURE = 293.15  # K, the 293.15 of eq 2.17


def _smooth_ramp(d, width):
    return width * jax.nn.softplus(d / width)


def restriction_conductance(u, restriction):
    """Sonic conductance C(u) [m^3/(Pa s)] of one restriction at command u [V] (see module doc).

    Example (the fitted characteristic: R1 closed to its leakage at 0 V and open at 10 V, R2
    the reverse; near 5 V both leak, 4-6e-10 m^3/(Pa s)):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> [f"{float(restriction_conductance(u, params.valve.supply)):.2e}" for u in (0.0, 5.0, 10.0)]
    ['5.34e-11', '4.30e-10', '2.38e-08']
    >>> [f"{float(restriction_conductance(u, params.valve.exhaust)):.2e}" for u in (0.0, 5.0, 10.0)]
    ['2.38e-08', '5.55e-10', '5.54e-10']
    """
    d = (u - restriction.u_edge) * restriction.direction
    leakage = restriction.C_leak * jnp.exp(
        -restriction.leak_slope * _smooth_ramp(-d, restriction.width)
    )
    metering = restriction.C_gain * _smooth_ramp(d, restriction.width)
    return leakage + metering / jnp.sqrt(1.0 + jnp.square(metering / restriction.C_max))


def iso6358_mass_flow(C, b, p_up, T_up, p_down, rho0):
    """ISO 6358 mass flow [kg/s] from p_up to p_down (eqs 2.17-2.18), p_up >= p_down.

    m = C p_up rho0 sqrt(293.15 / T_up) Y, Y = 1 when choked (p_down / p_up <= b), else
    Y = sqrt(1 - ((p_down / p_up - b) / (1 - b))^2). The square root is guarded so that the
    gradient stays finite at p_down = p_up, where the flow vanishes.

    Example (C = 1e-8 m^3/(Pa s) from 7 bar to 1 bar: choked, 9.05 g/s; none at equal pressures):

    >>> round(float(iso6358_mass_flow(1e-8, 0.5, 7e5, 293.15, 1e5, 1.2926)), 7)
    0.0090482
    >>> float(iso6358_mass_flow(1e-8, 0.5, 7e5, 293.15, 7e5, 1.2926)) < 1e-15
    True
    """
    ratio = p_down / p_up
    q = jnp.clip((ratio - b) / (1.0 - b), 0.0, 1.0)
    subsonic = jnp.sqrt(jnp.maximum(1.0 - q * q, 1e-30))
    return C * p_up * rho0 * jnp.sqrt(ISO_REFERENCE_TEMPERATURE / T_up) * subsonic


def restriction_mass_flow(C, b, p_1, T_1, p_2, T_2, rho0):
    """Signed mass flow [kg/s] through a restriction from side 1 to side 2 (eqs 2.21-2.28).

    Flow runs from the higher to the lower pressure and always takes the temperature of its
    true upstream side (erratum of eqs 2.22/2.24, FACTS.md): positive from 1 to 2.

    Example (the same restriction seen from its downstream side: the flow is negative):

    >>> round(float(restriction_mass_flow(1e-8, 0.5, 1e5, 293.15, 7e5, 293.15, 1.2926)), 7)
    -0.0090482
    """
    forward = p_1 >= p_2
    p_up = jnp.where(forward, p_1, p_2)
    p_down = jnp.where(forward, p_2, p_1)
    T_up = jnp.where(forward, T_1, T_2)
    flow = iso6358_mass_flow(C, b, p_up, T_up, p_down, rho0)
    return jnp.where(forward, flow, -flow)


def valve_mass_flows(u, p, T, valve, air):
    """Restriction flows (m1, m2) [kg/s] of the valve feeding one chamber at pressure p, temperature T.

    m1 > 0 flows from the supply into the chamber (R1), m2 > 0 from the chamber to the exhaust
    (R2); negative values are the reverse flows of eqs 2.22 and 2.24. The net flow into the
    chamber is m1 - m2 (eq 2.19).

    Example (a chamber at 3 bar: fully open at 10 V it fills, at 0 V it exhausts; the closed
    restriction leaks):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> [f"{float(m):.2e}" for m in valve_mass_flows(10.0, 3e5, 293.15, params.valve, params.air)]
    ['2.15e-02', '2.15e-04']
    >>> [f"{float(m):.2e}" for m in valve_mass_flows(0.0, 3e5, 293.15, params.valve, params.air)]
    ['4.84e-05', '9.23e-03']
    """
    C1 = restriction_conductance(u, valve.supply)
    C2 = restriction_conductance(u, valve.exhaust)
    m1 = restriction_mass_flow(C1, valve.supply.b, air.p_s, air.T_s, p, T, air.rho0)
    m2 = restriction_mass_flow(C2, valve.exhaust.b, p, T, air.p_atm, air.T_amb, air.rho0)
    return m1, m2


def chamber_streams(m1, m2, air):
    """Split the two restriction flows into the in- and out-streams of the chamber energy balance.

    Returns (m_in [kg/s], enthalpy_in = sum m_in T_in [kg K/s], m_out [kg/s]). Both streams of a
    valve exist at once (the leak through R1 while R2 exhausts), so each restriction is booked
    on its own: in-flow carries its upstream temperature (T_s from the supply, T_amb from the
    exhaust), out-flow the chamber's T. The thesis's eqs 2.35-2.38 book only the net flow and
    use m_out < 0 (erratum, FACTS.md); we use magnitudes per stream.

    Example (2 g/s from the supply while 0.1 g/s flows back in through the exhaust at
    T_amb = 293.15 K: both are in-streams, nothing leaves):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> params = thesis_params()
    >>> [round(float(a), 4) for a in chamber_streams(2e-3, -1e-4, params.air)]
    [0.0021, 0.6156, 0.0]
    """
    supply_in = jnp.maximum(m1, 0.0)
    exhaust_in = jnp.maximum(-m2, 0.0)
    m_in = supply_in + exhaust_in
    enthalpy_in = supply_in * air.T_s + exhaust_in * air.T_amb
    m_out = jnp.maximum(-m1, 0.0) + jnp.maximum(m2, 0.0)
    return m_in, enthalpy_in, m_out

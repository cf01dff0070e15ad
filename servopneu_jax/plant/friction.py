"""Friction models: LuGre (dynamic, thesis eqs 2.7-2.10), Stribeck and Coulomb-viscous (static).

Erratum (FACTS.md): eq 2.8 prints g(v) = alpha0 + alpha1 exp((v/v_s)^2); the Stribeck curve is
g(v) = alpha0 + alpha1 exp(-(v/v_s)^2), which we use.
"""

import jax.numpy as jnp

FRICTION_MODELS = ("lugre", "stribeck", "coulomb-viscous", "viscous")


def stribeck_level(v, friction):
    """Stribeck function g(v) [N] of eq 2.8 (corrected sign): alpha0 + alpha1 exp(-(v/v_s)^2).

    Example (at rest the static level alpha0 + alpha1, sliding fast the Coulomb level alpha0):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> friction = thesis_params().friction  # Table 2.3
    >>> [round(float(stribeck_level(v, friction)), 2) for v in (0.0, 0.05)]
    [38.48, 19.98]
    """
    return friction.alpha0 + friction.alpha1 * jnp.exp(-jnp.square(v / friction.v_s))


def presliding_damping(v, friction):
    """Velocity-dependent bristle damping sigma1(v) [N s/m] of eq 2.10.

    sigma1(v) = sigma1 exp(-(v / v_c)^2): the bristles' damping acts near standstill only.

    Example:

    >>> from servopneu_jax.plant.params import thesis_params
    >>> friction = thesis_params().friction  # Table 2.3
    >>> float(presliding_damping(0.0, friction)) == float(friction.sigma1)
    True
    >>> float(presliding_damping(10 * friction.v_c, friction)) < 1e-40
    True
    """
    return friction.sigma1 * jnp.exp(-jnp.square(v / friction.v_c))


def bristle_relaxation_rate(v, friction):
    """Relaxation rate a(v) = sigma0 |v| / g(v) [1/s] of the bristle state in eq 2.7.

    Example (at 10 mm/s the bristles settle within 1 / a, about 70 us: the stiff mode):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> friction = thesis_params().friction  # Table 2.3
    >>> round(float(bristle_relaxation_rate(0.01, friction)))
    14038
    """
    return friction.sigma0 * jnp.abs(v) / stribeck_level(v, friction)


def bristle_deflection_rate(v, z, friction):
    """dz/dt [m/s] of eq 2.7: v - sigma0 |v| / g(v) z.

    Example (at the sliding steady state z = g(v) / sigma0 the deflection stops changing):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> friction = thesis_params().friction  # Table 2.3
    >>> z_steady = stribeck_level(0.01, friction) / friction.sigma0
    >>> abs(float(bristle_deflection_rate(0.01, z_steady, friction))) < 1e-12
    True
    """
    return v - bristle_relaxation_rate(v, friction) * z


def lugre_force(v, z, friction):
    """LuGre friction force [N] of eq 2.9: sigma0 z + sigma1(v) dz/dt + sigma2 v.

    Example (at rest, bristles deflected 1 um: the elastic pre-sliding force sigma0 z):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> friction = thesis_params().friction  # Table 2.3
    >>> round(float(lugre_force(0.0, 1e-6, friction)), 2)
    32.86
    """
    return (
        friction.sigma0 * z
        + presliding_damping(v, friction) * bristle_deflection_rate(v, z, friction)
        + friction.sigma2 * v
    )


def steady_state_lugre_force(v, friction):
    """Sliding steady state of LuGre (dz/dt = 0): g(v) sign(v) + sigma2 v [N].

    Example (at 0.1 m/s: the Coulomb level plus the viscous sigma2 v = 7.66 N; equal to
    `lugre_force` at the steady deflection):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> friction = thesis_params().friction  # Table 2.3
    >>> round(float(steady_state_lugre_force(0.1, friction)), 2)
    27.65
    >>> z_steady = stribeck_level(0.1, friction) / friction.sigma0
    >>> round(float(lugre_force(0.1, z_steady, friction)), 2)
    27.65
    """
    return stribeck_level(v, friction) * jnp.sign(v) + friction.sigma2 * v


def static_friction_force(v, friction, model):
    """Static friction force [N] for v != 0 of the memory-less models.

    'stribeck': g(v) sign(v) + sigma2 v; 'coulomb-viscous': alpha0 sign(v) + sigma2 v;
    'viscous': k_a v (the linearisation's friction, eq 2.58).

    Example (at 0.1 m/s; k_a = 57.81 N s/m is the linearisation's viscous coefficient):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> friction = thesis_params().friction  # Table 2.3
    >>> [round(float(static_friction_force(0.1, friction, m)), 2)
    ...  for m in ("stribeck", "coulomb-viscous", "viscous")]
    [27.65, 27.65, 5.78]
    """
    if model == "stribeck":
        return steady_state_lugre_force(v, friction)
    if model == "coulomb-viscous":
        return friction.alpha0 * jnp.sign(v) + friction.sigma2 * v
    if model == "viscous":
        return friction.k_a * v
    raise ValueError(f"unknown static friction model {model!r}; expected one of {FRICTION_MODELS}")


def friction_force(v, z, friction):
    """Friction force [N] of `friction.model`: LuGre (eq 2.9) or a static one (v != 0).

    Example (the thesis plant's model is LuGre; at the steady deflection it is the Stribeck curve
    plus viscous friction):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> friction = thesis_params().friction  # Table 2.3
    >>> friction.model
    'lugre'
    >>> z_steady = stribeck_level(0.1, friction) / friction.sigma0
    >>> round(float(friction_force(0.1, z_steady, friction)), 2)
    27.65
    """
    if friction.model == "lugre":
        return lugre_force(v, z, friction)
    return static_friction_force(v, friction, friction.model)


def breakaway_force(friction, model):
    """Largest force [N] a static model holds at standstill: g(0), alpha0, or 0 (viscous).

    Example:

    >>> from servopneu_jax.plant.params import thesis_params
    >>> friction = thesis_params().friction  # Table 2.3
    >>> [round(float(breakaway_force(friction, m)), 2)
    ...  for m in ("stribeck", "coulomb-viscous", "viscous")]
    [38.48, 19.98, 0.0]
    """
    if model == "stribeck":
        return friction.alpha0 + friction.alpha1
    if model == "coulomb-viscous":
        return friction.alpha0
    return jnp.zeros_like(friction.alpha0)


def exact_bristle_update(z, v, h, friction):
    """Advance the bristle deflection z over h [s] with v frozen, exactly.

    dz/dt = v - a z with a = sigma0 |v| / g(v) gives
    z(h) = z e^{-a h} + v h phi1(a h), phi1(y) = (1 - e^{-y}) / y = -expm1(-y) / y.
    phi1 uses the 'double where' so that value and gradient stay finite at y = 0.
    Stable for any step: this is what makes the stiff sliding mode (a ~ 1e5 1/s) cheap.

    Example (from z = 0 at 10 mm/s, one 1-ms step lands on the steady deflection g(v) / sigma0
    = 712 nm, 14 relaxation times later, where an explicit Euler step would diverge):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> friction = thesis_params().friction  # Table 2.3
    >>> round(1e9 * float(exact_bristle_update(0.0, 0.01, 1e-3, friction)), 2)
    712.34
    >>> round(1e9 * float(stribeck_level(0.01, friction) / friction.sigma0), 2)
    712.34
    """
    ah = bristle_relaxation_rate(v, friction) * h
    small = ah < 1e-8
    safe_ah = jnp.where(small, 1.0, ah)
    phi1 = jnp.where(small, 1.0 - 0.5 * ah, -jnp.expm1(-safe_ah) / safe_ah)
    return z * jnp.exp(-ah) + v * h * phi1

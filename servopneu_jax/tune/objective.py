"""The relaxed, differentiable tuning objective over a batch of scenarios.

A training scenario is a sweep scenario (`scenarios.py`: rest at x0, a move of A, a dwell, the
return, a dwell) that is either an S-curve or a step. Per move, with e = x - target over the
move's window (start to next start) and d = sign(A):
- e_ss: a soft maximum tau * logsumexp(|e| / tau) over the last 0.1 s (>= the exact max,
  at most tau log(100) above it); tau is annealed from `ess_temperature_start` to `_end`;
- overshoot [%]: the same soft maximum of softplus(d e) over the window, * 100 / |A|;
- oscillation: the standard deviation of x over the dwell's second half (a smooth measure of
  hunting and limit cycles, which the exact metrics count by sign changes and peak-to-peak);
and per scenario: tracking (mean square of x_ref - x during the S-curve moves; none for steps),
activity (mean |du| per sample, smoothed at 1 mV), saturation (the share of samples within
~0.1 V of a rail, through sigmoids).
Scenario loss L = sum over moves of ess (e_ss/ess_scale)^2 + overshoot (OS/overshoot_scale)^2
+ oscillation (std/oscillation_scale)^2, plus tracking/tracking_scale^2, activity/0.1 V and
saturation, each with its weight. With `log_losses` (default) each scenario enters as
log(1 + L): the losses of a batch span 1 to 1e4 (a limit cycle at an end stop against a
settled mid-stroke move), and on the raw scale the worst lane's noisy stick-slip gradient
alone set the direction (measured: the first 25 steps of a run made the validation worse).
The batch objective is a soft maximum over scenarios mixed with the mean:
J = (1 - m) T logsumexp(L / T) + m mean(L), so the worst scenarios lead.

Its gradient is aggregated per scenario (NUMERICS.md: a few stick-slip lanes carry gradients
100-1000 times the median and turn a plain mean the wrong way): each lane's gradient is
clipped to `lane_clip` times the median lane norm before the weights of J combine them, and a
lane whose loss or gradient is not finite is dropped from the step (and counted).
Evaluation always uses the exact metrics (`metrics.window_metrics` through `sweep.run_sweep`).
"""

import jax
import jax.numpy as jnp

from servopneu_jax.control.presets import build_controller
from servopneu_jax.plant.models import get_model
from servopneu_jax.plant.samples import plant_of_scenario
from servopneu_jax.scenarios import ScenarioProfile
from servopneu_jax.sensors.measurement import Sensors
from servopneu_jax.sweep import simulate_scenario

SS_SAMPLES = 100  # the 0.1 s e_ss window of metrics.MetricSettings


def soft_max(values, temperature):
    """temperature * logsumexp(values / temperature): smooth, >= max(values).

    Example (at 0.01 the relaxation adds at most 0.01 ln 3 to the exact max 0.5):

    >>> round(float(soft_max(jnp.array([0.1, 0.5, 0.2]), 0.01)), 6)
    0.5
    """
    return temperature * jax.scipy.special.logsumexp(values / temperature)


def smooth_abs(values, floor):
    """sqrt(x^2 + floor^2): |x| with a finite gradient at 0 (the relaxed objective).

    Example:

    >>> float(smooth_abs(0.0, 1e-6)), round(float(smooth_abs(-2e-3, 1e-6)), 9)
    (1e-06, 0.002)
    """
    return jnp.sqrt(values**2 + floor**2)


def scenario_loss(x, x_ref, u_A, u_B, windows, moves, is_step, ess_temperature, objective):
    """L of one scenario (module docstring) from its trajectory, and its terms.

    `windows` the S-curve profile's (start, end, next_start) per move (a step moves at the
    same start); `moves` the (target [m], amplitude [m]) of each move.

    Example (a 20 mm move out and back tracked exactly, then 0.1 mm off all along: the e_ss
    term grows to about (0.1 mm / ess_scale)^2 per move):

    >>> from servopneu_jax.tune.config import ObjectiveSection
    >>> profile = ScenarioProfile(period=1.0)
    >>> x_ref = jnp.asarray(0.02 * profile.unit()[0])
    >>> u_A, u_B = jnp.full(len(x_ref), 4.4), jnp.full(len(x_ref), 4.428)
    >>> moves = ((0.02, 0.02), (0.0, -0.02))
    >>> for offset in (0.0, 1e-4):
    ...     loss, terms = scenario_loss(x_ref + offset, x_ref, u_A, u_B, profile.windows(),
    ...                                 moves, False, 5e-6, ObjectiveSection())
    ...     print(round(float(loss), 2), round(float(terms["ess"]), 2))
    0.13 0.12
    3.16 3.03
    """
    o = objective
    terms = {"ess": 0.0, "overshoot": 0.0, "oscillation": 0.0}
    tracking = 0.0
    for (start, end, next_start), (target, amplitude) in zip(windows, moves):
        error = x[start:next_start] - target
        ess = soft_max(smooth_abs(error[-SS_SAMPLES:], 1e-6), ess_temperature)
        beyond = 1e-6 * jax.nn.softplus(jnp.sign(amplitude) * error / 1e-6)
        overshoot = 100.0 * soft_max(beyond, ess_temperature) / jnp.abs(amplitude)
        dwell_start = end + (next_start - end) // 2
        oscillation = jnp.sqrt(jnp.var(x[dwell_start:next_start]) + 1e-14)
        terms["ess"] += (ess / o.ess_scale) ** 2
        terms["overshoot"] += (overshoot / o.overshoot_scale) ** 2
        terms["oscillation"] += (oscillation / o.oscillation_scale) ** 2
        tracking += jnp.mean((x_ref[start:end + 1] - x[start:end + 1]) ** 2)
    terms["tracking"] = jnp.where(is_step, 0.0, tracking / len(windows)) / o.tracking_scale**2
    du = jnp.concatenate([jnp.diff(u_A), jnp.diff(u_B)])
    terms["activity"] = jnp.mean(smooth_abs(du, 1e-3)) / 0.1
    u = jnp.concatenate([u_A, u_B])
    terms["saturation"] = jnp.mean(jax.nn.sigmoid((u - 9.9) / 0.03)
                                   + jax.nn.sigmoid((0.1 - u) / 0.03))
    loss = sum(getattr(o, name) * value for name, value in terms.items())
    return loss, terms


def gains_from_theta(theta, names, start_gains):
    """Gains with each tuned gain = start value * exp(theta): sign and nonzero-ness kept.

    Example (theta = ln 2 doubles K; the untuned T_i keeps its value):

    >>> from servopneu_jax.control.presets import preset_gains
    >>> gains = gains_from_theta(jnp.array([jnp.log(2.0)]), ("K",), preset_gains("classical"))
    >>> float(gains.K), float(gains.T_i)
    (170.0, 0.12)
    """
    replace = {name: getattr(start_gains, name) * jnp.exp(theta[i])
               for i, name in enumerate(names)}
    return type(start_gains)(**{field: replace.get(field, getattr(start_gains, field))
                                for field in start_gains.__dataclass_fields__})


def make_lane_loss(kind, start_gains, names, params, dwell, objective, seed, model="full",
                   sensors=Sensors(), **controller_settings):
    """lane_loss(theta, mass, x0, amplitude, is_step, index, ess_temperature) -> (L, terms).

    `params` a `PlantParams`, or a `plant.samples.PlantSamples`: scenario `index` (its global
    number in the run, `loop.sample_batch`) then runs on plant index mod count, so every batch
    spreads over the plants (robust tuning, `tuning/from-trace/`). `controller_settings` go
    to `build_controller` (e.g. volume_scaling=True).

    Example (the thesis's classical PI-D, tuning K only, one S-curve scenario at 4 kg):

    >>> from servopneu_jax.control.presets import preset_gains
    >>> from servopneu_jax.plant.params import thesis_params
    >>> from servopneu_jax.tune.config import ObjectiveSection
    >>> lane_loss = make_lane_loss("classical", preset_gains("classical"), ("K",),
    ...                            thesis_params(), 1.0, ObjectiveSection(), seed=0)
    >>> loss, terms = jax.jit(lane_loss)(jnp.zeros(1), 4.0, 0.0, 0.02, False, 0, 5e-6)
    >>> float(loss) > 0, sorted(terms)
    (True, ['activity', 'ess', 'oscillation', 'overshoot', 'saturation', 'tracking'])
    """
    controller = build_controller(kind, **controller_settings)
    scurve = ScenarioProfile("scurve", period=dwell)
    unit_s, rate_s = (jnp.asarray(a) for a in scurve.unit())
    unit_step, _ = (jnp.asarray(a) for a in ScenarioProfile("step", period=dwell).unit())
    windows = scurve.windows()
    plant = get_model(model)
    base_key = jax.random.key(seed)

    def lane_loss(theta, mass, x0, amplitude, is_step, index, ess_temperature):
        gains = gains_from_theta(theta, names, start_gains)
        unit = jnp.where(is_step, unit_step, unit_s)
        rate = jnp.where(is_step, 0.0, rate_s)  # a step's v_ref is 0 (routes.py)
        result = simulate_scenario(plant, plant_of_scenario(params, index), controller, gains,
                                   mass, x0, amplitude, unit, rate,
                                   jax.random.fold_in(base_key, index), sensors=sensors)
        moves = ((x0 + amplitude, amplitude), (x0, -amplitude))
        return scenario_loss(result.states.x[1:], result.x_ref, result.u_A, result.u_B,
                             windows, moves, is_step, ess_temperature, objective)

    return lane_loss


def compressed_losses(losses, objective):
    """(the scenario losses as the batch objective takes them, their derivative per L):
    log(1 + L) with `log_losses` (scale-free: a 1e4 lane does not drown the rest), else L.

    Example:

    >>> from servopneu_jax.tune.config import ObjectiveSection
    >>> losses, slope = compressed_losses(jnp.array([0.0, jnp.e - 1.0]), ObjectiveSection())
    >>> [round(float(v), 6) for v in losses], [round(float(v), 6) for v in slope]
    ([0.0, 1.0], [1.0, 0.367879])
    """
    if objective.log_losses:
        return jnp.log1p(losses), 1.0 / (1.0 + losses)
    return losses, jnp.ones_like(losses)


def batch_objective(losses, finite, objective):
    """(J, dJ/dL per lane) of (compressed) scenario `losses` over the `finite` lanes:
    J = (1 - m) T logsumexp(L / T) + m mean(L) (module docstring).

    Example (a non-finite lane gets no weight; the worse lane the larger one):

    >>> from servopneu_jax.tune.config import ObjectiveSection
    >>> value, weights = batch_objective(jnp.array([1.0, 2.0, jnp.nan]),
    ...                                  jnp.array([True, True, False]), ObjectiveSection())
    >>> round(float(value), 4), [round(float(w), 4) for w in weights]
    (1.9066, [0.3845, 0.6155, 0.0])
    """
    count = jnp.maximum(jnp.sum(finite), 1)
    T, m = objective.scenario_temperature, objective.mean_weight
    logits = jnp.where(finite, losses / T, -jnp.inf)
    value = ((1.0 - m) * T * jax.scipy.special.logsumexp(logits)
             + m * jnp.sum(jnp.where(finite, losses, 0.0)) / count)
    weights = (1.0 - m) * jax.nn.softmax(logits) + m * finite / count
    return value, weights


def make_batch_gradient(lane_loss, objective, lane_clip):
    """batch(theta, scenarios..., ess_temperature) -> (J, aggregated gradient, diagnostics).

    Example (a stand-in lane loss (theta - mass)^2 on two lanes; log losses and J's weights
    combine the lane gradients, none of which needs clipping here):

    >>> from servopneu_jax.tune.config import ObjectiveSection
    >>> def lane_loss(theta, mass, x0, amplitude, is_step, index, temperature):
    ...     loss = jnp.sum((theta - mass) ** 2)
    ...     return loss, {"ess": loss}
    >>> batch = make_batch_gradient(lane_loss, ObjectiveSection(), lane_clip=3.0)
    >>> value, gradient, diagnostics = batch(jnp.zeros(1), jnp.array([1.0, 2.0]), jnp.zeros(2),
    ...                                      jnp.zeros(2), jnp.zeros(2, bool), jnp.arange(2), 5e-6)
    >>> round(float(value), 4), round(float(gradient[0]), 4), int(diagnostics["clipped"])
    (1.5486, -0.8786, 0)
    """
    per_lane = jax.vmap(jax.value_and_grad(lane_loss, has_aux=True),
                        in_axes=(None, 0, 0, 0, 0, 0, None))

    def batch(theta, mass, x0, amplitude, is_step, index, ess_temperature):
        (losses, terms), grads = per_lane(theta, mass, x0, amplitude, is_step, index,
                                          ess_temperature)
        losses, slope = compressed_losses(losses, objective)
        grads = grads * slope[:, None]
        finite = jnp.isfinite(losses) & jnp.all(jnp.isfinite(grads), axis=1)
        safe_grads = jnp.where(finite[:, None], grads, 0.0)
        value, weights = batch_objective(losses, finite, objective)
        norms = jnp.linalg.norm(safe_grads, axis=1)
        median = jnp.nanmedian(jnp.where(finite, norms, jnp.nan))
        scale = jnp.minimum(1.0, lane_clip * median / jnp.maximum(norms, 1e-30))
        gradient = jnp.sum((weights * scale)[:, None] * safe_grads, axis=0)
        diagnostics = {"losses": losses, "finite": finite, "lane_norms": norms,
                       "clipped": jnp.sum(finite & (scale < 1.0)),
                       "terms": {k: jnp.mean(jnp.where(finite, v, 0.0)) for k, v in terms.items()}}
        return value, gradient, diagnostics

    return batch

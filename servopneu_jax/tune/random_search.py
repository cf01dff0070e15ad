"""The gradient-free baseline: a (1 + lambda) random search on the same log-gains, the same
mini-batches and the same relaxed objective J (`objective.batch_objective` of the compressed
scenario losses), at the same simulation budget as the gradient run.

Generation k draws `population` candidates theta_best + sigma N(0, I) (sigma shrinks by 0.85
after a generation without improvement, grows by 1.1 after one with), evaluates them and the
incumbent on mini-batch k (`loop.sample_batch`), and keeps the best. A gradient run of S steps
on batches of B scenarios simulates S B scenarios; the search spends the same number of
scenario simulations, (population + 1) B per generation. (A lane's gradient costs about 10
forward simulations on this machine, benchmarks/RESULTS.md, so in compute the baseline gets
less; the README's table gives both runs' wall times.)

With `validate_every` = k > 0 the incumbent is also validated (exact metrics on the
configuration's validation grid, `loop.validate`) every k generations and at the end, and the
search returns the best validated incumbent rather than the last one: the batch-to-batch
selection is a noisy random walk, which overfits when many gains move (the scheduling study,
tuning/scheduled/). Validation simulations are not counted in `simulations`.

With `explore` = N > 0 a global phase comes first: N log-gain offsets drawn uniformly from
[-explore_spread, explore_spread] around the start (a factor e^1.2 = 3.3 either way by
default), each scored exactly on the validation grid; the best of them and the start is the
incumbent the generations start from, and the validated best so far. The (1 + lambda) steps of
sigma = 0.2 search a neighbourhood of the start; the volume-scaled two-valve loop's better
gains lie further out (tuning/volume_scaled/). The phase's simulations (N times the
validation grid) are reported as `explore_simulations`.
"""

import os
import time

import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax.control.presets import gains_to_dict
from servopneu_jax.plant.params import thesis_params
from servopneu_jax.progress import Progress
from servopneu_jax.tune.config import tuned_names
from servopneu_jax.tune.loop import (
    config_hash,
    kept_jit,
    load_checkpoint,
    sample_batch,
    save_checkpoint,
    start_gains,
    tuning_lane_loss,
    validate,
    validation_score,
)
from servopneu_jax.tune.objective import (
    batch_objective,
    compressed_losses,
    gains_from_theta,
)


def candidate_objectives(lane_loss, objective):
    """candidates(thetas, scenarios..., ess_temperature) -> J per row of `thetas`: the batch
    objective (`objective.batch_objective`) of each candidate, inf for one with a non-finite
    lane (a candidate that fails loses).

    Example (a stand-in lane loss (theta - mass)^2 on two lanes, two candidates; each lane's
    compressed loss for theta = 1.5 is log(1 + 0.25) = 0.2231, and J, a soft maximum over the
    lanes, lies above it):

    >>> from servopneu_jax.tune.config import ObjectiveSection
    >>> def lane_loss(theta, mass, x0, amplitude, is_step, index, temperature):
    ...     loss = jnp.sum((theta - mass) ** 2)
    ...     return loss, {"ess": loss}
    >>> candidates = candidate_objectives(lane_loss, ObjectiveSection())
    >>> values = candidates(jnp.array([[1.5], [jnp.nan]]), jnp.array([1.0, 2.0]), jnp.zeros(2),
    ...                     jnp.zeros(2), jnp.zeros(2, bool), jnp.arange(2), 5e-6)
    >>> round(float(values[0]), 4), float(values[1])
    (0.5697, inf)
    """
    per_lane = jax.vmap(lambda theta, *lane: lane_loss(theta, *lane)[0],
                        in_axes=(None, 0, 0, 0, 0, 0, None))

    def candidate(theta, *batch):
        losses, _ = compressed_losses(per_lane(theta, *batch), objective)
        finite = jnp.isfinite(losses)
        value, _ = batch_objective(losses, finite, objective)
        return jnp.where(jnp.all(finite), value, jnp.inf)

    return jax.vmap(candidate, in_axes=(0, None, None, None, None, None, None))


#: what the report keeps of each explored candidate's validation, per shape
EXPLORED_KEYS = ("max_ess_m", "mean_ess_m", "max_overshoot_pct", "unstable_count",
                 "hunting_count", "mean_command_tv_V")


def explore_offsets(config):
    """The global phase's log-gain offsets (module docstring): `explore` x n, uniform in
    [-explore_spread, explore_spread], drawn from the seed alone (the same on a resume).

    Example (three candidates of the two-valve controller's nine tuned gains):

    >>> from servopneu_jax.tune.config import (ObjectiveSection, ScenarioSection, TuneConfig,
    ...                                        TuneSection, ValidationSection)
    >>> config = TuneConfig(TuneSection(explore=3), ScenarioSection(), ObjectiveSection(),
    ...                     ValidationSection())
    >>> offsets = explore_offsets(config)
    >>> offsets.shape, bool(np.all(np.abs(offsets) <= config.tune.explore_spread))
    ((3, 9), True)
    """
    rng = np.random.default_rng([config.tune.seed, 98])
    spread = config.tune.explore_spread
    return rng.uniform(-spread, spread, (config.tune.explore, len(tuned_names(config))))


def random_search(config, simulations, population=7, sigma=0.2, params=None, progress=True,
                  validate_every=0, checkpoint_path=None, stop_after=None):
    """Run the search; returns (gains, a report dict with history and validation).

    `params` the plant (a `PlantParams`, or a `plant.samples.PlantSamples`: each scenario of
    the batches and of the validation grid then runs on one of the plants, the robust
    tuning of `tuning/from-trace/`). `checkpoint_path`: the search state is saved there
    after every generation and every explored candidate (`loop.save_checkpoint`) and a run of
    the same configuration and plant resumes from it, drawing what the uninterrupted run would
    have; `stop_after`: return (None, None) after this many generations (an explored candidate
    counts as one) of this call (tests of the resume). `config.tune.explore` > 0: the global
    phase of the module docstring, which validates whatever `validate_every`.
    """
    params = thesis_params() if params is None else params
    kind, t, o = config.tune.controller, config.tune, config.objective
    names = tuned_names(config)
    start = start_gains(config)
    candidates = kept_jit("random search candidates", config, params, start, names,
                          lambda: candidate_objectives(
                              tuning_lane_loss(config, params, start, names), o))
    generations = max(1, simulations // ((population + 1) * t.batch))
    validating = bool(validate_every or t.explore)
    digest = (config_hash(config, params)
              + f"/rs{simulations},{population},{sigma},{validate_every}")
    if checkpoint_path is not None and os.path.exists(checkpoint_path):
        state = load_checkpoint(checkpoint_path, digest)
    else:
        state = {"config_hash": digest, "generation": 0, "best": np.zeros(len(names)),
                 "sigma": sigma, "rng": np.random.default_rng([t.seed, 99]).bit_generator.state,
                 "history": [], "validated": (), "wall_s": 0.0, "start_validation": None,
                 "explored": [], "explored_summaries": []}
        if validating:  # (score, theta, generation, summaries) of the best; -1: start, explored
            first = validate(config, kind, start, params)
            state["validated"] = (validation_score(first, config.validation),
                                  state["best"].copy(), -1, first)
            state["start_validation"] = first
    began, done_here = time.perf_counter(), 0
    offsets, explored_before = explore_offsets(config), len(state["explored"])
    bar = Progress(t.explore - explored_before, f"exploring {kind} ({len(names)} gains, "
                   f"log-gain +-{t.explore_spread:g})", unit="candidates",
                   enabled=progress and explored_before < t.explore)
    for index in range(explored_before, t.explore):
        summaries = validate(config, kind, gains_from_theta(jnp.asarray(offsets[index]), names,
                                                            start), params)
        score = validation_score(summaries, config.validation)
        state["explored"].append(score)
        state["explored_summaries"].append(
            {shape: {key: s[key] for key in EXPLORED_KEYS} for shape, s in summaries.items()})
        if score < state["validated"][0]:
            state["validated"] = (score, offsets[index].copy(), -1, summaries)
            state["best"] = offsets[index].copy()
        bar.update(index + 1 - explored_before, f"best validation {state['validated'][0]:.3g}")
        done_here += 1
        state["wall_s"] += time.perf_counter() - began
        began = time.perf_counter()
        if checkpoint_path is not None:
            save_checkpoint(checkpoint_path, state)
        if stop_after is not None and done_here >= stop_after:
            return None, None
    rng = np.random.default_rng()
    rng.bit_generator.state = state["rng"]
    best, history, validated = state["best"], state["history"], state["validated"]
    resumed_at = state["generation"]
    bar = Progress(generations - resumed_at, f"random search {kind} ({len(names)} gains, from "
                   f"generation {resumed_at})", unit="generations", enabled=progress)
    began = time.perf_counter()
    for generation in range(resumed_at, generations):
        fraction = generation / max(generations - 1, 1)
        temperature = o.ess_temperature_start * (o.ess_temperature_end
                                                 / o.ess_temperature_start) ** fraction
        batch = [jnp.asarray(a) for a in sample_batch(config, generation)]
        thetas = np.vstack([best, best + state["sigma"] * rng.standard_normal(
            (population, len(names)))])
        values = np.asarray(candidates(jnp.asarray(thetas), *batch, temperature))
        winner = int(np.argmin(values))
        improved = winner != 0
        best = thetas[winner]
        state["sigma"] *= 1.1 if improved else 0.85
        history.append({"generation": generation, "objective": float(values[winner]),
                        "incumbent": float(values[0]), "sigma": state["sigma"]})
        bar.update(generation + 1 - resumed_at, f"J {values[winner]:.3g}")
        last = generation == generations - 1
        done_here += 1
        if validate_every and ((generation + 1) % validate_every == 0 or last):
            summaries = validate(config, kind, gains_from_theta(jnp.asarray(best), names, start),
                                 params)
            score = validation_score(summaries, config.validation)
            history[-1]["validation_score"] = score
            if score < validated[0]:
                validated = (score, best.copy(), generation, summaries)
        if checkpoint_path is not None:
            state.update(generation=generation + 1, best=best, rng=rng.bit_generator.state,
                         history=history, validated=validated,
                         wall_s=state["wall_s"] + time.perf_counter() - began)
            began = time.perf_counter()
            save_checkpoint(checkpoint_path, state)
        if stop_after is not None and done_here >= stop_after:
            return None, None
    if validating:  # the selected incumbent's validation is at hand
        best, summaries = validated[1], validated[3]
    gains = gains_from_theta(jnp.asarray(best), names, start)
    if not validating:
        summaries = validate(config, kind, gains, params)
    grid_size = sum(s["scenarios"] for s in summaries.values())
    selected = f"generation {validated[2] + 1}" if validating and validated[2] >= 0 else "start"
    if selected == "start" and state["explored"] and validated[0] == min(state["explored"]) \
            < validation_score(state["start_validation"], config.validation):
        selected = (f"explored candidate {int(np.argmin(state['explored'])) + 1} of "
                    f"{t.explore}")
    report = {"method": "random search (1 + lambda)", "population": population,
              "generations": generations,
              "simulations": generations * (population + 1) * t.batch,
              "validation": summaries,
              "score": validation_score(summaries, config.validation),
              "validate_every": validate_every,
              "selected_generation": validated[2] if validating else generations - 1,
              "start_validation": state["start_validation"],
              "explored": {"candidates": t.explore, "spread": t.explore_spread,
                           "scores": state["explored"],
                           "summaries": state["explored_summaries"]},
              "explore_simulations": t.explore * grid_size, "selected": selected,
              "wall_s": state["wall_s"] + time.perf_counter() - began, "history": history,
              "gains": gains_to_dict(gains)}
    return gains, report

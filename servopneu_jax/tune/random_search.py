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
"""

import time

import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax.control.presets import gains_to_dict
from servopneu_jax.plant.params import thesis_params
from servopneu_jax.progress import Progress
from servopneu_jax.tune.config import tuned_names
from servopneu_jax.tune.loop import sample_batch, start_gains, validate, validation_score
from servopneu_jax.tune.objective import (
    batch_objective,
    compressed_losses,
    gains_from_theta,
    make_lane_loss,
)


def random_search(config, simulations, population=7, sigma=0.2, params=None, progress=True,
                  validate_every=0):
    """Run the search; returns (gains, a report dict with history and validation)."""
    params = thesis_params() if params is None else params
    kind, t, o = config.tune.controller, config.tune, config.objective
    names = tuned_names(config)
    start = start_gains(config)
    lane_loss = make_lane_loss(kind, start, names, params, config.scenarios.dwell, o, t.seed)
    per_lane = jax.vmap(lambda theta, *lane: lane_loss(theta, *lane)[0],
                        in_axes=(None, 0, 0, 0, 0, 0, None))

    def objective(theta, *batch):
        losses, _ = compressed_losses(per_lane(theta, *batch), o)
        finite = jnp.isfinite(losses)
        value, _ = batch_objective(losses, finite, o)
        return jnp.where(jnp.all(finite), value, jnp.inf)  # a candidate that fails loses

    candidates = jax.jit(jax.vmap(objective, in_axes=(0, None, None, None, None, None, None)))
    generations = max(1, simulations // ((population + 1) * t.batch))
    rng = np.random.default_rng([t.seed, 99])
    best = np.zeros(len(names))
    history = []
    validated = ()  # (score, theta, generation, summaries) of the best validated; -1: start
    if validate_every:
        first = validate(config, kind, start, params)
        validated = (validation_score(first), best.copy(), -1, first)
    bar = Progress(generations, f"random search {kind} ({len(names)} gains)", unit="generations",
                   enabled=progress)
    began = time.perf_counter()
    for generation in range(generations):
        fraction = generation / max(generations - 1, 1)
        temperature = o.ess_temperature_start * (o.ess_temperature_end
                                                 / o.ess_temperature_start) ** fraction
        batch = [jnp.asarray(a) for a in sample_batch(config, generation)]
        thetas = np.vstack([best, best + sigma * rng.standard_normal((population, len(names)))])
        values = np.asarray(candidates(jnp.asarray(thetas), *batch, temperature))
        winner = int(np.argmin(values))
        improved = winner != 0
        best = thetas[winner]
        sigma *= 1.1 if improved else 0.85
        history.append({"generation": generation, "objective": float(values[winner]),
                        "incumbent": float(values[0]), "sigma": sigma})
        bar.update(generation + 1, f"J {values[winner]:.3g}")
        last = generation == generations - 1
        if validate_every and ((generation + 1) % validate_every == 0 or last):
            summaries = validate(config, kind, gains_from_theta(jnp.asarray(best), names, start),
                                 params)
            score = validation_score(summaries)
            history[-1]["validation_score"] = score
            if score < validated[0]:
                validated = (score, best.copy(), generation, summaries)
    if validate_every:  # the selected incumbent's validation is at hand
        best, summaries = validated[1], validated[3]
    gains = gains_from_theta(jnp.asarray(best), names, start)
    if not validate_every:
        summaries = validate(config, kind, gains, params)
    report = {"method": "random search (1 + lambda)", "population": population,
              "generations": generations,
              "simulations": generations * (population + 1) * t.batch,
              "validation": summaries, "score": validation_score(summaries),
              "validate_every": validate_every,
              "selected_generation": validated[2] if validate_every else generations - 1,
              "wall_s": time.perf_counter() - began, "history": history,
              "gains": gains_to_dict(gains)}
    return gains, report

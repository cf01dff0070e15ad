"""The tuning loop: optax Adam on log-gains, mini-batches resampled each step, exact
validation on held-out scenarios, early stopping, checkpoints and resume. (`tune` with
`[tune] method = "random-search"` runs `random_search.py` instead and writes the same gains
document.)

- Parameterisation: gain = start * exp(theta) for each tuned gain (sign and positivity kept;
  steps are relative changes); the others stay at their start value.
- Optimiser: `optax.chain(clip_by_global_norm(clip), adam(warmup_cosine_decay_schedule))`.
- Mini-batch k is drawn by `numpy.random.default_rng([seed, k])` (masses uniform, positions
  uniform, |amplitude| log-uniform, random sign, mirrored to stay inside the stroke, a share
  of steps), so a resumed run draws what the uninterrupted one would have.
- A step whose objective or aggregated gradient is not finite is rejected: theta and the
  optimiser state stay as they were, and the run continues.
- Every `validate_every` steps (and at the end) the exact metrics on the validation grid
  (`[validation]`, another noise seed) give the score
  max e_ss / 0.1 mm + w_os max(0, max overshoot - 1 %) + w_u (unstable + hunting scenarios),
  maximised over the shapes (w_os = `overshoot_weight`, default 1; w_u =
  `instability_weight`, default 2); the best theta so far is kept, and the run stops after
  `patience` validations without improvement.
- The checkpoint (pickle, written atomically every `checkpoint_every` steps and after each
  validation) holds theta, the optimiser state, the best result and the history; a run
  started again with the same configuration continues from it.
- The jitted batch gradient (and the random search's candidate objectives) is kept per
  process for the last `KEPT_PROGRAMS` (configuration, plant, start gains): a tuning run again
  or resumed in the same process (a notebook cell run twice, the tests of resume) traces and
  compiles it once (the tests' 4-step tuning: 6 s of tracing and 17 s of compilation of its
  44 s).
"""

import collections
import hashlib
import json
import math
import os
import pickle
import time

import jax
import jax.numpy as jnp
import numpy as np
import optax

from servopneu_jax.control.presets import gains_to_dict, preset_gains
from servopneu_jax.io.atomic import atomic_write_bytes_via
from servopneu_jax.io.errors import InputError
from servopneu_jax.io.gains_json import read_gains_json, write_gains_json
from servopneu_jax.plant.params import thesis_params
from servopneu_jax.progress import Progress
from servopneu_jax.routes import ROUTE_LIMIT
from servopneu_jax.sweep import evaluate_gains
from servopneu_jax.tune.config import ValidationSection, controller_settings, tuned_names
from servopneu_jax.tune.objective import gains_from_theta, make_batch_gradient, make_lane_loss


def sample_batch(config, step):
    """The training scenarios of step `step` (numpy): mass, x0, amplitude, is_step, index.

    Example (drawn from the seed and the step: the same step, the same batch; scenario
    indices run on across steps):

    >>> from servopneu_jax.tune.config import (ObjectiveSection, ScenarioSection, TuneConfig,
    ...                                        TuneSection, ValidationSection)
    >>> config = TuneConfig(TuneSection(batch=4), ScenarioSection(), ObjectiveSection(),
    ...                     ValidationSection())
    >>> mass, x0, amplitude, is_step, index = sample_batch(config, 3)
    >>> bool(((2 <= mass) & (mass <= 8)).all()), index.tolist()
    (True, [12, 13, 14, 15])
    >>> bool((sample_batch(config, 3)[2] == amplitude).all())
    True
    """
    s, n = config.scenarios, config.tune.batch
    rng = np.random.default_rng([config.tune.seed, step])
    mass = rng.uniform(*s.masses, n)
    x0 = rng.uniform(*s.positions, n)
    magnitude = np.exp(rng.uniform(np.log(s.amplitudes[0]), np.log(s.amplitudes[1]), n))
    amplitude = np.where(rng.uniform(size=n) < 0.5, -1.0, 1.0) * magnitude
    amplitude = np.where(np.abs(x0 + amplitude) > ROUTE_LIMIT, -amplitude, amplitude)
    inward = np.where(x0 > 0, -1.0, 1.0) * np.minimum(magnitude, (ROUTE_LIMIT + np.abs(x0))
                                                      * (1 - 1e-9))
    amplitude = np.where(np.abs(x0 + amplitude) > ROUTE_LIMIT, inward, amplitude)
    is_step = rng.uniform(size=n) < s.step_fraction
    return mass, x0, amplitude, is_step, step * n + np.arange(n)


def validation_score(summaries, validation=ValidationSection()):
    """Lower is better (module docstring); `summaries` {shape: sweep summary}; the weights of
    the overshoot and of the unstable + hunting count are `validation`'s (defaults 1, 2).

    Example (0.2 mm: 2; overshoot 3 %: 2 beyond the 1 % allowed; one unstable: 2):

    >>> validation_score({"scurve": {"max_ess_m": 2e-4, "max_overshoot_pct": 3.0,
    ...                              "unstable_count": 1, "hunting_count": 0}})
    6.0
    """
    return max(s["max_ess_m"] / 1e-4
               + validation.overshoot_weight * max(0.0, s["max_overshoot_pct"] - 1.0)
               + validation.instability_weight * (s["unstable_count"] + s["hunting_count"])
               for s in summaries.values())


def validate(config, kind, gains, params):
    """Exact metrics of `gains` on the validation grid, per shape.

    Example (a validation grid of two scenarios):

    >>> from servopneu_jax.tune.config import (ObjectiveSection, ScenarioSection, TuneConfig,
    ...                                        TuneSection, ValidationSection)
    >>> from servopneu_jax.control.presets import preset_gains
    >>> from servopneu_jax.plant.params import thesis_params
    >>> config = TuneConfig(TuneSection(), ScenarioSection(dwell=1.0), ObjectiveSection(),
    ...                     ValidationSection(masses="2,8", positions="0", amplitudes="0.02",
    ...                                       shapes=("scurve",)))
    >>> summaries = validate(config, "two-valve", preset_gains("two-valve"), thesis_params())
    >>> list(summaries), summaries["scurve"]["scenarios"]
    (['scurve'], 2)
    """
    v = config.validation
    return evaluate_gains(kind, gains, params, v.masses, v.positions, v.amplitudes, v.shapes,
                          config.scenarios.dwell, v.seed, **controller_settings(config))


def settings_record(config):
    """The gains file's "settings" entry of a tuning ({} when the controller has none).

    Example:

    >>> from servopneu_jax.tune.config import (ObjectiveSection, ScenarioSection, TuneConfig,
    ...                                        TuneSection, ValidationSection)
    >>> config = TuneConfig(TuneSection(controller="fine", volume_scaling=True),
    ...                     ScenarioSection(), ObjectiveSection(), ValidationSection())
    >>> settings_record(config)
    {'settings': {'volume_scaling': True}}
    """
    settings = controller_settings(config)
    return {"settings": settings} if settings else {}


def config_hash(config, params=None):
    """A short hash of the configuration and the plant (`params`, a `PlantParams` or
    `PlantSamples`): a checkpoint resumes only the run it was made by.

    Example (another seed, another run):

    >>> from servopneu_jax.tune.config import (ObjectiveSection, ScenarioSection, TuneConfig,
    ...                                        TuneSection, ValidationSection)
    >>> def config(seed):
    ...     return TuneConfig(TuneSection(seed=seed), ScenarioSection(), ObjectiveSection(),
    ...                       ValidationSection())
    >>> len(config_hash(config(0))), config_hash(config(0)) == config_hash(config(1))
    (16, False)
    """
    digest = hashlib.sha256(json.dumps(config.as_dict(), sort_keys=True).encode())
    if params is not None:
        leaves, treedef = jax.tree_util.tree_flatten(params)
        for leaf in leaves:
            digest.update(np.asarray(leaf).tobytes())
        digest.update(str(treedef).encode())
    return digest.hexdigest()[:16]


#: How many jitted tuning functions `kept_jit` keeps (each holds its compiled program).
KEPT_PROGRAMS = 4
_kept = collections.OrderedDict()


def kept_jit(label, config, params, start, names, build):
    """`jax.jit(build())`, kept per process for `label` (what `build` makes), the tuning's
    `config`, its plant `params`, its start gains `start` and its tuned gain `names`: the same
    inputs again give the same function and its compilation, for the last `KEPT_PROGRAMS` of
    them. `build()` must depend on nothing else.

    Example (a stand-in `build`: a second call with the same key returns the kept function and
    does not build):

    >>> from servopneu_jax.control.presets import preset_gains
    >>> from servopneu_jax.tune.config import (ObjectiveSection, ScenarioSection, TuneConfig,
    ...                                        TuneSection, ValidationSection)
    >>> config = TuneConfig(TuneSection(), ScenarioSection(), ObjectiveSection(),
    ...                     ValidationSection())
    >>> key = (config, thesis_params(), preset_gains("two-valve"), ("K_pos",))
    >>> square = kept_jit("square", *key, lambda: lambda x: x**2)
    >>> float(square(3.0)), square is kept_jit("square", *key, lambda: None)
    (9.0, True)
    """
    key = (label, config_hash(config, (params, start)), tuple(names))
    if key not in _kept:
        _kept[key] = jax.jit(build())
        while len(_kept) > KEPT_PROGRAMS:
            _kept.popitem(last=False)
    _kept.move_to_end(key)
    return _kept[key]


def tuning_lane_loss(config, params, start, names):
    """The tuning's `make_lane_loss` (its controller, dwell, objective, seed and settings):
    lane_loss(theta, mass, x0, amplitude, is_step, index, ess_temperature) -> (L, terms).

    Example:

    >>> from servopneu_jax.control.presets import preset_gains
    >>> from servopneu_jax.tune.config import (ObjectiveSection, ScenarioSection, TuneConfig,
    ...                                        TuneSection, ValidationSection)
    >>> config = TuneConfig(TuneSection(), ScenarioSection(), ObjectiveSection(),
    ...                     ValidationSection())
    >>> lane_loss = tuning_lane_loss(config, thesis_params(), preset_gains("two-valve"),
    ...                              ("K_pos",))
    >>> lane_loss.__name__
    'lane_loss'
    """
    t = config.tune
    return make_lane_loss(t.controller, start, names, params, config.scenarios.dwell,
                          config.objective, t.seed, **controller_settings(config))


def batch_gradient(config, params, start, names):
    """The jitted `make_batch_gradient` of a tuning (`kept_jit`: one trace and compilation
    per process for the same tuning).

    Example (the start gains are part of the key: a file's gains may change between runs):

    >>> import dataclasses
    >>> from servopneu_jax.control.presets import preset_gains
    >>> from servopneu_jax.tune.config import (ObjectiveSection, ScenarioSection, TuneConfig,
    ...                                        TuneSection, ValidationSection)
    >>> config = TuneConfig(TuneSection(), ScenarioSection(), ObjectiveSection(),
    ...                     ValidationSection())
    >>> gains, names = preset_gains("two-valve"), ("K_pos",)
    >>> first = batch_gradient(config, thesis_params(), gains, names)
    >>> first is batch_gradient(config, thesis_params(), gains, names)
    True
    >>> first is batch_gradient(config, thesis_params(),
    ...                         dataclasses.replace(gains, K_pos=30.0), names)
    False
    """
    return kept_jit("batch gradient", config, params, start, names, lambda: make_batch_gradient(
        tuning_lane_loss(config, params, start, names), config.objective,
        config.tune.lane_clip))


def save_checkpoint(path, state):
    """Pickle `state` (its JAX arrays as numpy) to `path` atomically.

    Example (a round trip with `load_checkpoint`):

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tune.ckpt"
    >>> save_checkpoint(path, {"config_hash": "abc", "step": 5, "theta": jax.numpy.zeros(2)})
    >>> state = load_checkpoint(path, "abc")
    >>> state["step"], type(state["theta"]).__name__
    (5, 'ndarray')
    """
    saved = jax.tree_util.tree_map(
        lambda leaf: np.asarray(leaf) if isinstance(leaf, jax.Array) else leaf, state)
    payload = pickle.dumps(saved)

    def write(temporary):
        with open(temporary, "wb") as handle:
            handle.write(payload)

    atomic_write_bytes_via(path, write)


def load_checkpoint(path, digest):
    """The state a `save_checkpoint` wrote, refused (InputError) if unreadable or if its
    `config_hash` is not `digest` (another configuration or plant).

    Example:

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tune.ckpt"
    >>> save_checkpoint(path, {"config_hash": "abc", "step": 5})
    >>> load_checkpoint(path, "xyz")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: ...tune.ckpt belongs to another configuration; ...
    """
    try:
        with open(path, "rb") as handle:
            state = pickle.load(handle)
    except (OSError, pickle.UnpicklingError, EOFError) as error:
        raise InputError(f"{path}: cannot read the checkpoint ({error}); delete it to start "
                         "afresh") from None
    if state.get("config_hash") != digest:
        raise InputError(f"{path} belongs to another configuration; delete it or use another "
                         "--checkpoint")
    return state


def start_gains(config):
    """The tuning's start: the `start_gains` file if given, else the preset.

    Example (no file: the preset, here the thesis's universal gains):

    >>> from servopneu_jax.tune.config import (ObjectiveSection, ScenarioSection, TuneConfig,
    ...                                        TuneSection, ValidationSection)
    >>> config = TuneConfig(TuneSection(), ScenarioSection(), ObjectiveSection(),
    ...                     ValidationSection())
    >>> float(start_gains(config).K_pos)
    35.0
    """
    kind = config.tune.controller
    if config.tune.start_gains:
        file_kind, gains, _ = read_gains_json(config.tune.start_gains)
        if file_kind != kind:
            raise InputError(f"{config.tune.start_gains} holds {file_kind} gains, but [tune] "
                             f"controller is {kind}")
        return gains
    return preset_gains(kind, config.tune.preset)


def tune(config, out_path, checkpoint_path=None, params=None, progress=True, stop_after=None,
         record=None):
    """Run (or resume) a tuning; writes the gains JSON to `out_path` and returns its document.

    `config.tune.method` picks the gradient loop below or the random search
    (`random_search.py`, `steps` generations); `params` a `PlantParams` or a
    `plant.samples.PlantSamples` (robust tuning over plants). `stop_after`: leave after this
    many steps (generations) of this call (the checkpoint is written), as an interruption
    would; used by the tests of resume. `record`: a dict stored under the document's
    "tuning" (e.g. the plant it was tuned on).
    """
    params = thesis_params() if params is None else params
    kind, t, o = config.tune.controller, config.tune, config.objective
    names = tuned_names(config)
    start = start_gains(config)
    zero = [name for name in names if float(getattr(start, name)) == 0.0]
    if zero:
        raise InputError(f"tuned gains must start nonzero (log-parameterised): {zero}")
    checkpoint_path = checkpoint_path or f"{out_path}.checkpoint"
    if t.method == "random-search":
        return _tune_by_search(config, out_path, checkpoint_path, params, progress, stop_after,
                               record or {})
    digest = config_hash(config, params)
    schedule = optax.warmup_cosine_decay_schedule(
        0.0, t.learning_rate, max(t.warmup, 1), max(t.steps, t.warmup + 1), 0.1 * t.learning_rate)
    optimiser = optax.chain(optax.clip_by_global_norm(t.clip), optax.adam(schedule))
    batch = batch_gradient(config, params, start, names)

    if os.path.exists(checkpoint_path):
        state = load_checkpoint(checkpoint_path, digest)
        state["opt_state"] = jax.tree_util.tree_map(jnp.asarray, state["opt_state"])
    else:
        theta = jnp.zeros(len(names))
        first = validate(config, kind, start, params)
        state = {"config_hash": digest, "step": 0, "theta": np.zeros(len(names)),
                 "opt_state": optimiser.init(theta), "history": [], "rejected": 0,
                 "start_validation": first,
                 "best": {"step": 0, "theta": np.zeros(len(names)),
                          "score": validation_score(first, config.validation),
                          "validation": first},
                 "stale": 0, "stopped": False}
    resumed_at = state["step"]
    bar = Progress(t.steps - resumed_at, f"tuning {kind} ({len(names)} gains, from step "
                                         f"{resumed_at})", unit="steps", enabled=progress)
    began, done_here = time.perf_counter(), 0
    while state["step"] < t.steps and not state["stopped"]:
        step = state["step"]
        fraction = step / max(t.steps - 1, 1)
        temperature = o.ess_temperature_start * (o.ess_temperature_end
                                                 / o.ess_temperature_start) ** fraction
        scenarios = [jnp.asarray(a) for a in sample_batch(config, step)]
        value, gradient, diagnostics = batch(jnp.asarray(state["theta"]), *scenarios,
                                             temperature)
        record = {"step": step, "objective": float(value),
                  "finite_lanes": int(diagnostics["finite"].sum()),
                  "clipped_lanes": int(diagnostics["clipped"]),
                  "gradient_norm": float(jnp.linalg.norm(gradient))}
        if math.isfinite(record["objective"]) and bool(jnp.all(jnp.isfinite(gradient))):
            updates, opt_state = optimiser.update(gradient, state["opt_state"])
            state["theta"] = np.asarray(optax.apply_updates(jnp.asarray(state["theta"]),
                                                            updates))
            state["opt_state"] = opt_state
        else:  # rejected: theta and the optimiser state stay; no NaN in the JSON history
            state["rejected"] += 1
            record["rejected"] = True
            record.update({key: None for key in ("objective", "gradient_norm")
                           if not math.isfinite(record[key])})
        state["step"] = step + 1
        done_here += 1
        last = state["step"] == t.steps
        if state["step"] % t.validate_every == 0 or last:
            gains = gains_from_theta(jnp.asarray(state["theta"]), names, start)
            summaries = validate(config, kind, gains, params)
            score = validation_score(summaries, config.validation)
            record["validation_score"] = score
            record["validation"] = summaries
            if score < state["best"]["score"]:
                state["best"] = {"step": state["step"], "theta": np.array(state["theta"]),
                                 "score": score, "validation": summaries}
                state["stale"] = 0
            else:
                state["stale"] += 1
                state["stopped"] = state["stale"] >= t.patience
        state["history"].append(record)
        bar.update(state["step"] - resumed_at, f"J {float(value):.3g}"
                   + (f", validation {record['validation_score']:.3g}"
                      if "validation_score" in record else ""))
        if state["step"] % t.checkpoint_every == 0 or "validation_score" in record or last:
            save_checkpoint(checkpoint_path, state)
        if stop_after is not None and done_here >= stop_after:
            save_checkpoint(checkpoint_path, state)
            return None
    best = state["best"]
    gains = gains_from_theta(jnp.asarray(best["theta"]), names, start)
    document = {
        "controller": kind, "gains": gains_to_dict(gains),
        "tuning": {
            "seed": t.seed, "config": config.as_dict(), "tuned": list(names),
            "start_gains": gains_to_dict(start), "steps_done": state["step"],
            "stopped_early": bool(state["stopped"]), "rejected_steps": state["rejected"],
            "best_step": best["step"], "best_score": best["score"],
            "validation": best["validation"], "start_validation": state["start_validation"],
            "start_score": validation_score(state["start_validation"], config.validation),
            "wall_s_this_run": time.perf_counter() - began,
            "history": state["history"], "method": "adam", **(record or {}),
        },
    }
    write_gains_json(out_path, kind, gains, {"tuning": document["tuning"],
                                             **settings_record(config)})
    return document


def _tune_by_search(config, out_path, checkpoint_path, params, progress, stop_after, record):
    """`tune` with `[tune] method = "random-search"`: the same gains document."""
    from servopneu_jax.tune.random_search import random_search

    t = config.tune
    gains, report = random_search(
        config, t.steps * (t.population + 1) * t.batch, t.population, t.sigma, params,
        progress, validate_every=t.validate_every, checkpoint_path=checkpoint_path,
        stop_after=stop_after)
    if gains is None:
        return None
    kind = t.controller
    tuning = {
        "seed": t.seed, "config": config.as_dict(), "tuned": list(tuned_names(config)),
        "start_gains": gains_to_dict(start_gains(config)), "steps_done": report["generations"],
        "stopped_early": False, "rejected_steps": 0,
        "best_step": report["selected_generation"] + 1, "best_score": report["score"],
        "validation": report["validation"], "start_validation": report["start_validation"],
        "start_score": validation_score(report["start_validation"], config.validation),
        "wall_s_this_run": report["wall_s"], "history": report["history"],
        "method": "random-search", "simulations": report["simulations"],
        "explored": report["explored"], "explore_simulations": report["explore_simulations"],
        "selected": report["selected"],
        **record,
    }
    write_gains_json(out_path, kind, gains, {"tuning": tuning, **settings_record(config)})
    return {"controller": kind, "gains": gains_to_dict(gains), "tuning": tuning}

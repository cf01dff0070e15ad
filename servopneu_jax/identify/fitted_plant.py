"""The plant an identification result describes, and plausible plants around it.

Input: one or more result files of `servopneu identify friction` / `identify valve` (their
JSON: `params`, `stderr`, `identifiable`, `correlation`, ...). Output: the nominal plant
(`fitted_plant`: the base plant, by default the thesis's, with every fitted value put in) and
a batch of plants drawn from what the trace could and could not pin down (`sample_plants`):

- an *identified* parameter (verdict `identifiable`, a standard error) is drawn from the
  fit's Gauss-Newton distribution: log-normal around the fitted value with log-standard
  deviation stderr / value (the delta method; every plant parameter the fits return is
  positive except the valve edges u1_edge, u2_edge, drawn normal in volts), jointly with the
  other identified parameters of the same file through the fit's correlation matrix (made
  positive semi-definite by clipping its eigenvalues, since the file rounds it to 4 digits);
  plus an independent log-normal term of log-standard deviation s, the largest relative
  shift of that parameter in the fit's held-parameter check (refits with each held
  parameter halved and doubled, `identify.shooting.held_sensitivity`). The standard errors
  are conditional on the held values, which the trace could not fix; the check measures how
  much that matters (measured in tuning/from-trace/: alpha1 and v_s off by 2.7 % and 4.7 %,
  5-7 standard errors, shifts 2.1 % and 1.7 %);
- an *unidentified* one (verdict false, or held at its guess) is drawn log-uniformly over
  [value / R, value * R], R = `unidentified_range` (default 3): the trace says nothing
  about it, so the tuning must work over a range of it (a valve edge: uniformly within
  +- `UNIDENTIFIED_EDGE_V` = 0.5 V, about a tenth of the valve's 0-10 V span).

Sample 0 is always the nominal plant. `mass` and `offset` of a friction fit are not plant
parameters here: the payload is each scenario's own, and the offset is a measurement bias of
the trace. Decisions documented in `tuning/from-trace/README.md`; R and the sample count are
the `[plant]` section of a tuning configuration.
"""

import json
import math

import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax.identify.friction_fit import MODEL_PARAMETERS
from servopneu_jax.identify.valve_fit import VALVE_PARAMETERS
from servopneu_jax.io.errors import InputError
from servopneu_jax.plant.params import check_value, params_from_values, values_from_params
from servopneu_jax.plant.samples import PlantSamples

NOT_PLANT_PARAMETERS = ("mass", "offset")
#: fitted parameters that may be negative or zero: drawn on a linear scale
LINEAR_PLANT_PARAMETERS = ("u1_edge", "u2_edge")
UNIDENTIFIED_EDGE_V = 0.5
PLANT_PARAMETERS = tuple(MODEL_PARAMETERS["lugre"]) + VALVE_PARAMETERS


def read_fit(path):
    """The result document of an identification run, checked: (document, friction model or
    None for a valve fit). Refuses with `InputError` a file that is not such a result.

    Example (a friction fit's result; the payload is not a plant parameter):

    >>> import json, pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "fit.json"
    >>> _ = path.write_text(json.dumps({"model": "lugre", "params": {"alpha0": 25.0, "mass": 4.1},
    ...                                 "stderr": {"alpha0": 0.5}}))
    >>> document, model = read_fit(path)
    >>> model, document["params"]["alpha0"]
    ('lugre', 25.0)
    >>> read_fit("gains.json")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    servopneu_jax.io.errors.InputError: --plant gains.json: cannot read it ...
    """
    try:
        with open(path) as stream:
            document = json.load(stream)
    except OSError as error:
        raise InputError(f"--plant {path}: cannot read it ({error.strerror})") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise InputError(f"--plant {path}: not JSON ({error})") from None
    if not isinstance(document, dict) or not isinstance(document.get("params"), dict):
        raise InputError(f"--plant {path}: not an identification result (no 'params' object; "
                         "give the --out file of `servopneu identify friction` or `valve`)")
    names = [name for name in document["params"] if name not in NOT_PLANT_PARAMETERS]
    unknown = [name for name in names if name not in PLANT_PARAMETERS]
    if unknown or not names:
        raise InputError(f"--plant {path}: no plant parameters, or unknown ones {unknown}")
    for name in names:
        message = check_value(name, document["params"][name])
        if message:
            raise InputError(f"--plant {path}: {message}")
    for key in ("stderr", "identifiable", "correlation", "details"):
        if document.get(key) is not None and not isinstance(document[key], dict):
            raise InputError(f"--plant {path}: '{key}' must be an object")
    correlation = document.get("correlation") or {}
    if correlation:
        try:
            matrix = np.asarray(correlation["matrix"], dtype=float)
            ok = (matrix.shape == (len(correlation["names"]),) * 2
                  and bool(np.all(np.isfinite(matrix))))
        except (KeyError, TypeError, ValueError):
            ok = False
        if not ok:
            raise InputError(f"--plant {path}: 'correlation' must hold 'names' and a finite "
                             "square 'matrix' of as many rows")
    model = None
    if any(name in MODEL_PARAMETERS["lugre"] for name in names):
        model = document.get("model")
        if model not in MODEL_PARAMETERS:
            raise InputError(f"--plant {path}: friction model {model!r} is not one of "
                             f"{sorted(MODEL_PARAMETERS)}")
    return document, model


def fitted_values(documents, base_params):
    """(plant values by TOML key with every fit's parameters put in, friction model) for the
    (document, model) pairs of `read_fit`, on top of `base_params`.

    Example:

    >>> import json, pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "fit.json"
    >>> _ = path.write_text(json.dumps({"model": "lugre", "params": {"alpha0": 25.0, "mass": 4.1},
    ...                                 "stderr": {"alpha0": 0.5}}))
    >>> from servopneu_jax.plant.params import thesis_params
    >>> values, model = fitted_values([read_fit(path)], thesis_params())
    >>> values["alpha0"], values["alpha1"], values["m"], model
    (25.0, 18.495, 4.0, 'lugre')
    """
    values = values_from_params(base_params)
    model = base_params.friction.model
    for document, fit_model in documents:
        for name, value in document["params"].items():
            if name not in NOT_PLANT_PARAMETERS:
                values[name] = float(value)
        if fit_model is not None:  # the plant's friction law becomes the fitted one
            model = fit_model
    return values, model


def fitted_plant(documents, base_params):
    """The nominal plant of the fits (module docstring), a `PlantParams`.

    Example:

    >>> import json, pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "fit.json"
    >>> _ = path.write_text(json.dumps({"model": "lugre", "params": {"alpha0": 25.0, "mass": 4.1},
    ...                                 "stderr": {"alpha0": 0.5}}))
    >>> from servopneu_jax.plant.params import thesis_params
    >>> float(fitted_plant([read_fit(path)], thesis_params()).friction.alpha0)
    25.0
    """
    values, model = fitted_values(documents, base_params)
    return params_from_values(values, model)


def held_shifts(document):
    """name -> the largest relative shift of an identified parameter in the fit's
    held-parameter check (empty when the fit held nothing or skipped the check).

    Example (two refits with a held parameter halved and doubled moved alpha1 by 2.1 % and
    0.4 %):

    >>> document = {"details": {"passes": [
    ...     {"shifts": {"alpha1": {"max_relative_shift": 0.021}}},
    ...     {"shifts": {"alpha1": {"max_relative_shift": 0.004}}}]}}
    >>> held_shifts(document), held_shifts({})
    ({'alpha1': 0.021}, {})
    """
    shifts = {}
    for stage in (document.get("details") or {}).get("passes", []):
        for name, shift in (stage.get("shifts") or {}).items():
            shifts[name] = max(shifts.get(name, 0.0), float(shift["max_relative_shift"]))
    return shifts


def _unit_draws(document, names, count, rng):
    """Correlated standard-normal draws (count, len(names)) for the identified `names`."""
    correlation = document.get("correlation") or {}
    order = list(correlation.get("names", []))
    matrix = np.eye(len(names))
    if all(name in order for name in names) and correlation.get("matrix"):
        full = np.asarray(correlation["matrix"], dtype=float)
        where = [order.index(name) for name in names]
        matrix = full[np.ix_(where, where)]
    eigenvalues, vectors = np.linalg.eigh(0.5 * (matrix + matrix.T))
    root = vectors * np.sqrt(np.clip(eigenvalues, 0.0, None))
    return rng.standard_normal((count, len(names))) @ root.T


def sample_plants(documents, base_params, count=16, seed=0, unidentified_range=3.0):
    """`count` plants around the fits (module docstring): a `PlantSamples` and a list of the
    samples' fitted-parameter values (dicts by name) for the record.

    **Arguments:** `documents` (document, friction model) pairs of `read_fit`; `base_params`
    the plant the fits are put into; `count`; `seed`; `unidentified_range` R (> 1).

    Example (alpha0 identified to +-1 N, sigma0 not identified):

    >>> from servopneu_jax.plant.params import thesis_params
    >>> fit = {"params": {"alpha0": 25.0, "sigma0": 3e7}, "stderr": {"alpha0": 1.0},
    ...        "identifiable": {"alpha0": True, "sigma0": False}, "held": ["sigma0"]}
    >>> plants, table = sample_plants([(fit, "lugre")], thesis_params(), count=8)
    >>> plants.count, table[0]["alpha0"], 1e7 <= min(row["sigma0"] for row in table)
    (8, 25.0, True)
    """
    if count < 1:
        raise InputError(f"[plant] samples must be >= 1, got {count}")
    if not (math.isfinite(unidentified_range) and unidentified_range > 1.0):
        raise InputError(f"[plant] unidentified_range must be > 1, got {unidentified_range:g}")
    nominal, model = fitted_values(documents, base_params)
    rng = np.random.default_rng([seed, 7])
    rows = [dict(nominal) for _ in range(count)]
    log_r = math.log(unidentified_range)
    for document, _ in documents:
        names = [name for name in document["params"] if name not in NOT_PLANT_PARAMETERS]
        stderr = document.get("stderr") or {}
        identifiable = document.get("identifiable") or {}
        held = set(document.get("held") or ())
        known = [name for name in names if identifiable.get(name) and name not in held
                 and isinstance(stderr.get(name), (int, float)) and stderr[name] > 0]
        shifts = held_shifts(document)
        draws = _unit_draws(document, known, count, rng)
        structural = rng.standard_normal((count, len(names)))
        spread = rng.uniform(-1.0, 1.0, (count, len(names)))
        for row, z, w, u in zip(rows[1:], draws[1:], structural[1:], spread[1:]):
            for j, name in enumerate(names):
                value, linear = nominal[name], name in LINEAR_PLANT_PARAMETERS
                if name in known and linear:  # shifts of linear ones: relative to max(|v|, 1)
                    row[name] = (value + stderr[name] * z[known.index(name)]
                                 + shifts.get(name, 0.0) * max(abs(value), 1.0) * w[j])
                elif name in known:
                    row[name] = value * math.exp(stderr[name] / abs(value) * z[known.index(name)]
                                                 + shifts.get(name, 0.0) * w[j])
                elif linear:
                    row[name] = value + UNIDENTIFIED_EDGE_V * u[j]
                elif value > 0:
                    row[name] = value * math.exp(log_r * u[j])
        for row in rows:
            for name in LINEAR_PLANT_PARAMETERS:
                row[name] = min(max(row[name], 0.0), 10.0)
    plants = [params_from_values(row, model) for row in rows]
    stacked = jax.tree_util.tree_map(lambda *leaves: jnp.stack(leaves), *plants)
    fitted = sorted({name for document, _ in documents for name in document["params"]
                     if name not in NOT_PLANT_PARAMETERS})
    table = [{name: row[name] for name in fitted} for row in rows]
    return PlantSamples(stacked=stacked, count=count), table

"""Batched closed-loop sweeps over payload, start position and move amplitude.

One compiled function simulates a block of scenarios (`scenarios.py`) and reduces each to its
summary metrics on the device while it runs (`running_metrics.py`, the definitions of
`metrics.window_metrics`), so only a few numbers per scenario come back and memory is
bounded by the block, not by the grid or the duration.

Scale-out uses `jax.sharding`: a one-axis `Mesh` ("scenarios") over `jax.devices()` and
`NamedSharding(mesh, P("scenarios"))` on the scenario columns; under `jax.distributed`
(several processes, on one host or many) `jax.devices()` spans every process, each process
feeds and computes the shards of its own devices, and the rows are gathered with
`multihost_utils.process_allgather`. No scheduler of our own.

Why the results do not depend on the device count: every device always runs a block of
`lanes_per_device` scenarios (the grid is padded with copies of its last scenario and the
copies are dropped), scenario g sits at lane g mod lanes_per_device of its block whatever the
device count, and its noise key is `fold_in(key(seed), g)`. Each device therefore runs the
same program on the same numbers as a single device would.
"""

import collections
import dataclasses
import functools
import hashlib
import io
import math
import os
import time
import zipfile

import jax
import jax.numpy as jnp
import numpy as np
from jax.experimental import multihost_utils
from jax.sharding import Mesh, NamedSharding, PartitionSpec

from servopneu_jax.control.presets import build_controller, gains_to_dict, preset_gains
from servopneu_jax.io.atomic import atomic_write_bytes_via
from servopneu_jax.io.errors import InputError
from servopneu_jax.metrics import MetricSettings
from servopneu_jax.plant.models import get_model
from servopneu_jax.plant.params import thesis_params, with_mass
from servopneu_jax.plant.samples import plant_of_scenario
from servopneu_jax.progress import Progress
from servopneu_jax.routes import SAMPLE_TIME
from servopneu_jax.scenarios import ScenarioProfile, parse_values, scenario_grid
from servopneu_jax.sensors.kalman import KalmanEstimator
from servopneu_jax.sensors.measurement import Sensors
from servopneu_jax.sim.closed_loop import closed_loop_summary, simulate_closed_loop
from servopneu_jax.sim.integrator import FixedStepIntegrator

#: One value per scenario (SI; `unstable` as a bool, `hunting_count` over the two moves,
#: `max_settling_time_s` NaN if a move never settles, `nonfinite_time_s` NaN unless the
#: simulation went non-finite, which also makes the scenario unstable).
SUMMARY_COLUMNS = (
    "max_ess_m", "mean_ess_m", "ess_out_m", "ess_back_m", "max_overshoot_pct",
    "max_settling_time_s", "max_tracking_rms_m", "command_tv_V", "hunting_count", "unstable",
    "nonfinite_time_s",
)


def scenario_summary(moves, nonfinite_sample):
    """SUMMARY_COLUMNS of one scenario from its per-move metrics (`moves`: arrays of shape
    (moves,) under `metrics.window_metrics`' keys, as `closed_loop_summary` returns them) and
    its `nonfinite_sample` (jnp; jit- and vmap-safe).

    Example (two moves, 0.1 and 0.3 mm from their targets, nothing non-finite):

    >>> moves = {"ess_m": jnp.array([1e-4, 3e-4]), "overshoot_pct": jnp.array([0.5, 2.0]),
    ...          "settling_time_s": jnp.array([0.4, 0.5]), "tracking_rms_m": jnp.zeros(2),
    ...          "command_tv_V": jnp.array([10.0, 12.0]), "hunting": jnp.array([False, True]),
    ...          "unstable": jnp.array([False, False])}
    >>> summary = scenario_summary(moves, jnp.asarray(-1))
    >>> float(summary["max_ess_m"]), float(summary["command_tv_V"]), int(summary["hunting_count"])
    (0.0003, 22.0, 1)
    """
    ess = moves["ess_m"]
    failed = nonfinite_sample >= 0
    return {
        "max_ess_m": jnp.max(ess), "mean_ess_m": jnp.mean(ess),
        "ess_out_m": ess[0], "ess_back_m": ess[-1],
        "max_overshoot_pct": jnp.max(moves["overshoot_pct"]),
        "max_settling_time_s": jnp.max(moves["settling_time_s"]),  # NaN if any is NaN
        "max_tracking_rms_m": jnp.max(moves["tracking_rms_m"]),
        "command_tv_V": jnp.sum(moves["command_tv_V"]),
        "hunting_count": jnp.sum(moves["hunting"]),
        "unstable": jnp.any(moves["unstable"]) | failed,
        "nonfinite_time_s": jnp.where(failed, nonfinite_sample * SAMPLE_TIME, jnp.nan),
    }


def simulate_scenario(model, params, controller, gains, mass, x0, amplitude, unit, unit_rate,
                      key, **options):
    """The closed loop of one scenario (`scenarios.py`): x_ref = x0 + amplitude * unit,
    v_ref = amplitude * unit_rate, the plant's moving mass set to `mass` [kg]; `options` go to
    `simulate_closed_loop` (sensors, estimator, integrator). Returns the `ClosedLoopResult`.

    Example (a 20 mm move out and back at 8 kg, the profile of `ScenarioProfile(period=1.0)`):

    >>> from servopneu_jax.control.presets import build_controller, preset_gains
    >>> from servopneu_jax.plant.models import FullModel
    >>> from servopneu_jax.scenarios import ScenarioProfile
    >>> unit, unit_rate = ScenarioProfile(period=1.0).unit()
    >>> result = simulate_scenario(FullModel(), thesis_params(), build_controller("two-valve"),
    ...                            preset_gains("two-valve"), 8.0, 0.0, 0.02, unit, unit_rate,
    ...                            jax.random.key(0))
    >>> result.x_ref.shape, round(float(result.x_ref.max()), 6)
    ((2500,), 0.02)
    """
    return simulate_closed_loop(model, with_mass(params, mass), controller, gains,
                                x0 + amplitude * unit, amplitude * unit_rate, key, **options)


def scenario_lane(kind, gains, params, profile, seed=0, **options):
    """The per-scenario function (mass [kg], x0 [m], amplitude [m], index) -> summary dict,
    with `gains`, `params` and the noise `seed` fixed: `parameterised_lane` with its first
    three arguments given (the same computation; `options` as there).

    Example (one scenario's summary: 4 kg, a 20 mm move from mid-stroke, noise key 0):

    >>> from servopneu_jax.scenarios import ScenarioProfile
    >>> lane = scenario_lane("two-valve", preset_gains("two-valve"), thesis_params(),
    ...                      ScenarioProfile(period=1.0))
    >>> summary = jax.jit(lane)(4.0, 0.0, 0.02, 0)
    >>> float(summary["max_ess_m"]) < 1e-3, bool(summary["unstable"])
    (True, False)
    """
    lane = parameterised_lane(kind, profile, **options)
    return lambda mass, x0, amplitude, index: lane(gains, params, seed, mass, x0, amplitude,
                                                   index)


def parameterised_lane(kind, profile, model="full", sensors=Sensors(),
                       estimator=KalmanEstimator(), integrator=FixedStepIntegrator(),
                       settings=MetricSettings(), **controller_settings):
    """The per-scenario function (gains, params, seed, mass [kg], x0 [m], amplitude [m],
    index) -> summary dict.

    The scenario is `simulate_scenario`'s closed loop, reduced to its metrics while it runs
    (`closed_loop_summary`: no trajectory is kept, memory does not grow with the duration).
    Gains, plant parameters and the noise seed are arguments, not constants: one compilation
    serves all gains, plants of the same structure and seeds (a tuning's validations,
    `evaluate` on several gains files, a study's noise seeds; the persistent compilation
    cache then hits too). `params` may be a `plant.samples.PlantSamples`, and scenario
    `index` then runs on plant index mod count. The scenario's noise key is
    `fold_in(key(seed), index)`. `controller_settings` go to `build_controller` (e.g.
    strategy=1).

    Example (the lane of `scenario_lane`'s example, with the gains and plant as arguments):

    >>> from servopneu_jax.scenarios import ScenarioProfile
    >>> lane = jax.jit(parameterised_lane("two-valve", ScenarioProfile(period=1.0)))
    >>> summary = lane(preset_gains("two-valve"), thesis_params(), 0, 4.0, 0.0, 0.02, 0)
    >>> float(summary["max_ess_m"]) < 1e-3, bool(summary["unstable"])
    (True, False)
    """
    controller = build_controller(kind, **controller_settings)
    unit, unit_rate = (jnp.asarray(a) for a in profile.unit())
    windows = profile.windows()
    plant = get_model(model)

    def lane(gains, params, seed, mass, x0, amplitude, index):
        moves, nonfinite_sample = closed_loop_summary(
            plant, with_mass(plant_of_scenario(params, index), mass), controller, gains, x0,
            amplitude, unit, unit_rate, jax.random.fold_in(jax.random.key(seed), index),
            windows, sensors=sensors, estimator=estimator, integrator=integrator,
            settings=settings)
        return scenario_summary(moves, nonfinite_sample)

    return lane


@dataclasses.dataclass(frozen=True)
class SweepResult:
    """`columns` (name -> numpy array, one entry per scenario of `grid`, SUMMARY_COLUMNS),
    the timings `compile_s` (the block program's compile time, measured when this process
    first compiled it) and `run_s` [s], the `devices` and `processes` used, and the
    `lanes_per_device` of each block.

    Example (a sweep of two payloads):

    >>> from servopneu_jax.scenarios import ScenarioProfile, scenario_grid
    >>> grid = scenario_grid([2.0, 8.0], [0.0], [0.02], ScenarioProfile(period=1.0))
    >>> result = run_sweep(grid, progress=False)
    >>> result.columns["max_ess_m"].shape, result.devices, result.lanes_per_device
    ((2,), 1, 2)
    """

    grid: object
    columns: dict
    compile_s: float
    run_s: float
    devices: int
    processes: int
    lanes_per_device: int

    def rows(self):
        """The CSV columns: mass_kg, x0_m, amplitude_m (signed, as made), mirrored, then
        SUMMARY_COLUMNS.

        Example:

        >>> from servopneu_jax.scenarios import ScenarioProfile, scenario_grid
        >>> grid = scenario_grid([2.0, 8.0], [0.0], [0.02], ScenarioProfile(period=1.0))
        >>> rows = run_sweep(grid, progress=False).rows()
        >>> list(rows)[:5], rows["mass_kg"].tolist()
        (['mass_kg', 'x0_m', 'amplitude_m', 'mirrored', 'max_ess_m'], [2.0, 8.0])
        """
        return {"mass_kg": self.grid.mass, "x0_m": self.grid.x0,
                "amplitude_m": self.grid.amplitude, "mirrored": self.grid.mirrored,
                **self.columns}


def scenario_mesh(devices=None):
    """A one-axis mesh ("scenarios") over `devices` (default: every device of every process).

    Example (on this machine's devices):

    >>> mesh = scenario_mesh()
    >>> mesh.axis_names, mesh.devices.size == len(jax.devices())
    (('scenarios',), True)
    """
    devices = jax.devices() if devices is None else devices
    return Mesh(np.asarray(devices), ("scenarios",))


def _global_array(host, sharding):
    """A global array from a host array every process holds whole; each process supplies the
    shards of its own devices."""
    return jax.make_array_from_callback(host.shape, sharding, lambda index: host[index])


def _to_host(tree):
    if jax.process_count() > 1:
        return multihost_utils.process_allgather(tree, tiled=True)
    return jax.tree_util.tree_map(np.asarray, tree)


def sweep_digest(grid, kind, gains, params, seed, block, n_devices, lane_options):
    """A hash of everything a sweep's rows depend on: a checkpoint resumes only its own sweep.

    Example (another noise seed is another sweep):

    >>> from servopneu_jax.scenarios import ScenarioProfile, scenario_grid
    >>> grid = scenario_grid([2.0, 8.0], [0.0], [0.02], ScenarioProfile(period=1.0))
    >>> gains, params = preset_gains("two-valve"), thesis_params()
    >>> digests = [sweep_digest(grid, "two-valve", gains, params, seed, 2, 1, {})
    ...            for seed in (0, 0, 1)]
    >>> len(digests[0]), digests[0] == digests[1], digests[0] == digests[2]
    (16, True, False)
    """
    digest = hashlib.sha256()
    for column in (grid.mass, grid.x0, grid.amplitude):
        digest.update(np.ascontiguousarray(column, dtype=float).tobytes())
    leaves, treedef = jax.tree_util.tree_flatten(params)
    for leaf in leaves:
        digest.update(np.asarray(leaf).tobytes())
    digest.update(repr((kind, sorted(gains_to_dict(gains).items()), grid.profile, seed, block,
                        n_devices, str(treedef), sorted(lane_options.items()),
                        str(jnp.asarray(0.0).dtype))).encode())
    return digest.hexdigest()[:16]


def _load_checkpoint(path, digest):
    """The finished blocks' rows of a checkpoint of this sweep ([] when there is none).
    An unreadable file or another sweep's checkpoint is refused, not overwritten (as the
    tuning's checkpoint is)."""
    if path is None or not os.path.exists(path):
        return []
    try:
        with np.load(path) as saved:
            found, steps = str(saved["digest"]), int(saved["steps"])
            parts = [{name: saved[f"{k}:{name}"] for name in SUMMARY_COLUMNS}
                     for k in range(steps)]
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as error:
        raise InputError(f"{path}: cannot read the sweep checkpoint ({error}); delete it to "
                         "start afresh") from None
    if found != digest:
        raise InputError(f"{path} belongs to another sweep (other grid, gains, plant, seed or "
                         "options); delete it or give another --checkpoint")
    return parts


def _save_checkpoint(path, digest, parts):
    arrays = {f"{k}:{name}": part[name] for k, part in enumerate(parts) for name in part}
    buffer = io.BytesIO()
    np.savez(buffer, digest=np.asarray(digest), steps=np.asarray(len(parts)), **arrays)

    def write(temporary):
        with open(temporary, "wb") as stream:
            stream.write(buffer.getvalue())

    atomic_write_bytes_via(path, write)


def _block_program(kind, profile, mesh, lane_options):
    """The jitted program of one block: (gains, params, seed, mass, x0, amplitude, index
    columns) -> summary columns, the lane vmapped over the block and mapped over the mesh."""
    lane = parameterised_lane(kind, profile, **lane_options)
    spec, whole = PartitionSpec("scenarios"), PartitionSpec()
    # shard_map: each device runs the unpartitioned vmapped lane on its block, exactly the
    # program one device runs; the gains and the plant are replicated on every device (global
    # arrays, as every process holds them whole). check_vma=False: the scan carries start from
    # constants (the controller's initial state) that are the same on every device, which the
    # varying-axes check would reject although the computation is per device.
    return jax.jit(jax.shard_map(jax.vmap(lane, in_axes=(None, None, None, 0, 0, 0, 0)),
                                 mesh=mesh,
                                 in_specs=(whole, whole, whole, spec, spec, spec, spec),
                                 out_specs=spec, check_vma=False))


@functools.lru_cache(maxsize=32)
def _kept_block_program(kind, profile, mesh, float_type, options):
    """`_block_program`, kept across sweeps of the same controller, profile, mesh,
    precision and options, so that `_compiled_block` finds its compilation again."""
    return _block_program(kind, profile, mesh, dict(options))


#: (program, the arguments' structure, shapes, dtypes and shardings) -> (compiled, compile_s);
#: at most `_KEPT_COMPILATIONS`, the oldest dropped first
_compilations = collections.OrderedDict()
_KEPT_COMPILATIONS = 32


def _compile(batched, arguments):
    """`batched` compiled for `arguments`, and the seconds the compilation took."""
    started = time.perf_counter()
    compiled = batched.lower(*arguments).compile()
    return compiled, time.perf_counter() - started


def _compiled_block(batched, arguments):
    """`_compile(batched, arguments)`, kept across sweeps: a `Lowered.compile()` is not cached
    by jit, and a study that runs many gains and noise seeds on the same grids
    (`tuning/micro_steps/study.py`'s seed table: 35 rows) compiled once per sweep, 13 s
    each. The compile time reported is the program's own, measured when it was compiled (by
    this sweep or an earlier one of this process)."""
    leaves, structure = jax.tree_util.tree_flatten(arguments)
    key = (batched, structure, tuple((leaf.shape, leaf.dtype, leaf.sharding) for leaf in leaves))
    if key not in _compilations:
        _compilations[key] = _compile(batched, arguments)
        while len(_compilations) > _KEPT_COMPILATIONS:
            _compilations.popitem(last=False)
    _compilations.move_to_end(key)
    return _compilations[key]


def run_sweep(grid, kind="two-valve", gains=None, params=None, *, seed=0, lanes_per_device=64,
              devices=None, progress=True, repeats=1, checkpoint=None, stop_after=None,
              **lane_options):
    """Simulate every scenario of `grid` and return a `SweepResult`.

    **Arguments:** `grid` a `ScenarioGrid`; `kind` 'two-valve' | 'classical' and its `gains`
    (default: the universal preset); `params` the plant (default: the thesis's; the mass is
    each scenario's); `seed` the noise seed; `lanes_per_device` scenarios per device per block
    (memory grows with it; grids smaller than one block use a block of the grid's size);
    `devices` (default all); `progress` print a progress line with an ETA on stderr (first
    process only); `repeats` run the compiled sweep this many times and report the fastest
    (benchmarks); `checkpoint` a file to which the finished blocks' rows are saved after each
    block, and from which a run of the same sweep (`sweep_digest`) resumes; a single-process
    run only (with several processes it is ignored); `stop_after` blocks, then return None
    (tests of the resume); `lane_options` go to `scenario_lane` (model, sensors, ...).

    Each block's rows depend only on its scenarios and the seed (scenario g's noise key is
    fold_in(seed, g)), so a resumed sweep gives the same rows bit for bit.

    Example (the thesis's two-valve controller, 20 mm out and back at 2 and 8 kg):

    >>> from servopneu_jax.scenarios import ScenarioProfile, scenario_grid
    >>> grid = scenario_grid([2.0, 8.0], [0.0], [0.02], ScenarioProfile(period=1.0))
    >>> result = run_sweep(grid, progress=False)
    >>> bool(result.columns["max_ess_m"].max() < 1e-3), result.columns["unstable"].tolist()
    (True, [False, False])
    """
    gains = preset_gains(kind) if gains is None else gains
    params = thesis_params() if params is None else params
    mesh = scenario_mesh(devices)
    n_devices = mesh.devices.size
    block = max(1, min(int(lanes_per_device), len(grid)))
    per_step = block * n_devices
    steps = math.ceil(len(grid) / per_step)
    index = np.minimum(np.arange(steps * per_step), len(grid) - 1)
    float_type = jnp.asarray(0.0).dtype
    host = (grid.mass[index].astype(float_type), grid.x0[index].astype(float_type),
            grid.amplitude[index].astype(float_type), index.astype(np.int32))
    try:
        batched = _kept_block_program(kind, grid.profile, mesh, float_type,
                                      tuple(sorted(lane_options.items())))
        compile_block = _compiled_block
    except TypeError:  # an option that cannot be hashed (an array field): built afresh, and
        # compiled afresh (a program no later sweep meets would only fill _compilations)
        batched = _block_program(kind, grid.profile, mesh, lane_options)
        compile_block = _compile
    sharding = NamedSharding(mesh, PartitionSpec("scenarios"))
    replicated = NamedSharding(mesh, PartitionSpec())
    # the seed as the default integer type, as jax.random.key(int) reads a Python int
    gains_plant_seed = jax.tree_util.tree_map(
        lambda leaf: _global_array(np.asarray(jnp.asarray(leaf)), replicated),
        (gains, params, seed))

    def chunk(step):
        part = slice(step * per_step, (step + 1) * per_step)
        return [_global_array(column[part], sharding) for column in host]

    if jax.process_count() > 1:
        checkpoint = None
    digest = sweep_digest(grid, kind, gains, params, seed, block, n_devices, lane_options)
    resumed = _load_checkpoint(checkpoint, digest)  # refused before the compile
    compiled, compile_s = compile_block(batched, (*gains_plant_seed, *chunk(0)))
    run_s = float("inf")
    for _ in range(repeats):
        bar = Progress(steps, f"sweep of {len(grid)} scenarios on {n_devices} device(s)",
                       enabled=bool(progress) and jax.process_index() == 0)
        bar.start()
        parts = list(resumed)
        for step in range(len(parts), steps):
            if stop_after is not None and step >= stop_after:
                return None
            parts.append(_to_host(compiled(*gains_plant_seed, *chunk(step))))
            if checkpoint is not None:
                _save_checkpoint(checkpoint, digest, parts)
            bar.update(step + 1)
        run_s = min(run_s, time.perf_counter() - bar.started)
    columns = {name: np.concatenate([part[name] for part in parts])[: len(grid)]
               for name in SUMMARY_COLUMNS}
    return SweepResult(grid=grid, columns=columns, compile_s=compile_s, run_s=run_s,
                       devices=n_devices, processes=jax.process_count(), lanes_per_device=block)


#: The keys of `sweep_summary` that are measurements of the controller (no timings), so a
#: result document built from them is the same on every machine.
METRIC_SUMMARY_KEYS = ("scenarios", "max_ess_m", "mean_ess_m", "max_overshoot_pct",
                       "unstable_count", "hunting_count", "nonfinite_count", "mirrored_count",
                       "mean_command_tv_V", "worst")


def sweep_summary(result):
    """The summary of a `SweepResult` (SI): worst and mean e_ss, counts, the command activity
    (`mean_command_tv_V`: each scenario's total variation sum |du_A| + |du_B|, averaged over
    the scenarios), timings.

    Example:

    >>> from servopneu_jax.scenarios import ScenarioProfile, scenario_grid
    >>> grid = scenario_grid([2.0, 8.0], [0.0], [0.02], ScenarioProfile(period=1.0))
    >>> summary = sweep_summary(run_sweep(grid, progress=False))
    >>> summary["scenarios"], summary["unstable_count"], summary["worst"]["x0_m"]
    (2, 0, 0.0)
    """
    rows = result.rows()
    worst = int(np.nanargmax(rows["max_ess_m"]))
    simulated = len(result.grid) * result.grid.profile.duration
    return {
        "scenarios": len(result.grid),
        "max_ess_m": float(rows["max_ess_m"][worst]),
        "mean_ess_m": float(np.mean(rows["mean_ess_m"])),
        "max_overshoot_pct": float(np.max(rows["max_overshoot_pct"])),
        "unstable_count": int(np.sum(rows["unstable"])),
        "hunting_count": int(np.sum(rows["hunting_count"] > 0)),
        "nonfinite_count": int(np.sum(np.isfinite(rows["nonfinite_time_s"]))),
        "mirrored_count": int(np.sum(rows["mirrored"])),
        "mean_command_tv_V": float(np.mean(rows["command_tv_V"])),
        "worst": {"mass_kg": float(rows["mass_kg"][worst]), "x0_m": float(rows["x0_m"][worst]),
                  "amplitude_m": float(rows["amplitude_m"][worst])},
        "compile_s": result.compile_s, "run_s": result.run_s,
        "sim_seconds_per_second": simulated / result.run_s,
        "devices": result.devices, "processes": result.processes,
    }


def evaluate_gains(kind, gains, params, masses, positions, amplitudes, shapes, dwell, seed,
                   **lane_options):
    """Exact metrics of `gains` on the grid masses x positions x amplitudes (lists as in
    `scenarios.parse_values`), one sweep per shape: {shape: METRIC_SUMMARY_KEYS};
    `lane_options` go to `run_sweep` (e.g. volume_scaling=True).

    Example (what `servopneu evaluate` prints, here on a grid of two scenarios):

    >>> summaries = evaluate_gains("two-valve", preset_gains("two-valve"), thesis_params(),
    ...                            "2,8", "0", "0.02", ("scurve",), 1.0, 0)
    >>> list(summaries), summaries["scurve"]["scenarios"], summaries["scurve"]["hunting_count"]
    (['scurve'], 2, 0)
    """
    lists = [parse_values(values, name) for values, name in
             ((masses, "masses"), (positions, "positions"), (amplitudes, "amplitudes"))]
    summaries = {}
    for shape in shapes:
        grid = scenario_grid(*lists, ScenarioProfile(shape=shape, period=dwell))
        summary = sweep_summary(run_sweep(grid, kind, gains, params, seed=seed, progress=False,
                                          **lane_options))
        summaries[shape] = {key: summary[key] for key in METRIC_SUMMARY_KEYS}
    return summaries

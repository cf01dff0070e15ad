"""The sampled closed loop of chapter 3: sensors -> Kalman -> controller -> valves -> plant.

One `lax.scan` over 1 kHz samples. At sample k (time t_k = k T):
1. the encoder reads x(t_k); the pressure channels give their filter outputs y_k;
2. the Kalman filter predicts and corrects with the encoder reading;
3. the controller computes u_A, u_B from the `Observation` only (never the true state);
4. the commands are saturated to 0-10 V and held over [t_k, t_k+1) (zero-order hold) while
   the plant is integrated by the fixed-step integrator;
5. the pressure filters integrate the noisy samples p(t_k) + w_k over the same interval.
No computation delay is modelled beyond the sample-and-hold. Noise comes from one explicit
`jax.random` key (split per sample): the same key gives the same trajectory.
"""

import equinox as eqx
import jax
import jax.numpy as jnp

from servopneu_jax.control.observation import Observation, saturate
from servopneu_jax.metrics import MetricSettings
from servopneu_jax.plant.equilibrium import rest_state
from servopneu_jax.running_metrics import RunningMoveMetrics
from servopneu_jax.sensors.kalman import KalmanEstimator
from servopneu_jax.sensors.measurement import Sensors
from servopneu_jax.sim.finite import keep_last_finite
from servopneu_jax.sim.integrator import FixedStepIntegrator


class ClosedLoopResult(eqx.Module):
    """Trajectory of a closed-loop run over N samples.

    **Fields:** `states` true `PlantState`, shape (N + 1,) (initial state first); `x_measured`
    encoder readings (N,); `p_A_measured`, `p_B_measured` filtered pressure readings (N,);
    `estimates` Kalman (x, v, a), shape (N, 3); `u_A`, `u_B` the held commands (N,); `x_ref`,
    `v_ref` (N,); `controller_states` the controller's state after each sample (N,);
    `nonfinite_sample` the index in `states` of the first non-finite plant state (-1 if none;
    from then on the last finite state is repeated), as in `OpenLoopResult`.

    Example (0.5 s at rest: 500 samples, 501 states):

    >>> from servopneu_jax.control.presets import build_controller, preset_gains
    >>> from servopneu_jax.plant.models import FullModel
    >>> from servopneu_jax.plant.params import thesis_params
    >>> result = simulate_closed_loop(FullModel(), thesis_params(), build_controller("two-valve"),
    ...                               preset_gains("two-valve"), jnp.zeros(500), jnp.zeros(500),
    ...                               jax.random.key(0))
    >>> result.states.x.shape, result.u_A.shape, result.estimates.shape
    ((501,), (500,), (500, 3))
    """

    states: object
    x_measured: jnp.ndarray
    p_A_measured: jnp.ndarray
    p_B_measured: jnp.ndarray
    estimates: jnp.ndarray
    u_A: jnp.ndarray
    u_B: jnp.ndarray
    x_ref: jnp.ndarray
    v_ref: jnp.ndarray
    controller_states: object
    nonfinite_sample: jnp.ndarray


def initial_rest_state(params, controller, x0):
    """The plant at rest at x0 [m] under the controller's forward equilibrium commands.

    Example (Table 2.4's commands, 50 mm forward of mid-stroke):

    >>> from servopneu_jax.control.presets import build_controller, preset_gains
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params, controller = thesis_params(), build_controller("two-valve")
    >>> state = initial_rest_state(params, controller, 0.05)
    >>> float(state.x), float(state.v), round(float(state.p_A) / 1e5, 2)
    (0.05, 0.0, 2.75)
    """
    u_A0, u_B0 = controller.rest_commands()
    return rest_state(u_A0, u_B0, params, x=x0).state


def sample_commands(sensors, estimator, controller, gains, state, filtered, estimate,
                    control_state, references, sample_key, sample_time):
    """Steps 1-3 and 5 of the module docstring at one sample: what the controller sends.

    `state` the true `PlantState` at t_k; `filtered` the pressure filters' outputs (2,);
    `estimate` the `EstimatorState`; `references` (x_ref, v_ref, x_ref of the previous sample).
    Returns ((u_A, u_B) saturated [V], (filtered at t_k+1, estimate, controller state),
    (encoder reading, pressure readings (2,))). The plant step (4) is the caller's.

    Example (ideal sensors, the reference 1 mm ahead of the piston at rest):

    >>> from servopneu_jax.control.presets import build_controller, preset_gains
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params, controller = thesis_params(), build_controller("two-valve")
    >>> from servopneu_jax.sensors.kalman import KalmanEstimator
    >>> from servopneu_jax.sensors.measurement import Sensors
    >>> sensors, estimator = Sensors(ideal=True), KalmanEstimator()
    >>> state = initial_rest_state(params, controller, 0.05)
    >>> filtered, estimate, control = initial_loop_state(sensors, estimator, controller, state)
    >>> (u_A, u_B), _, (x_read, _) = sample_commands(
    ...     sensors, estimator, controller, preset_gains("two-valve"), state, filtered,
    ...     estimate, control, (0.051, 0.0, 0.051), jax.random.key(0), 1e-3)
    >>> round(float(u_A), 3), round(float(u_B), 3), float(x_read)
    (4.463, 3.008, 0.05)
    """
    xr, vr, xr_prev = references
    x_read = sensors.encoder(state.x)
    p_true = jnp.stack([state.p_A, state.p_B])
    p_read = sensors.pressure_reading(filtered, p_true)
    estimate = estimator.step(estimate, x_read)
    obs = Observation(x=x_read, p_A=p_read[0], p_B=p_read[1], v_hat=estimate.mean[1],
                      a_hat=estimate.mean[2], x_ref=xr, v_ref=vr, x_ref_prev=xr_prev)
    control_state, (u_A, u_B) = controller.step(gains, control_state, obs)
    u_A, u_B = saturate(u_A), saturate(u_B)
    raw = p_true + sensors.pressure_noise(sample_key, (2,))
    filtered = sensors.filter_step(filtered, raw, sample_time)
    return (u_A, u_B), (filtered, estimate, control_state), (x_read, p_read)


def initial_loop_state(sensors, estimator, controller, initial_state):
    """(filters, estimate, controller state) at the first sample, from the initial plant state.

    Example (the filters start at the true pressures, the estimate at the encoder reading):

    >>> from servopneu_jax.control.presets import build_controller, preset_gains
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params, controller = thesis_params(), build_controller("two-valve")
    >>> from servopneu_jax.sensors.kalman import KalmanEstimator
    >>> from servopneu_jax.sensors.measurement import Sensors
    >>> state = initial_rest_state(params, controller, 0.05)
    >>> filtered, estimate, _ = initial_loop_state(Sensors(), KalmanEstimator(), controller, state)
    >>> float(filtered[0]) == float(state.p_A), estimate.mean.tolist()
    (True, [0.05, 0.0, 0.0])
    """
    filtered0 = jnp.stack([initial_state.p_A, initial_state.p_B])
    return filtered0, estimator.init(sensors.encoder(initial_state.x)), controller.init()


def simulate_closed_loop(
    model, params, controller, gains, x_ref, v_ref, key, initial_state=None, F_ext=None, *,
    sensors=Sensors(), estimator=KalmanEstimator(), integrator=FixedStepIntegrator(),
):
    """Simulate the closed loop along a sampled reference.

    **Arguments:** `model` (`FullModel()` / `ReducedModel()`); `params` (`PlantParams`);
    `controller` (`ClassicalPID` / `TwoValveController`) and its `gains`; `x_ref` [m], `v_ref`
    [m/s], shape (N,), one value per 1 ms sample; `key` a `jax.random` key for the sensor
    noise; `initial_state` (default: at rest at x_ref[0], `initial_rest_state`); `F_ext` [N],
    shape (N,) or None; `sensors`, `estimator`, `integrator`.

    **Returns:** `ClosedLoopResult`. Works under `jit`, `vmap` (masses, positions, gains,
    keys) and `grad`; the scan body is checkpointed (bounded reverse-mode memory).

    Example (a 20 mm S-curve with the thesis's two-valve controller at 4 kg):

    >>> import jax
    >>> from servopneu_jax.control.presets import build_controller, preset_gains
    >>> from servopneu_jax.plant.models import FullModel
    >>> from servopneu_jax.plant.params import thesis_params
    >>> from servopneu_jax.routes import route_from_targets
    >>> route = route_from_targets([0.02], period=1.0).sampled()
    >>> result = simulate_closed_loop(FullModel(), thesis_params(), build_controller("two-valve"),
    ...                               preset_gains("two-valve"), route.x_ref, route.v_ref,
    ...                               jax.random.key(0))
    >>> abs(float(result.states.x[-1]) - 0.02) < 1e-3
    True
    """
    x_ref, v_ref = jnp.asarray(x_ref), jnp.asarray(v_ref)
    if initial_state is None:
        initial_state = initial_rest_state(params, controller, x_ref[0])
    F_ext = jnp.zeros_like(x_ref) if F_ext is None else jnp.asarray(F_ext)
    x_ref_prev = jnp.concatenate([x_ref[:1], x_ref[:-1]])
    samples = (x_ref, v_ref, x_ref_prev, F_ext)

    def emit(acc, k, x_ref_k, state, new_state, x_read, p_read, estimate, u_A, u_B,
             control_state):
        return acc, (new_state, x_read, p_read, estimate.mean, u_A, u_B, control_state)

    failed_at, _, out = _scan_loop(model, params, controller, gains, samples, x_ref.shape[0],
                                   lambda k, sample: sample, key, initial_state, sensors,
                                   estimator, integrator, emit, None)
    states, x_read, p_read, means, u_A, u_B, control_states = out
    states = jax.tree_util.tree_map(
        lambda first, rest: jnp.concatenate([first[None], rest]), initial_state, states)
    return ClosedLoopResult(
        states=states, x_measured=x_read, p_A_measured=p_read[:, 0], p_B_measured=p_read[:, 1],
        estimates=means, u_A=u_A, u_B=u_B, x_ref=x_ref, v_ref=v_ref,
        controller_states=control_states, nonfinite_sample=failed_at,
    )


def closed_loop_summary(
    model, params, controller, gains, x0, amplitude, unit, unit_rate, key, windows, *,
    sensors=Sensors(), estimator=KalmanEstimator(), integrator=FixedStepIntegrator(),
    settings=MetricSettings(),
):
    """The per-move metrics of a scenario's closed loop, without keeping its trajectory.

    The same simulation, sample for sample, as `simulate_closed_loop` along
    x_ref = x0 + amplitude * unit, v_ref = amplitude * unit_rate (`x0` [m], `amplitude` [m];
    `unit`, `unit_rate` [1/s] the (N,) profile a batch of scenarios shares, from rest at x0,
    no external force), but each sample only updates a `running_metrics.RunningMoveMetrics`
    over the static move `windows` ((start, end, next_start), `metrics.find_moves`) and the
    references are formed at the sample: under `vmap` over x0 and amplitude nothing of length
    N is held per scenario, so memory does not grow with the duration. (Formed at the
    sample, a reference can differ from the stored array's by round-off; the metrics agree
    to 1e-12 relative, `tests/test_sweep.py`.)

    **Returns:** (per-move metrics, a dict of arrays of shape (moves,) as
    `RunningMoveMetrics.finish` gives them; `nonfinite_sample` as in `ClosedLoopResult`).

    Example (a 20 mm S-curve out and back at 4 kg with the thesis's two-valve controller):

    >>> from servopneu_jax.control.presets import build_controller, preset_gains
    >>> from servopneu_jax.plant.params import thesis_params
    >>> params, controller = thesis_params(), build_controller("two-valve")
    >>> from servopneu_jax.plant.models import FullModel
    >>> from servopneu_jax.scenarios import ScenarioProfile
    >>> profile = ScenarioProfile(period=1.0)
    >>> unit, unit_rate = profile.unit()
    >>> moves, nonfinite = closed_loop_summary(
    ...     FullModel(), params, controller, preset_gains("two-valve"), 0.0, 0.02, unit,
    ...     unit_rate, jax.random.key(0), profile.windows())
    >>> moves["ess_m"].shape, bool(moves["ess_m"].max() < 1e-3), int(nonfinite)
    ((2,), True, -1)
    """
    unit, unit_rate = jnp.asarray(unit), jnp.asarray(unit_rate)
    before, end = RunningMoveMetrics.set_point_samples(windows)
    running = RunningMoveMetrics(windows, x0 + amplitude * unit[before],
                                 x0 + amplitude * unit[end], settings)

    def sample_inputs(k, _):
        x_ref_k = x0 + amplitude * unit[k]
        return (x_ref_k, amplitude * unit_rate[k],
                x0 + amplitude * unit[jnp.maximum(k - 1, 0)], jnp.zeros_like(x_ref_k))

    def accumulate(acc, k, x_ref_k, state, new_state, x_read, p_read, estimate, u_A, u_B,
                   control_state):
        return running.update(acc, k, new_state.x, state.x, x_ref_k, jnp.stack([u_A, u_B])), None

    initial_state = initial_rest_state(params, controller, x0 + amplitude * unit[0])
    failed_at, acc, _ = _scan_loop(model, params, controller, gains, None, unit.shape[0],
                                   sample_inputs, key, initial_state, sensors, estimator,
                                   integrator, accumulate, running.init())
    return running.finish(acc), failed_at


def _scan_loop(model, params, controller, gains, samples, length, sample_inputs, key,
               initial_state, sensors, estimator, integrator, record, acc0):
    """The scan of the module docstring over `length` samples (`samples`: scanned arrays or
    None; `sample_inputs(k, slice of samples)` gives sample k's (x_ref, v_ref, x_ref of sample
    k-1, external force); k is carried, so nothing of length N need exist). The noise
    key of sample k is fold_in(key, k), which equals jax.random.split(key, N)[k] under JAX's
    default partitionable threefry (tests/test_closed_loop.py checks it). At each sample
    `record(acc, k, x_ref, state, new_state, x_read, p_read, estimate, u_A, u_B,
    control_state)` returns (acc, what the scan emits) (`state` the plant before the sample's hold,
    `new_state` after it, kept finite). Returns (nonfinite_sample, final acc, emitted)."""
    T = integrator.sample_time

    @jax.checkpoint
    def body(carry, sample):
        state, filtered, estimate, control_state, failed_at, k, acc = carry
        xr, vr, xr_prev, force = sample_inputs(k, sample)
        (u_A, u_B), (filtered, estimate, control_state), (x_read, p_read) = sample_commands(
            sensors, estimator, controller, gains, state, filtered, estimate, control_state,
            (xr, vr, xr_prev), jax.random.fold_in(key, k), T)
        new_state = integrator.step(model, state, u_A, u_B, force, params)
        new_state, failed_at = keep_last_finite(new_state, state, failed_at, k + 1)
        acc, out = record(acc, k, xr, state, new_state, x_read, p_read, estimate, u_A, u_B,
                          control_state)
        return (new_state, filtered, estimate, control_state, failed_at, k + 1, acc), out

    filtered0, estimate0, control0 = initial_loop_state(sensors, estimator, controller,
                                                        initial_state)
    carry0 = (initial_state, filtered0, estimate0, control0, jnp.asarray(-1), jnp.asarray(0),
              acc0)
    carry, out = jax.lax.scan(body, carry0, samples, length=length)
    return carry[4], carry[6], out

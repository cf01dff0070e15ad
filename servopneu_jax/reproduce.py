"""Reproduction of the thesis's chapter 4: Tables 4.1-4.3 and the section 4.5 sweep.

Each test is a route, a payload and a tuning; both controllers run it with the same sensor
noise seed. The tests of one controller run as one vmapped batch (one compilation): routes
are padded to the longest one and every lane is cut back to its own length before it is
measured, which is exact because the simulation is causal.
"""

import dataclasses

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax.control.presets import build_controller, preset_gains
from servopneu_jax.io.errors import InputError
from servopneu_jax.metrics import result_metrics
from servopneu_jax.plant.models import get_model
from servopneu_jax.plant.params import with_mass
from servopneu_jax.routes import Route, sweep_route, thesis_route
from servopneu_jax.sim.closed_loop import simulate_closed_loop


@dataclasses.dataclass(frozen=True)
class ThesisTest:
    """One chapter-4 test: `name`, `route`, payload `mass` [kg], two-valve `preset`.

    Example (the section-4.5 sweep with the specific tuning of Table 4.4):

    >>> test = thesis_tests()[-1]
    >>> test.name, test.mass, test.preset
    ('sweep_4kg_specific', 4.0, 'specific')
    """

    name: str
    route: object
    mass: float
    preset: str = "universal"


def thesis_tests():
    """The seven tests of Tables 4.1-4.3 and section 4.5 (routes: `servopneu_jax.routes`).

    Example:

    >>> [test.name for test in thesis_tests()]
    ['step_4kg', 'scurve_2kg', 'scurve_4kg', 'scurve_6kg', 'scurve_8kg', 'sweep_4kg', 'sweep_4kg_specific']
    """
    scurve, step, sweep = thesis_route("scurve"), thesis_route("step"), sweep_route("scurve")
    return (
        ThesisTest("step_4kg", step, 4.0),
        ThesisTest("scurve_2kg", scurve, 2.0),
        ThesisTest("scurve_4kg", scurve, 4.0),
        ThesisTest("scurve_6kg", scurve, 6.0),
        ThesisTest("scurve_8kg", scurve, 8.0),
        ThesisTest("sweep_4kg", sweep, 4.0),
        ThesisTest("sweep_4kg_specific", sweep, 4.0, "specific"),
    )


#: The thesis's figures (Tables 4.1-4.3, section 4.5): max/avg overshoot [%], max e_ss [m],
#: instability observed. None: not reported. The classical PI-D has no sweep in the thesis.
THESIS_RESULTS = {
    "step_4kg": {"classical": (36.0, 20.78, 2.68e-3, False), "two_valve": (45.0, 15.32, 0.30e-3, False)},
    "scurve_2kg": {"classical": (12.5, None, 2.8e-3, False), "two_valve": (0.0, None, 0.22e-3, False)},
    "scurve_4kg": {"classical": (12.0, None, 2.8e-3, False), "two_valve": (0.0, None, 0.22e-3, False)},
    "scurve_6kg": {"classical": (18.0, None, 2.8e-3, True), "two_valve": (0.0, None, 0.44e-3, False)},
    "scurve_8kg": {"classical": (23.0, None, 2.8e-3, True), "two_valve": (1.7, None, 0.45e-3, False)},
    "sweep_4kg": {"classical": None, "two_valve": (0.0, None, 0.46e-3, False)},
    "sweep_4kg_specific": {"classical": None, "two_valve": (0.0, None, 0.20e-3, False)},
}

CONTROLLER_KEYS = {"classical": "classical", "two-valve": "two_valve",
                   "state-feedback": "state_feedback", "scheduled": "scheduled",
                   "decoupled": "decoupled", "fine": "fine", "volume-scaled": "volume_scaled"}
#: The presets of the columns beyond the thesis (the same in every test): the LQR design, the
#: payload schedule, the decoupler's design, the thesis's universal gains finished by fine
#: positioning; the volume-scaled loop takes each test's thesis preset, as the two-valve one.
BEYOND_THESIS_PRESETS = {"state-feedback": "lqr", "scheduled": "payload", "decoupled": "design",
                         "fine": "universal", "volume-scaled": "universal"}


def beyond_thesis_kinds(text):
    """The kinds of `reproduce --beyond TEXT`: 'all', 'none' or a comma-separated subset of
    BEYOND_THESIS_PRESETS, in the order given; anything else is an `InputError`.

    >>> beyond_thesis_kinds("fine, volume-scaled"), beyond_thesis_kinds("none")
    (('fine', 'volume-scaled'), ())
    """
    if text.strip() == "all":
        return tuple(BEYOND_THESIS_PRESETS)
    if text.strip() == "none":
        return ()
    kinds = tuple(name.strip() for name in text.split(","))
    unknown = [name for name in kinds if name not in BEYOND_THESIS_PRESETS]
    if unknown or len(set(kinds)) != len(kinds):
        raise InputError(f"--beyond takes 'all', 'none' or distinct names among "
                         f"{', '.join(BEYOND_THESIS_PRESETS)}; got {text!r}")
    return kinds


def _stack(trees):
    """One pytree whose leaves stack the leaves of `trees` along a new first axis."""
    return jax.tree_util.tree_map(lambda *leaves: jnp.stack(leaves), *trees)


def _cut(result, length):
    """The first `length` samples of an unbatched result, as numpy (states keep length + 1)."""
    short = jax.tree_util.tree_map(
        lambda leaf: np.asarray(leaf)[:length] if np.ndim(leaf) else np.asarray(leaf), result)
    states = jax.tree_util.tree_map(lambda leaf: np.asarray(leaf)[: length + 1], result.states)
    return dataclasses.replace(short, states=states)


def run_batch(kind, params, lanes, seed=0, model="full"):
    """Run lanes (list of (SampledRoute, mass, gains)) of one controller in one vmapped call.

    Routes are padded to the longest by holding their last set-point, and each lane is cut
    back to its own route. Lane i's sensor noise uses the key `fold_in(key(seed), i)`, so a
    lane's noise depends on its place in the batch (the classical PI-D reads only the encoder
    and is noise-free). Returns a list of (ClosedLoopResult, per-move metrics, summary).

    Example (two lanes of different lengths in one call; each comes back at its own length):

    >>> from servopneu_jax.control.presets import preset_gains
    >>> from servopneu_jax.plant.params import thesis_params
    >>> from servopneu_jax.routes import route_from_targets
    >>> gains = preset_gains("two-valve")
    >>> lanes = [(route_from_targets([0.02], period=1.0).sampled(), 2.0, gains),
    ...          (route_from_targets([0.02, 0.0], period=1.0).sampled(), 8.0, gains)]
    >>> out = run_batch("two-valve", thesis_params(), lanes)
    >>> [len(result.x_ref) for result, _, _ in out], [summary["moves"] for _, _, summary in out]
    ([1500, 2500], [1, 2])
    """
    controller = build_controller(kind)
    n = max(len(route.x_ref) for route, _, _ in lanes)

    def padded(signal, hold):
        return np.concatenate([signal, np.full(n - len(signal), hold)])

    x_ref = jnp.asarray(np.stack([padded(r.x_ref, r.x_ref[-1]) for r, _, _ in lanes]))
    v_ref = jnp.asarray(np.stack([padded(r.v_ref, 0.0) for r, _, _ in lanes]))
    masses = jnp.asarray([float(m) for _, m, _ in lanes])
    gains = _stack([g for _, _, g in lanes])
    keys = jax.vmap(lambda i: jax.random.fold_in(jax.random.key(seed), i))(jnp.arange(len(lanes)))
    plant = get_model(model)

    def lane(mass, lane_gains, xr, vr, key):
        return simulate_closed_loop(plant, with_mass(params, mass), controller, lane_gains,
                                    xr, vr, key)

    results = jax.jit(jax.vmap(lane))(masses, gains, x_ref, v_ref, keys)
    out = []
    for i, (route, _, _) in enumerate(lanes):
        single = _cut(jax.tree_util.tree_map(lambda leaf: leaf[i], results), len(route.x_ref))
        out.append((single, *result_metrics(single)))
    return out


def reproduce_chapter4(params, seed=0, model="full", tests=None, kinds=tuple(CONTROLLER_KEYS),
                       progress=None):
    """Run every test with the thesis's two controllers (the test's preset) and, as extra
    columns beyond the thesis, the controllers of `BEYOND_THESIS_PRESETS` (`kinds`: a subset
    of `CONTROLLER_KEYS`, default all); `progress(done, kind)` before each kind's batch.

    Returns {test name: {CONTROLLER_KEYS value: (result, moves, summary)}}.
    """
    tests = thesis_tests() if tests is None else tests
    runs = {test.name: {} for test in tests}
    for done, kind in enumerate(kinds):
        if progress is not None:
            progress(done, kind)
        lanes = []
        for test in tests:
            preset = (test.preset if kind in ("two-valve", "volume-scaled")
                      else BEYOND_THESIS_PRESETS.get(kind))
            lanes.append((test.route.sampled(), test.mass, preset_gains(kind, preset)))
        for test, outcome in zip(tests, run_batch(kind, params, lanes, seed, model)):
            runs[test.name][CONTROLLER_KEYS[kind]] = outcome
    return runs


#: The tests run again under further noise draws: the closed loop's e_ss through stick-slip
#: varies by about +-0.15 mm with the noise, so one draw is not a measurement.
SPREAD_TESTS = ("step_4kg", "scurve_2kg", "scurve_4kg", "scurve_6kg", "scurve_8kg")


def noise_draws(params, seed=0, model="full", draws=3, tests=None):
    """Max e_ss [m] of the two-valve controller on SPREAD_TESTS under `draws` noise draws.

    Draw 0 is the main run's (`reproduce_chapter4` with `seed`); draws 1.. run as one further
    vmapped batch whose lane keys fold from `key(seed + 1)`, so they are independent of draw 0.
    Returns {test name: [max_ess_m of draw 0, 1, ...]} without draw 0's value (filled in by
    `metrics_document` from the main run).
    """
    tests = [t for t in (thesis_tests() if tests is None else tests) if t.name in SPREAD_TESTS]
    if draws < 2 or not tests:
        return {}
    lanes = [(t.route.sampled(), t.mass, preset_gains("two-valve", t.preset))
             for _ in range(draws - 1) for t in tests]
    outcomes = run_batch("two-valve", params, lanes, seed + 1, model)
    return {t.name: [outcomes[d * len(tests) + i][2]["max_ess_m"] for d in range(draws - 1)]
            for i, t in enumerate(tests)}


METRIC_KEYS = ("max_ess_m", "max_overshoot_pct", "avg_overshoot_pct", "unstable")


def metrics_document(runs, draws=None):
    """metrics.json: {test: {controller: summary}} with at least METRIC_KEYS per entry.

    With `draws` (from `noise_draws`), the two-valve summaries of those tests also hold
    `max_ess_m_draws`: the main run's max e_ss followed by the further draws'.

    Example (hand-made runs: only the summaries are kept):

    >>> runs = {"scurve_4kg": {"two_valve": (None, [], {"max_ess_m": 3e-4}),
    ...                        "classical": (None, [], {"max_ess_m": 2.8e-3})}}
    >>> metrics_document(runs, draws={"scurve_4kg": [3.5e-4, 2.9e-4]})
    {'scurve_4kg': {'two_valve': {'max_ess_m': 0.0003, 'max_ess_m_draws': [0.0003, 0.00035, 0.00029]}, 'classical': {'max_ess_m': 0.0028}}}
    """
    document = {name: {key: dict(outcome[2]) for key, outcome in by_controller.items()}
                for name, by_controller in runs.items()}
    for name, further in (draws or {}).items():
        if name in document:
            summary = document[name]["two_valve"]
            summary["max_ess_m_draws"] = [summary["max_ess_m"], *further]
    return document


def variant_study(kind, route, variants, seed=0, model="full", **settings):
    """Run one route under named (params, gains) variants in one vmapped call, all with the
    same sensor noise (key `seed`).

    A variant (params, gains, its_route) runs its own route instead of `route`: variants of
    several routes of one length share a call (one compilation). `settings` configure the
    controller (e.g. strategy=1). Returns {name: (result, per-move metrics, summary)}: the
    evidence behind the report's diagnosis.

    Example (one route at 4 kg under two friction variants, the same noise):

    >>> from servopneu_jax.control.presets import preset_gains
    >>> from servopneu_jax.plant.params import thesis_params
    >>> from servopneu_jax.routes import route_from_targets
    >>> route = route_from_targets([0.02], period=1.0).sampled()
    >>> gains = preset_gains("two-valve")
    >>> out = variant_study("two-valve", route, {"thesis": (thesis_params(), gains),
    ...                                          "no Stribeck": (thesis_params(alpha1=0.0), gains)})
    >>> list(out), [summary["moves"] for _, _, summary in out.values()]
    (['thesis', 'no Stribeck'], [1, 1])
    """
    routes = [variant[2] if len(variant) == 3 else route for variant in variants.values()]
    if len({len(r.x_ref) for r in routes}) != 1:
        raise ValueError("the routes of one variant study must have one length")
    controller = build_controller(kind, **settings)
    params = _stack([variant[0] for variant in variants.values()])
    gains = _stack([variant[1] for variant in variants.values()])
    x_ref = jnp.asarray(np.stack([r.x_ref for r in routes]))
    v_ref = jnp.asarray(np.stack([r.v_ref for r in routes]))
    plant = get_model(model)
    key = jax.random.key(seed)
    results = jax.jit(jax.vmap(lambda p, g, xr, vr: simulate_closed_loop(
        plant, p, controller, g, xr, vr, key)))(params, gains, x_ref, v_ref)
    out = {}
    for i, name in enumerate(variants):
        single = _cut(jax.tree_util.tree_map(lambda leaf: leaf[i], results), len(routes[i].x_ref))
        out[name] = (single, *result_metrics(single))
    return out


def _replace(tree, where, value):
    return eqx.tree_at(where, tree, jnp.asarray(value, dtype=float))


def _scaled_leakage(params, factor):
    """`params` with the leakage conductance C_leak of both restrictions times `factor`."""
    valve = params.valve
    params = _replace(params, lambda p: p.valve.supply.C_leak, factor * valve.supply.C_leak)
    return _replace(params, lambda p: p.valve.exhaust.C_leak, factor * valve.exhaust.C_leak)


def diagnosis_studies(params, seed=0, model="full"):
    """Studies of where this plant departs from the thesis, with the thesis's gains.

    1. The classical PI-D hunts at 4 kg: S-curve route at 4 kg under friction variants
       (the Stribeck peak alpha1 removed, the viscous term doubled, both static levels halved)
       and valve variants (both restrictions' leakage C_leak doubled, halved: the flow near
       the null, which the thesis does not print).
    2. The same route under the other readings of what the thesis leaves open in the PI-D
       (the dead-zone as a switch, the backward equilibrium as the null commands): whether
       our decisions cause the hunting.
    3. The two-valve controller limit-cycles at the stroke ends: a move to +-195 mm under
       gain variants (K_vel, K_d halved) and plant variants (dead volume x2).
    4. The two-valve controller's terms, one removed at a time (the thesis's design steps,
       Figs 3.3-3.20), on the S-curve route at 8 kg: no freeze zone, no main-pressure term,
       no epsilon_p term, and switching strategy 1 instead of 2.
    Returns {study title: {variant: (result, moves, summary)}}.
    """
    base = with_mass(params, 4.0)
    friction = base.friction
    classical = preset_gains("classical")
    friction_variants = {
        "thesis friction, fitted valve": (base, classical),
        "alpha1 = 0 (no Stribeck peak)": (_replace(base, lambda p: p.friction.alpha1, 0.0), classical),
        "sigma2 x 2": (_replace(base, lambda p: p.friction.sigma2, 2 * friction.sigma2), classical),
        "alpha0, alpha1 halved": (
            _replace(_replace(base, lambda p: p.friction.alpha0, 0.5 * friction.alpha0),
                     lambda p: p.friction.alpha1, 0.5 * friction.alpha1), classical),
        "valve leakage x 2": (_scaled_leakage(base, 2.0), classical),
        "valve leakage x 0.5": (_scaled_leakage(base, 0.5), classical),
    }
    scurve = thesis_route("scurve").sampled()
    title = "classical PI-D, S-curve thesis route, 4 kg: friction and valve variants"
    studies = {title: variant_study("classical", scurve, friction_variants, seed, model)}
    decided = studies[title]["thesis friction, fitted valve"]
    studies["classical PI-D, S-curve thesis route, 4 kg: the open choices read the other way"] = {
        "as decided (dead-zone block, null 4.4 / 4.428 V)": decided,
        **variant_study("classical", scurve, {"dead-zone as a switch": (base, classical)},
                        seed, model, dead_zone_form="switch"),
        **variant_study("classical", scurve,
                        {"null at the backward equilibrium (4.428 / 4.47 V)": (base, classical)},
                        seed, model, u_null_A=4.428, u_null_B=4.47),
    }
    two_valve = preset_gains("two-valve")
    end_variants = {
        "thesis gains and plant": (base, two_valve),
        "K_vel halved": (base, eqx.tree_at(lambda g: g.K_vel, two_valve, 0.5 * two_valve.K_vel)),
        "K_d halved": (base, eqx.tree_at(lambda g: g.K_d, two_valve, 0.5 * two_valve.K_d)),
        "dead volume x 2": (_replace(base, lambda p: p.geometry.V_d, 2 * base.geometry.V_d),
                            two_valve),
    }
    ends = (0.195, -0.195)  # both ends in one call
    routes = {end: Route(x0=0.0, times=(0.3, 2.3), targets=(0.8 * end, end), duration=5.0,
                         name=f"to {end * 1e3:+.0f} mm").sampled() for end in ends}
    both = variant_study("two-valve", None, {(end, name): (*variant, routes[end])
                                             for end in ends
                                             for name, variant in end_variants.items()},
                         seed, model)
    for end in ends:
        title = (f"two-valve, 4 kg, moves 0 -> {0.8e3 * end:+.0f} -> {1e3 * end:+.0f} mm "
                 "(5 mm from the end stop): gain and plant variants")
        studies[title] = {name: both[(end, name)] for name in end_variants}
    heavy = with_mass(params, 8.0)
    ablations = {
        "all terms (thesis)": (heavy, two_valve),
        "no freeze zone (freeze = 0)": (heavy, eqx.tree_at(lambda g: g.freeze, two_valve, 0.0 * two_valve.freeze)),
        "no main-pressure term (K_pa = 0)": (heavy, eqx.tree_at(lambda g: g.K_pa, two_valve, 0.0 * two_valve.K_pa)),
        "no epsilon_p term (K_ep = 0)": (heavy, eqx.tree_at(lambda g: g.K_ep, two_valve, 0.0 * two_valve.K_ep)),
    }
    title = "two-valve, S-curve thesis route, 8 kg: one term removed at a time"
    studies[title] = variant_study("two-valve", scurve, ablations, seed, model)
    studies[title].update(variant_study("two-valve", scurve, {
        "switching strategy 1 (sign of x_ref - x)": (heavy, two_valve)}, seed, model, strategy=1))
    return studies

"""Gradient quality through stick-slip: AD against finite differences, across noise seeds and
horizons, on the relaxed objective and on the exact e_ss.

    python tuning/gradient_quality.py [--lanes 24] > tuning/gradient_quality.md

For `lanes` scenarios of the universal training distribution (batch 0 of
tuning/universal/config.toml) and one random unit direction u in log-gain space (the 9 tuned
gains), per lane:
- AD: the directional derivative grad(L) . u of the relaxed scenario loss L (the ess terms
  alone, at the end temperature, so the comparison with the exact e_ss is like for like);
- FD: central differences of the same relaxed term, steps eps = 1e-3 and 1e-2 in log-gain;
- exact: central differences (eps = 1e-2) of the exact max e_ss (`metrics.window_metrics`);
repeated for noise seeds 0, 1, 2 and dwells 0.8, 1.5 and 3 s (the horizon after each move).
`--sigma1 300` makes the relaxed plant's bristle mode damped (NUMERICS.md), the exact
e_ss staying on the thesis's plant: does a smoothed plant give gradients that point where the
true one goes?
Printed: the share of lanes whose AD and FD signs agree, the median |AD - FD| / |FD|, and the
spread of AD over the seeds (median over lanes of std / |mean|).
"""

import argparse

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from servopneu_jax.plant.params import thesis_params
from servopneu_jax.scenarios import ScenarioProfile
from servopneu_jax.sensors.measurement import Sensors
from servopneu_jax.sweep import scenario_lane
from servopneu_jax.tune.config import read_config, tuned_names
from servopneu_jax.tune.loop import sample_batch, start_gains
from servopneu_jax.tune.objective import gains_from_theta, make_lane_loss


def measure(config, lanes, dwell, seed, direction, temperature, sigma1=None, ideal=False):
    names, start, params = tuned_names(config), start_gains(config), thesis_params()
    training = params if sigma1 is None else eqx.tree_at(
        lambda p: p.friction.sigma1, params, jnp.asarray(sigma1))
    sensors = Sensors(ideal=ideal)
    lane_loss = make_lane_loss("two-valve", start, names, training, dwell, config.objective,
                               seed, sensors=sensors)
    mass, x0, amplitude, _, index = (jnp.asarray(a[:lanes]) for a in sample_batch(config, 0))
    is_step = jnp.zeros(lanes, dtype=bool)

    def relaxed(theta):
        return jax.vmap(lambda *s: lane_loss(theta, *s, temperature)[1]["ess"])(
            mass, x0, amplitude, is_step, index)

    def exact(theta):
        gains = gains_from_theta(theta, names, start)
        lane = scenario_lane("two-valve", gains, params, ScenarioProfile("scurve", period=dwell),
                             seed, sensors=sensors)
        return jax.vmap(lane)(mass, x0, amplitude, index)["max_ess_m"]

    theta = jnp.zeros(len(names))
    ad = jax.jit(lambda t: jax.jvp(relaxed, (t,), (direction,))[1])(theta)
    relaxed_jit, exact_jit = jax.jit(relaxed), jax.jit(exact)
    fd = {eps: (relaxed_jit(theta + eps * direction) - relaxed_jit(theta - eps * direction))
          / (2 * eps) for eps in (1e-3, 1e-2)}
    exact_fd = (exact_jit(theta + 1e-2 * direction) - exact_jit(theta - 1e-2 * direction)) / 2e-2
    return np.asarray(ad), {k: np.asarray(v) for k, v in fd.items()}, np.asarray(exact_fd)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--lanes", type=int, default=24)
    parser.add_argument("--config", default="tuning/universal/config.toml")
    parser.add_argument("--sigma1", type=float,
                        help="LuGre micro-damping [N s/m] of the relaxed (AD, FD) plant only; "
                             "the exact FD keeps the thesis's")
    parser.add_argument("--dwells", default="0.8,1.5,3")
    parser.add_argument("--ideal-sensors", action="store_true",
                        help="exact position and pressures (no encoder, noise or filter), in "
                             "the relaxed and the exact runs")
    options = parser.parse_args()
    config = read_config(options.config)
    names = tuned_names(config)
    direction = np.random.default_rng(7).standard_normal(len(names))
    direction = jnp.asarray(direction / np.linalg.norm(direction))
    temperature = config.objective.ess_temperature_end
    smoothing = "" if options.sigma1 is None else f", relaxed plant with sigma1 = {options.sigma1:g}"
    smoothing += ", ideal sensors" if options.ideal_sensors else ""
    print(f"{options.lanes} lanes, direction u over {', '.join(names)}; relaxed = ess terms at "
          f"tau = {temperature:g} m; exact = max e_ss [m]{smoothing}")
    print()
    print("| dwell s | seed | AD/FD(1e-3) sign agree | median rel. diff | AD/FD(1e-2) sign "
          "agree | median rel. diff | AD vs exact FD(1e-2) sign agree |")
    print("|---|---|---|---|---|---|---|")
    for dwell in (float(d) for d in options.dwells.split(",")):
        ads = []
        for seed in (0, 1, 2):
            ad, fd, exact_fd = measure(config, options.lanes, dwell, seed, direction, temperature,
                                       options.sigma1, options.ideal_sensors)
            ads.append(ad)
            cells = []
            for eps in (1e-3, 1e-2):
                agree = np.mean(np.sign(ad) == np.sign(fd[eps]))
                rel = np.median(np.abs(ad - fd[eps]) / np.maximum(np.abs(fd[eps]), 1e-300))
                cells += [f"{agree:.2f}", f"{rel:.2g}"]
            exact_agree = np.mean(np.sign(ad) == np.sign(exact_fd))
            print(f"| {dwell:g} | {seed} | {' | '.join(cells)} | {exact_agree:.2f} |")
        ads = np.array(ads)
        spread = np.median(np.std(ads, axis=0) / np.maximum(np.abs(np.mean(ads, axis=0)), 1e-300))
        print(f"| {dwell:g} | spread over seeds (median std/|mean| of AD) | {spread:.2g} | | | | |")


if __name__ == "__main__":
    main()

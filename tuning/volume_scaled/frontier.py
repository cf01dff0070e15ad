"""What the two-valve loop reaches around the thesis gains: the explorations' record.

    python tuning/volume_scaled/frontier.py > tuning/volume_scaled/frontier.md   # 1 s

Reads gains.json (`servopneu tune --config tuning/volume_scaled/config.toml`),
refined.json (`--config tuning/volume_scaled/refine.toml`), refined_wide.json
(`--config tuning/volume_scaled/refine_wide.toml`), small_freeze.json (`--config
tuning/volume_scaled/small_freeze.toml`), wide_spread.json (`--config
tuning/volume_scaled/wide_spread.toml`) and scheduled.json (`--config
tuning/volume_scaled/scheduled.toml`), whose random searches first scored `explore`
candidates drawn uniformly within a factor e^explore_spread of their start (the thesis
gains; gains.json; refined_wide.json's gains with a 0.1-mm freeze zone; the thesis gains;
refined_wide.json's gains with every schedule multiplier 1) in every tuned gain (the freeze
zone too; the last, the 20 multipliers of the `scheduled` kind) on the validation grid,
exact metrics (`tune/random_search.py`). For each of issue 5's bounds it prints the best
value any candidate reached on its own, the start's value, and how many candidates meet that
bound on both shapes, alone and with the others; then, over every candidate, the smallest
max e_ss that each bound on the overshoot leaves. No simulation is run.
"""

import json
import pathlib

HERE = pathlib.Path(__file__).resolve().parent
STAGES = (("gains.json", "the thesis gains"), ("refined.json", "gains.json"),
          ("refined_wide.json", "gains.json"),
          ("small_freeze.json", "refined_wide.json, freeze 0.1 mm"),
          ("wide_spread.json", "the thesis gains"),
          ("scheduled.json", "refined_wide.json, every multiplier 1"))
#: issue 5's target, (label, metric, bound, scale to the printed unit, unit)
BOUNDS = (("max e_ss", "max_ess_m", 1e-4, 1e3, "mm"),
          ("max overshoot", "max_overshoot_pct", 1.0, 1.0, "%"),
          ("unstable scenarios", "unstable_count", 0, 1, ""),
          ("scenarios hunting", "hunting_count", 0, 1, ""))
#: [%], the bounds on the overshoot of the trade-off table
OVERSHOOT_BOUNDS = (1.0, 5.0, 10.0, 25.0, 50.0, 100.0, 200.0)


def worst(summaries, metric):
    """The metric's worst value over the shapes of one validation (the bound must hold on
    every shape).

    Example:

    >>> worst({"scurve": {"max_ess_m": 2e-4}, "step": {"max_ess_m": 5e-4}}, "max_ess_m")
    0.0005
    """
    return max(s[metric] for s in summaries.values())


def frontier_lines(tuning, start="the thesis gains"):
    """The Markdown report of a random search's exploration (`tuning`: the gains file's
    "tuning" record; `start` names its start gains).

    Example (two hand-made candidates, one of them within every bound):

    >>> ok = {"max_ess_m": 5e-5, "max_overshoot_pct": 0.5, "unstable_count": 0,
    ...       "hunting_count": 0}
    >>> bad = {"max_ess_m": 4e-4, "max_overshoot_pct": 150.0, "unstable_count": 2,
    ...        "hunting_count": 0}
    >>> tuning = {"explored": {"candidates": 2, "spread": 1.2,
    ...                        "summaries": [{"step": ok}, {"step": bad}]},
    ...           "start_validation": {"step": bad},
    ...           "config": {"validation": {"masses": "2", "positions": "0",
    ...                                     "amplitudes": "0.01", "seed": 1}}}
    >>> frontier_lines(tuning)[-1]
    '| all four | | | 1 of 2 |'
    """
    explored = tuning["explored"]["summaries"]
    v = tuning["config"]["validation"]
    lines = [f"{len(explored)} candidates within a factor e^{tuning['explored']['spread']:g} of "
             f"the start in every gain; validation grid: masses {v['masses']}, positions "
             f"{v['positions']}, amplitudes {v['amplitudes']}, noise seed {v['seed']}; each "
             "value the worse of S-curves and steps.", "",
             f"| bound (issue 5) | best candidate | start ({start}) | candidates within |",
             "|---|---|---|---|"]
    within_all = [True] * len(explored)
    for label, metric, bound, scale, unit in BOUNDS:
        values = [worst(c, metric) for c in explored]
        within = [value <= bound for value in values]
        within_all = [a and b for a, b in zip(within_all, within)]
        shown = [f"{scale * value:.3g} {unit}".strip()
                 for value in (bound, min(values), worst(tuning["start_validation"], metric))]
        lines.append(f"| {label} <= {shown[0]} | {shown[1]} | {shown[2]} | "
                     f"{sum(within)} of {len(explored)} |")
    lines.append(f"| all four | | | {sum(within_all)} of {len(explored)} |")
    return lines


def trade_off_lines(explored, overshoot_bounds=OVERSHOOT_BOUNDS):
    """The Markdown table of the error that a bound on the overshoot leaves: for each bound,
    how many of the candidates (`explored`, a list of validation summaries {shape: summary})
    stay within it, and the smallest max e_ss among them, also among those with no unstable
    or hunting scenario.

    Example (two hand-made candidates: a slow loop without overshoot, a fast one with):

    >>> slow = {"step": {"max_ess_m": 4e-3, "max_overshoot_pct": 0.2, "unstable_count": 0,
    ...                  "hunting_count": 0}}
    >>> fast = {"step": {"max_ess_m": 3e-4, "max_overshoot_pct": 80.0, "unstable_count": 0,
    ...                  "hunting_count": 0}}
    >>> trade_off_lines([slow, fast], (1.0, 100.0))[-2:]
    ['| 1 | 1 | 4 mm | 1 | 4 mm |', '| 100 | 2 | 0.3 mm | 2 | 0.3 mm |']
    """
    lines = ["| max overshoot <= % | candidates within | their best max e_ss | "
             "of those, with no unstable or hunting scenario | their best max e_ss |",
             "|---|---|---|---|---|"]
    for bound in overshoot_bounds:
        within = [c for c in explored if worst(c, "max_overshoot_pct") <= bound]
        calm = [c for c in within
                if worst(c, "unstable_count") + worst(c, "hunting_count") == 0]
        best = [f"{1e3 * min(worst(c, 'max_ess_m') for c in group):.3g} mm" if group else "-"
                for group in (within, calm)]
        lines.append(f"| {bound:g} | {len(within)} | {best[0]} | {len(calm)} | {best[1]} |")
    return lines


def main():
    everything = []
    for name, start in STAGES:
        tuning = json.loads((HERE / name).read_text())["tuning"]
        everything += tuning["explored"]["summaries"]
        print("\n".join([f"## {name}", "", *frontier_lines(tuning, start), ""]))
    print("\n".join([
        "## The overshoot against the error, over every explored candidate", "",
        f"The {len(everything)} candidates above, each on its own stage's validation grid.", "",
        *trade_off_lines(everything), ""]))


if __name__ == "__main__":
    main()

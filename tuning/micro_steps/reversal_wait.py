"""A reversal that waits for the force at most 0.3 s (`reversal_wait`, FINE_DEFAULTS since),
against FINE_DEFAULTS before it (which waited without limit) on every development set of
one_mm_moves.py and every held-out seed set they were measured on: how many seeds' summaries
it leaves as they were.

    python tuning/micro_steps/reversal_wait.py    # reversal_wait.md, .json (32 min)

A push from hold the other way than the last starts once the measured force is back within
`settled` (2 N) of F_0; an onward push needs only `resettle` (30 N). The ratchet set traced a
stall on that wait (README.md, "Measured on the ratchet set"; `trace.py ratchet step 2.05 0.175
-0.009 --seed 61 --set near_force=0.9 --set near_ceiling=0 --set near_ramp=0 --set
record_speed=0.02 --set reversal_wait=0`, the defaults before the near ramp with `near_force`
0.9): the hold ends 2 N off F_0, the 9-mm step back (inside the track band, so pushed all the
way) waits 1.21 s for the force and ends 3.3 mm short at the dwell's end. With `reversal_wait`
the reversal starts once the hold has lasted that long, the force back or not: 0.3 s,
`settle_time`, the time the move controller may take to come to rest before the pushes start
(the same trace with it: 8.3 um). A guard against a wait without limit, to be taken if it
leaves what was measured as it was: the row is run on the nine development sets, the held-out
grid's seeds 23-52, 93-122, 153-182 (record_speed_seeds.json) and 183-212 (record_speed.json),
and study.py's own FINE_DEFAULTS sweeps (its development grid, the held-out grid's seeds 0-2,
the thesis's gains and the unscaled loop; evaluation.json), and each seed's summary (every
number in it but the timings, up to rounding: `study.same_outcome`) is compared with the
defaults' before there, stored by the studies that ran them on the same code.

Measured (reversal_wait.md): no count changes anywhere (moves above 1 %, beyond 20 um,
hunting, unstable, max e_ss; mean command activity to the volt); the summaries of 9 of the
development sets' 600 seed sweeps and 17 of the held-out seeds' 240 change, none of study.py's
12. On the development sets that is 11 moves (one light-grid S-curve, 2.1 kg from -175 mm by
+40 mm, seed 4, and ten 7-11-mm ratchet-set moves): a reversal from 7-8 um past that waited up
to 0.47 s for the force (1-3 N off F_0) starts at 0.3 s; e_ss 7.5-8.0 -> 7.5 um, 100-360 V
more command activity each, the light S-curve's settling 0.73 -> 0.66 s. So FINE_DEFAULTS take
it. (The stored summaries the row is compared with are those of the defaults before the wait.
Since the set-point ramp joined FINE_DEFAULTS the row is pinned to the defaults before it,
`study.REVERSAL_WAIT`, and study.py's summaries are read from its evaluation.json of that time,
kept as EVALUATION.)
"""

from servopneu_jax.cli.main import HELD_OUT_GRID
from servopneu_jax.io.json_file import read_json_object
from servopneu_jax.tune.held_out import grid_of

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import cap_range
import one_mm_moves
import record_speed
import record_speed_seeds

ROW = "reversal wait 0.3 s"
SETTINGS = {"reversal_wait": 0.3, **study.REVERSAL_WAIT}
#: where FINE_DEFAULTS' held-out summaries are: {title: (seeds, file, title there, label there)}
HELD_OUT_SETS = {
    **{title: (seeds, "record_speed_seeds.json", title, record_speed_seeds.CHOSEN)
       for title, seeds in record_speed_seeds.SEED_SETS.items()},
    "Held-out grid, noise seeds 183-212": (record_speed.HELD_OUT_SEEDS, "record_speed.json",
                                           cap_range.HELD_OUT, record_speed_seeds.CHOSEN)}
#: study.py's outputs as they were when this ran, before the set-point ramp (study.py's
#: FINE_DEFAULTS rows since hold it): the summaries the rows below are compared with
EVALUATION = "evaluation_before_set_point_ramp.json"
#: study.py's own FINE_DEFAULTS rows on sweeps not above (EVALUATION): (its section, its label
#: by shape, gains, volume-scaled loop, grid values, noise seed; SETTINGS pins the set-point
#: ramp off on every one)
STUDY_ROWS = (
    ("development", {"scurve": "... + record from 25 mm/s = FINE_DEFAULTS / scurve",
                     "step": "+ record from 25 mm/s = FINE_DEFAULTS / step"},
     study.TUNED, True, study.DEVELOPMENT_GRID, study.DEVELOPMENT_SEED),
    *(("held_out", {shape: f"{label} / {shape}" for shape in ("scurve", "step")}, gains, scaling,
       HELD_OUT_GRID, 0) for label, (gains, scaling) in study.HELD_OUT_ROWS.items()
      if label.startswith("FINE_DEFAULTS")),
    *(("held_out, other seeds", {shape: f"FINE_DEFAULTS / {shape} / seed {seed}"
                                 for shape in ("scurve", "step")},
       study.TUNED, True, HELD_OUT_GRID, seed) for seed in study.HELD_OUT_OTHER_SEEDS))


def compared(title, grid_values, seeds, defaults_label, defaults, results):
    """The lines of one set: the row's counts and outliers (`study.outlier_section`), then
    FINE_DEFAULTS' counts from `defaults` ({"label / shape / seed N": summary}) and how many
    seeds' summaries the row leaves equal, with the seeds it changes."""
    rows = {ROW: study.with_settings(study.TUNED, **SETTINGS)}
    lines = study.outlier_section(title, rows, grid_values, seeds, results,
                                  "The scenarios above 1 % overshoot, beyond 20 um or hunting")
    for shape in ("scurve", "step"):
        before = [defaults[f"{defaults_label} / {shape} / seed {seed}"] for seed in seeds]
        after = [results[f"{ROW} / {shape} / seed {seed}"] for seed in seeds]
        changed = [seed for seed, b, a in zip(seeds, before, after)
                   if not study.same_outcome(a, b)]
        lines += [f"FINE_DEFAULTS ({defaults_label}), {shape}:", "", study.SEED_HEADER,
                  study.seed_line("FINE_DEFAULTS", shape, seeds, before), "",
                  f"Seeds whose {shape} summary the row changes: {len(changed)} of {len(seeds)}"
                  f"{': ' + ', '.join(map(str, changed)) if changed else ''}", ""]
    print("\n".join(lines[-12:]), flush=True)
    return lines


def study_rows(results):
    """The lines of the table of STUDY_ROWS: the row on each of study.py's FINE_DEFAULTS sweeps
    beside FINE_DEFAULTS' summary there, and whether the row leaves it equal."""
    evaluation = read_json_object(study.HERE / EVALUATION)
    lines = ["study.py's FINE_DEFAULTS rows on its other sweeps (evaluation.json), with the "
             "reversal wait: moves above 1 % overshoot, max e_ss, mean command TV (FINE_DEFAULTS "
             "there in brackets)", "",
             "| study.py's row | shape | seed | above 1 % | max e_ss mm | mean command TV V | "
             "summary equal |", "|---" * 7 + "|"]
    for section, labels, gains, scaling, grid_values, seed in STUDY_ROWS:
        for shape, label in labels.items():
            grid = grid_of(shape, study.DWELL, grid_values)
            after = study.evaluate(study.with_settings(gains, **SETTINGS), grid, seed, scaling)
            before = evaluation[section][label]
            results[f"{ROW}, {section}: {label}"] = after
            lines.append(
                f"| {label} | {shape} | {seed} | {after['overshoot_over_1pct']} "
                f"({before['overshoot_over_1pct']}) | {1e3 * after['max_ess_m']:.4f} "
                f"({1e3 * before['max_ess_m']:.4f}) | {after['mean_command_tv_V']:.1f} "
                f"({before['mean_command_tv_V']:.1f}) | "
                f"{'yes' if study.same_outcome(after, before) else 'no'} |")
            print(lines[-1], flush=True)
    return [*lines, ""]


def main():
    results = {"study.py's rows": {}}
    text = study_rows(results["study.py's rows"])
    stored = one_mm_moves.stored_summaries({one_mm_moves.DEFAULTS: "one_mm_moves.json"})
    for title, grid_values in one_mm_moves.GRIDS.items():
        results[title] = {}
        text += compared(f"{title[0].upper()}{title[1:]}", grid_values,
                         one_mm_moves.GRID_SEEDS.get(title, study.DEVELOPMENT_SEEDS),
                         one_mm_moves.DEFAULTS, stored[title], results[title])
    for title, (seeds, file_name, stored_title, label) in HELD_OUT_SETS.items():
        results[title] = {}
        defaults = read_json_object(study.HERE / file_name)[stored_title]
        text += compared(title, HELD_OUT_GRID, seeds, label, defaults, results[title])
    study.write_outputs("reversal_wait", results, text)


if __name__ == "__main__":
    main()

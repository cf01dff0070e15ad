"""The last pushes of 1-mm moves at 2 kg: a wider near band (`near_band`) and a kinematic
factor (`kinematic_speed`) on a one-mm set, the record set and the development sets before,
the chosen row held out on fresh seeds.

    python tuning/micro_steps/one_mm_moves.py    # one_mm_moves.md, .json (61 min)

FINE_DEFAULTS (record speed 25 mm/s) left three held-out moves of 129600 above 1 %, all 1-mm
moves at 2 kg, 10-12 um past (README.md, the end of "The record speed raised"). Traced:
- seeds 100 and 186 (`trace.py held-out step 2 -0.04625 0.001 --seed 100`, `... -0.0925 0.001
  --seed 186`): after pushes that crept 7-10 um, a push from 37 / 32 um short, just outside
  the 30-um near band, is braked at two counts of travel (the near band's one count does not
  apply), at 6-7 mm/s true, and runs on 35-30 um: 9 um past, the overshoot's peak 10.1 um
  (1.01 %). With a 40-um near band it is braked at one count and ramps to the breakaway
  slowly: both end 0.00 %.
- seed 161 (`trace.py held-out scurve 2 0.0925 -0.001 --seed 161`): a push from 0.10 mm short
  is braked after 30 um at 20 mm/s true (Kalman 7 mm/s) and stops 12 um past (1.21 %): that
  slip accelerated at 6.7 m/s^2 over its first 30 um, the peak recorded was 5.0, so the
  kinematic speed sqrt(2 a travel) (17 mm/s) trailed it too. `kinematic_speed` scales the a
  in it; at 1.3 (about 6.7 / 5.0) seeds 161 and 186 end 0.00 %, seed 100 stays 1.01 %. Both
  changes together: all three 0.00 %.
The development sets before hold no such move above 1 % (record_speed.md), so a set for them
comes first, the one-mm set: +-0.9 / 1.1-mm moves at 2.05 and 2.25 kg over the wider grid's
positions, no mass, position or move of the held-out grid, development noise seeds 7-126
(6720 + 6720). Rows: the defaults, the 40-um near band, the kinematic factor 1.3, both, on every
move (short_moves.py: below 2 mm only). The choice rule of README.md picks a row,
which is held out on fresh seeds 213-242 (no study has run them).
"""

from servopneu_jax.io.json_file import read_json_object

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import cap_range
import record_speed


#: every row here and in the scripts after it (short_moves.py, creeping_finish.py, ramp_band.py)
#: pinned to the defaults of the time, before the reversal wait
NEAR_BAND = {"near_band": 4e-5, **study.RECORD_SPEED}
KINEMATIC = {"kinematic_speed": 1.3, **study.RECORD_SPEED}
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time)
ROWS = {"FINE_DEFAULTS (near band 30 um, kinematic factor 1)": study.RECORD_SPEED,
        "near band 40 um": NEAR_BAND,
        "kinematic factor 1.3": KINEMATIC,
        "near band 40 um, kinematic factor 1.3": {**NEAR_BAND, **KINEMATIC}}
ONE_MM_SET = "one-mm development set (0.9-1.1-mm moves at 2.05-2.25 kg, seeds 7-126)"
ONE_MM_GRID = ("2.05,2.25", study.WIDE_DEVELOPMENT_GRID[1], "0.0009,0.0011,-0.0009,-0.0011")
#: the one-mm set first, then the development sets of the studies before
GRIDS = {ONE_MM_SET: ONE_MM_GRID, **record_speed.GRIDS}
GRID_SEEDS = {ONE_MM_SET: tuple(range(7, 127)), **record_speed.GRID_SEEDS}
HELD_OUT_SEEDS = tuple(range(213, 243))


DEFAULTS = next(iter(ROWS))


def stored_summaries(stored_from):
    """{set title: {"label / shape / seed N": summary}} of GRIDS for the rows of `stored_from`
    ({row label: the JSON file in this folder of the study that ran that row on these sets})."""
    stored = {title: {} for title in GRIDS}
    for label, file_name in stored_from.items():
        earlier = read_json_object(study.HERE / file_name)
        for title in GRIDS:
            stored[title].update({key: summary for key, summary in earlier[title].items()
                                  if key.startswith(f"{label} / ")})
    return stored


def row_as(summaries, label, new_label):
    """The summaries of the row `label` in `summaries` ({"label / shape / seed N": summary}, one
    set's), their keys relabelled `new_label`."""
    prefix = f"{label} / "
    return {f"{new_label} / {key[len(prefix):]}": summary for key, summary in summaries.items()
            if key.startswith(prefix)}


def stored_as(label, file_name, new_label):
    """`stored_summaries` of the row `label` of the JSON file `file_name`, its keys relabelled
    `new_label` (a row that was FINE_DEFAULTS when it ran, under the name a later study gives
    FINE_DEFAULTS)."""
    return {title: row_as(summaries, label, new_label)
            for title, summaries in stored_summaries({label: file_name}).items()}


def choose_on_these_sets(name, rows, stored=None, held_out_seeds=HELD_OUT_SEEDS):
    """`study.choose_and_hold_out` of `rows` on GRIDS, held out on `held_out_seeds`; the
    summaries in `stored` (`stored_summaries`, `stored_as`) are taken from their earlier runs,
    not run again. Writes `name`.md and .json."""
    study.choose_and_hold_out(name, rows, GRIDS, cap_range.HELD_OUT, held_out_seeds,
                              grid_seeds=GRID_SEEDS, stored=stored)


def main():
    choose_on_these_sets("one_mm_moves", ROWS)


if __name__ == "__main__":
    main()

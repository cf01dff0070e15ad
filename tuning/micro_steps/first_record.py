"""The first record (`first_record_speed`): how it was chosen.

    python tuning/micro_steps/first_record.py    # about 26 min on 2 cores: first_record.md,
                                                 # first_record.json

The record speed (20 mm/s, count_speed.py) keeps a slow brake's trailing speed out of the
slip's acceleration, but at the heavier payloads every slip is braked slower than that, so no
acceleration is ever recorded and the kinematic speed never acts (held out, seed 0: a 1-mm
S-curve at 6.5 kg 4.0 % past, README.md "Measured on the held-out grid"). The first record
records a slip braked faster than `first_record_speed` while none is recorded yet. Rows, on
top of FINE_DEFAULTS: the defaults before (the first slip recorded from 20 mm/s too), the first
record from 5, 15 and 10 mm/s (FINE_DEFAULTS), over noise seeds 1-6 on smallest.py's grid
(0.8-2.5-mm moves, 2.05-3.2 kg), light_end.py's (2.1 kg, 1.5-120 mm) and corners.py's two (the
corners of payload and stroke, the 20-35-mm moves). study.py has the same rows on the wider
development grid (`FIRST_RECORD_ROWS`). None of these grids shares a mass, position, move or
seed with the held-out grid. Then the defaults before and FINE_DEFAULTS on the held-out grid on
noise seeds 5 and 6: the first held-out check of the choice (seed 0 and seeds 1-2 are study.py's;
seeds 0 and 3-4 had been seen by a scratch prototype of the first record before the choice).
FINE_DEFAULTS here are those of the time, before the near band (study.FIRST_RECORD, which
every row now pins): first_record.md was measured then, under the label FINE_DEFAULTS for
the first record from 10 mm/s, and a rerun gives its numbers again.
"""

import pathlib

from servopneu_jax.cli.main import HELD_OUT_GRID
from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.json_file import write_json

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import smallest
import corners

HERE = pathlib.Path(__file__).resolve().parent


BEFORE = "the defaults before the first record (the first slip recorded from 20 mm/s too)"
CHOSEN = "first record from 10 mm/s (the defaults before the near band)"
#: label: settings on top of FINE_DEFAULTS (the two-valve part: the tuned gains)
ROWS = {BEFORE: study.COUNT_SPEED, **study.FIRST_RECORD_ROWS}
#: grid label: grid values
GRIDS = {"smallest-move development grid (smallest.py)": smallest.SMALLEST_DEVELOPMENT_GRID,
         "light development grid (light_end.py)": ("2.1", *study.WIDE_DEVELOPMENT_GRID[1:]),
         "corner development grid (corners.py)": corners.GRIDS["corner"],
         "20-35-mm development grid (corners.py)": corners.GRIDS["20-35 mm"]}
HELD_OUT = "held-out grid (the first check after the choice)"
HELD_OUT_SEEDS = (5, 6)


def main():
    listing = study.outlier_header()
    results, text = {}, []
    rows = {label: study.with_settings(study.TUNED, **settings) for label, settings in ROWS.items()}
    for name, grid_values in GRIDS.items():
        def list_outliers(label, shape, seed, result, grid):
            if label == CHOSEN:
                listing.extend(study.outlier_rows(result, grid, seed, shape,
                                                  name.split(" (")[0]))

        results[name] = {}
        section = study.seed_section(f"{name[0].upper()}{name[1:]}", rows, grid_values,
                                     study.DEVELOPMENT_SEEDS, results[name], list_outliers)
        text += section
        print("\n".join(section), flush=True)
    held_out_listing = study.outlier_header("settings")

    def list_held_out(label, shape, seed, result, grid):
        held_out_listing.extend(study.outlier_rows(result, grid, seed, shape, label))

    results[HELD_OUT] = {}
    section = study.seed_section(f"{HELD_OUT[0].upper()}{HELD_OUT[1:]}",
                                 {BEFORE: rows[BEFORE], CHOSEN: rows[CHOSEN]},
                                 HELD_OUT_GRID, HELD_OUT_SEEDS, results[HELD_OUT], list_held_out)
    print("\n".join(section), flush=True)
    text += [f"{CHOSEN} on these grids: the scenarios above 1 % overshoot, beyond 20 um or "
             "hunting", "", *listing, "", *section,
             "The held-out scenarios above 1 % overshoot, beyond 20 um or hunting", "",
             *held_out_listing, ""]
    write_json(HERE / "first_record.json", results)
    atomic_write_text(HERE / "first_record.md", "\n".join(text))
    print("\n".join(listing + held_out_listing))


if __name__ == "__main__":
    main()

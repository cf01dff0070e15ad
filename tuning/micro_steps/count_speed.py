"""The counts' speed (`slip_speed`), the record speed and the brake lag: how they were chosen.

    python tuning/micro_steps/count_speed.py     # about 30 min on 2 cores: count_speed.md,
                                                 # count_speed.json

A brake lag braked the light-end slips earlier but left moves unfinished: the kinematic speed
took every push beyond `brake_offset` for a slip and braked the pushes that only crept on the
bristles on their second count (README.md, "Tried after the ending reference"). The counts'
speed lets the kinematic speed act only while the encoder counts fast; the record speed keeps a
slow brake's trailing speed out of the slip's acceleration. Rows, on top of FINE_DEFAULTS before
the first record (first_record.py, run later) and the near band (near_band.py; every row pins
study.FIRST_RECORD, so a rerun gives count_speed.md again): the defaults before (no counts'
speed, record speed 10 mm/s, no brake lag), the counts' speed alone and with a brake lag, the
record speed alone and with a brake lag or a slower ramp, and the choice, over noise seeds 1-6
on smallest.py's grid (0.8-2.5-mm moves, 2.05-3.2 kg), light_end.py's (2.1 kg, 1.5-120 mm) and
corners.py's two (the corners of payload and stroke, the 20-35-mm moves; there the defaults
before, the choice and the two runners-up). study.py has the same rows on the wider development
grid (`COUNT_SPEED_ROWS`). None of these grids shares a mass, position, move or seed with the
held-out grid.
"""

import pathlib

from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.json_file import write_json

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import smallest
import corners

HERE = pathlib.Path(__file__).resolve().parent


BEFORE = "the defaults before the counts' speed (ending reference)"
CHOSEN = ("counts' speed 1 mm/s, record speed 20 mm/s, brake lag 0.75 ms (the defaults before "
          "the first record)")
#: label: settings on top of FINE_DEFAULTS (the two-valve part: the tuned gains); the rows on
#: a record speed of 20 mm/s record the first slip from it too (study.COUNT_SPEED: the
#: defaults of the time, before first_record.py)
ROWS = {
    BEFORE: study.ENDING_REFERENCE,
    "counts' speed 1 mm/s alone": {**study.ENDING_REFERENCE, "slip_speed": 1e-3},
    "counts' speed 1 mm/s, brake lag 0.75 ms": {**study.FIRST_RECORD, "record_speed": 1e-2,
                                                "first_record_speed": 1e-2},
    "counts' speed 1 mm/s, brake lag 1.5 ms": {**study.FIRST_RECORD, "record_speed": 1e-2,
                                               "first_record_speed": 1e-2, "brake_lag": 1.5e-3},
    "counts' speed 1 mm/s, record speed 20 mm/s": {**study.COUNT_SPEED, "brake_lag": 0.0},
    "counts' speed 1 mm/s, record speed 20 mm/s, brake lag 1.5 ms": {**study.COUNT_SPEED,
                                                                      "brake_lag": 1.5e-3},
    "counts' speed 1 mm/s, record speed 20 mm/s, ramp 320 N/s": {**study.COUNT_SPEED,
                                                                  "brake_lag": 0.0,
                                                                  "ramp": 320.0},
    CHOSEN: study.COUNT_SPEED,
}
#: the rows run on the corner grids
CORNER_ROWS = (BEFORE, "counts' speed 1 mm/s, record speed 20 mm/s",
               "counts' speed 1 mm/s, record speed 20 mm/s, brake lag 1.5 ms", CHOSEN)
#: grid label: (grid values, row labels)
GRIDS = {"smallest-move development grid (smallest.py)": (smallest.SMALLEST_DEVELOPMENT_GRID,
                                                           tuple(ROWS)),
         "light development grid (light_end.py)": (("2.1", *study.WIDE_DEVELOPMENT_GRID[1:]),
                                                   tuple(ROWS)),
         "corner development grid (corners.py)": (corners.GRIDS["corner"], CORNER_ROWS),
         "20-35-mm development grid (corners.py)": (corners.GRIDS["20-35 mm"], CORNER_ROWS)}


def main():
    listing = study.outlier_header()
    results, text = {}, []
    for name, (grid_values, labels) in GRIDS.items():
        def list_outliers(label, shape, seed, result, grid):
            if label == CHOSEN:
                listing.extend(study.outlier_rows(result, grid, seed, shape,
                                                  name.split(" (")[0]))

        rows = {label: study.with_settings(study.TUNED, **ROWS[label]) for label in labels}
        results[name] = {}
        section = study.seed_section(f"{name[0].upper()}{name[1:]}", rows, grid_values,
                                     study.DEVELOPMENT_SEEDS, results[name], list_outliers)
        text += section
        print("\n".join(section), flush=True)
    text += ["The choice (the defaults before the first record) on these grids: the scenarios "
             "above 1 % overshoot, beyond 20 um or hunting", "", *listing, ""]
    write_json(HERE / "count_speed.json", results)
    atomic_write_text(HERE / "count_speed.md", "\n".join(text))
    print("\n".join(listing))


if __name__ == "__main__":
    main()

"""The smallest moves at the light end: a development grid where their overshoot shows.

    python tuning/micro_steps/smallest.py     # about 30 min on 2 cores: smallest.md,
                                              # smallest.json

What issue 7's overshoot target still misses on the held-out grid is mostly 1- and 3-mm moves
at 2 and 3.5 kg that pass the target by 11-33 um (README.md, "The ending reference"). The
development grids of study.py, light_end.py and corners.py hold no move shorter than 1.5 mm,
and at 2.1 kg FINE_DEFAULTS overshoot in only 4 / 2 of 504 + 504 moves there, too few to choose
by. This grid holds moves of +-0.8, 1.2 and 2.5 mm at 2.05, 2.6 and 3.2 kg from the wider
development grid's positions, over noise seeds 1-6 (756 S-curves + 756 steps): still no mass,
position, move or seed of the held-out grid. Rows: FINE_DEFAULTS and single settings that brake
a push earlier (a brake lag, a larger kinematic speed) or ramp its force more slowly, on this
grid and then on light_end.py's (2.1 kg, +-1.5-120 mm) and study.py's wider development grid
(2.25-7.25 kg), where braking earlier has left moves unfinished before (README.md); then every
FINE_DEFAULTS scenario of this grid that overshoots by more than 1 %, ends beyond 20 um or
hunts. FINE_DEFAULTS here are those of the time, before the counts' speed
(study.ENDING_REFERENCE, under which every row is run): smallest.md was measured then, and a
rerun gives it again (count_speed.py has the choice that followed).
"""

import pathlib

from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.json_file import write_json

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study

HERE = pathlib.Path(__file__).resolve().parent

SMALLEST_DEVELOPMENT_GRID = ("2.05,2.6,3.2", study.WIDE_DEVELOPMENT_GRID[1],
                             "0.0008,0.0012,0.0025,-0.0008,-0.0012,-0.0025")
#: label: settings on top of the defaults before the counts' speed (the two-valve part: the
#: tuned gains)
SMALLEST_ROWS = {
    study.ENDING_REFERENCE_LABEL: {},
    "brake lag 0.75 ms": {"brake_lag": 0.75e-3},
    "brake lag 1.5 ms": {"brake_lag": 1.5e-3},
    "brake lag 3 ms": {"brake_lag": 3e-3},
    "kinematic speed 1.5": {"kinematic_speed": 1.5},
    "ramp 360 N/s": {"ramp": 360.0},
    "ramp 320 N/s": {"ramp": 320.0},
}
#: grid label: grid values (masses, positions, amplitudes)
GRIDS = {"smallest-move development grid": SMALLEST_DEVELOPMENT_GRID,
         "light development grid (light_end.py)": ("2.1", *study.WIDE_DEVELOPMENT_GRID[1:]),
         "wider development grid (study.py)": study.WIDE_DEVELOPMENT_GRID}


def main():
    listing = study.outlier_header()
    rows = {label: study.with_settings(study.TUNED, **{**study.ENDING_REFERENCE, **settings})
            for label, settings in SMALLEST_ROWS.items()}
    results, text = {}, []
    for name, grid_values in GRIDS.items():
        def list_outliers(label, shape, seed, result, grid):
            if (label == study.ENDING_REFERENCE_LABEL
                    and grid_values == SMALLEST_DEVELOPMENT_GRID):
                listing.extend(study.outlier_rows(result, grid, seed, shape, "smallest"))

        results[name] = {}
        section = study.seed_section(f"{name[0].upper()}{name[1:]}", rows, grid_values,
                                     study.DEVELOPMENT_SEEDS, results[name], list_outliers)
        text += section
        print("\n".join(section), flush=True)
    text += [f"{study.ENDING_REFERENCE_LABEL} on the smallest-move grid: the scenarios above 1 % "
             "overshoot, beyond 20 um or hunting", "", *listing, ""]
    write_json(HERE / "smallest.json", results)
    atomic_write_text(HERE / "smallest.md", "\n".join(text))
    print("\n".join(listing))


if __name__ == "__main__":
    main()

"""The light end of the payload range: FINE_DEFAULTS and the defaults before them at 2.1 kg.

    python tuning/micro_steps/light_end.py    # about 37 min on 2 cores: light_end.md,
                                              # light_end.json

The development grids of study.py stop at 2.25 kg; the held-out grid starts at 2 kg, and most
of its overshooting moves are 2-kg ones (README.md). This development grid puts the wider
development grid's positions and moves (+-1.5 to 120 mm) at 2.1 kg, over noise seeds 1-6:
still no mass, position, move or seed of the held-out grid. Rows: FINE_DEFAULTS, the ending
reference's other speeds and the approach stop's offsets with the defaults before the ending
reference (both chosen here, on the wider grid's seeds 1-6, study.py, and on the grids of
corners.py), the kinematic speed's brake offsets (chosen here and on the wider grid's seeds
1-6) with the defaults before the approach stop, the four defaults before those (no kinematic
speed; no slip offset; no brake margin; brake lag 1.5 ms) and single settings changed around
FINE_DEFAULTS; then every FINE_DEFAULTS scenario that overshoots by more than 1 %, ends beyond
20 um or hunts. FINE_DEFAULTS here are those of the time, before the counts' speed
(study.ENDING_REFERENCE, under which every row is run): light_end.md was measured then, and a
rerun gives it again.
"""

import pathlib

from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.json_file import write_json

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study

HERE = pathlib.Path(__file__).resolve().parent

LIGHT_DEVELOPMENT_GRID = ("2.1", *study.WIDE_DEVELOPMENT_GRID[1:])
#: label: settings on top of the defaults before the counts' speed (the two-valve part: the
#: tuned gains)
LIGHT_ROWS = {
    study.ENDING_REFERENCE_LABEL: {},
    **{label: settings for label, settings in study.ENDING_ROWS.items()
       if settings is not study.ENDING_REFERENCE},
    **study.APPROACH_STOP_ROWS,
    **study.KINEMATIC_ROWS,
    "slip offset, no kinematic speed (the defaults before the kinematic speed)":
        study.SLIP_OFFSET,
    "brake margin, no slip offset (the defaults before the slip offset)": study.BRAKE_MARGIN,
    "encoder lead, no brake margin (the defaults before the brake margin)": study.ENCODER_LEAD,
    "brake lag 1.5 ms (the defaults before the encoder lead)": study.BRAKE_LAG,
    "slip offset 20 um": {"slip_offset": 2e-5},
    "slip offset 50 um": {"slip_offset": 5e-5},
    "decel 2.5 m/s^2": {"decel": 2.5},
    "track band 7 mm": {"track_band": 7e-3},
    "track band 15 mm": {"track_band": 1.5e-2},
}


def outliers(result, grid, seed, shape):
    """Table rows (| seed | shape | start | move | overshoot | e_ss | hunting |) of
    `study.outliers` of `result` (one mass: no mass column)."""
    c = result.columns
    return [f"| {seed} | {shape} | {1e3 * grid.x0[i]:+g} mm | {1e3 * grid.amplitude[i]:+g} mm | "
            f"{c['max_overshoot_pct'][i]:.2f} % | {1e6 * c['max_ess_m'][i]:.1f} um | "
            f"{int(c['hunting_count'][i])} |" for i in study.outliers(result)]


def main():
    results = {}
    listing = ["| seed | shape | start | move | max overshoot | max e_ss | hunting moves |",
               "|---|---|---|---|---|---|---|"]

    def list_outliers(label, shape, seed, result, grid):
        if label == study.ENDING_REFERENCE_LABEL:
            listing.extend(outliers(result, grid, seed, shape))

    rows = {label: study.with_settings(study.TUNED, **{**study.ENDING_REFERENCE, **settings})
            for label, settings in LIGHT_ROWS.items()}
    table = study.seed_table(rows, LIGHT_DEVELOPMENT_GRID, study.DEVELOPMENT_SEEDS, results,
                             list_outliers)
    write_json(HERE / "light_end.json", results)
    text = "\n".join([
        study.seed_table_caption("Light development grid", LIGHT_DEVELOPMENT_GRID,
                                 study.DEVELOPMENT_SEEDS), "", *table, "",
        f"{study.ENDING_REFERENCE_LABEL}: the scenarios above 1 % overshoot, beyond 20 um or "
        "hunting", "",
        *listing, ""])
    atomic_write_text(HERE / "light_end.md", text)
    print(text)


if __name__ == "__main__":
    main()

"""near_start.py's 1.0 row against FINE_DEFAULTS on fresh seeds of the held-out grid: a
measurement, not a choice.

    python tuning/micro_steps/near_start_held_out.py    # near_start_held_out.md, .json (14 min)

near_start.py's rule took no row: FINE_DEFAULTS leave 6 of the ratchet set's 4320 S-curves
outside the bounds (4 hunting), pushes near the target from 1.0 F_s none there but one
light-grid S-curve 20.5 um short and one short-slip step 1.31 % past, from 0.9 F_s one
20-35-mm S-curve 26 um off and four short-slip moves above 1 %. The rule keeps FINE_DEFAULTS.
Whether 1.0 F_s is worth refining is measured here on noise seeds 123-152 of the held-out grid
(never run before; a later choice is to be held out on other seeds).
"""

from servopneu_jax.cli.main import HELD_OUT_GRID

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import cap_range
import near_start


MEASURED = "near the target from 1 F_s"
SEEDS = cap_range.HELD_OUT_SEEDS  # 123-152


def main():
    rows = {label: study.with_settings(study.TUNED, **near_start.ROWS[label])
            for label in (next(iter(near_start.ROWS)), MEASURED)}
    results = {}
    text = study.outlier_section(
        "Held-out grid, fresh noise seeds 123-152", rows, HELD_OUT_GRID, SEEDS, results,
        "The scenarios above 1 % overshoot, beyond 20 um or hunting")
    study.write_outputs("near_start_held_out", results, text)


if __name__ == "__main__":
    main()

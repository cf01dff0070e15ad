"""Does the short-slip mechanism show up on a development grid? FINE_DEFAULTS over 30 seeds.

    python tuning/micro_steps/short_slips.py    # short_slips.md, .json (about 10 min)

On the unseen held-out seeds 23-82 every move FINE_DEFAULTS leave above 1 % is a 1-3-mm move at
2-3.5 kg, a slip that accelerates faster than the slip before (README.md, "The decaying
hand-over offset"). The development grids show none of them over seeds 1-6, so no remedy can be
chosen there. Here smallest.py's grid (0.8-2.5-mm moves at 2.05-3.2 kg, no mass, move or seed
of the held-out grid) runs over development noise seeds 7-36: FINE_DEFAULTS (of the time,
before the peak record: peak_record.py), and the kinematic speed scaled by 1.25 (on seeds 1-6
it had left no miss, at +3-8 % command activity: README.md, "Tried after (scratch, not kept)").
A measurement, not a choice.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import smallest


#: label: settings on top of FINE_DEFAULTS (pinned to the defaults before the peak record,
#: those of the time)
ROWS = {"FINE_DEFAULTS": study.HANDOVER_OFFSET,
        "kinematic speed 1.25": {"kinematic_speed": 1.25, **study.HANDOVER_OFFSET}}
SEEDS = tuple(range(7, 37))


def main():
    rows = {label: study.with_settings(study.TUNED, **settings)
            for label, settings in ROWS.items()}
    results = {}
    text = study.outlier_section(
        "Smallest-move development grid (smallest.py), development seeds 7-36", rows,
        smallest.SMALLEST_DEVELOPMENT_GRID, SEEDS, results,
        "The scenarios above 1 % overshoot, beyond 20 um or hunting")
    study.write_outputs("short_slips", results, text)


if __name__ == "__main__":
    main()

"""amplitude_cap.py's chosen row against the defaults before it on the two development grids
that amplitude_cap.py left out.

    python tuning/micro_steps/amplitude_cap_corners.py    # amplitude_cap_corners.md, .json

The corner and 20-35-mm grids (corners.py) hold only moves of 20 mm or more, but the cap's
gate measures the move as the reference's travel since it last started to move, so the
pushes that track the first 2 mm of an S-curve are capped too: the rows can differ there.
Noise seeds 1-6, as amplitude_cap.py's grids.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import first_record
import amplitude_cap


CHOSEN = "breakaway cap 1.4 below 2 mm"
GRIDS = {name: grid for name, grid in first_record.GRIDS.items() if name not in
         amplitude_cap.GRIDS}


def main():
    rows = {label: study.with_settings(study.TUNED, **amplitude_cap.ROWS[label])
            for label in (next(iter(amplitude_cap.ROWS)), CHOSEN)}
    results, text = {}, []
    for name, grid_values in GRIDS.items():
        results[name] = {}
        text += study.seed_section(f"{name[0].upper()}{name[1:]}", rows, grid_values,
                                   study.DEVELOPMENT_SEEDS, results[name])
    study.write_outputs("amplitude_cap_corners", results, text)


if __name__ == "__main__":
    main()

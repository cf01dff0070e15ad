"""amplitude_cap.py's chosen row against FINE_DEFAULTS on more noise seeds of the held-out grid.

    python tuning/micro_steps/amplitude_cap_held_out.py    # amplitude_cap_held_out.md, .json

amplitude_cap.py held its choice (breakaway cap 1.4 below 2 mm) out on seeds 9 and 10: 1 / 1
above 1 % of 1080 + 1080 for both rows, the same 3-mm S-curve (a move the cap does not act on).
Above 1 % is rarer than one in a thousand moves, so two seeds cannot rank the rows: here
fresh seeds 11-16 first (never run before), then seeds 0-8 (the seeds whose six 1-mm misses at
2 kg, README.md, led to confining the cap to short moves: not held out for that choice).
"""

from servopneu_jax.cli.main import HELD_OUT_GRID

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import amplitude_cap


CHOSEN = "breakaway cap 1.4 below 2 mm"
#: section label: noise seeds
SEEDS = {"fresh noise seeds": (11, 12, 13, 14, 15, 16),
         "the seeds that led to the gate": (0, 1, 2, 3, 4, 5, 6, 7, 8)}


def main():
    rows = {label: study.with_settings(study.TUNED, **amplitude_cap.ROWS[label])
            for label in (next(iter(amplitude_cap.ROWS)), CHOSEN)}
    results, text = {}, []
    for name, seeds in SEEDS.items():
        results[name] = {}
        section = study.outlier_section(
            f"Held-out grid, {name}", rows, HELD_OUT_GRID, seeds, results[name],
            f"The scenarios above 1 % overshoot, beyond 20 um or hunting ({name})")
        text += section
        print("\n".join(section), flush=True)
    study.write_outputs("amplitude_cap_held_out", results, text)


if __name__ == "__main__":
    main()

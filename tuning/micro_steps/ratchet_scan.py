"""What the ratchet set leaves with FINE_DEFAULTS, and with three settings that act near the
target: a measurement, not a choice.

    python tuning/micro_steps/ratchet_scan.py    # ratchet_scan.md, .json (13 min)

The ratchet set (cap_range.py: 2.05 / 2.15 kg, +-165 / 175 / 183 mm, +-7 / 9 / 11-mm moves,
development noise seeds 7-66) is where the hunting pattern of the held-out seeds shows up on a
development grid. cap_range.py found the breakaway cap on its moves from 5 to 12 mm ends the
hunting there but leaves 19 S-curves 20-22 um off: with B held near 1.4 times the measured
force the creeping pushes that finish a move start lower and gain 5 um each instead of 10-25.
Here FINE_DEFAULTS and three settings that change what a push near the target does without
lowering B: the near band's one count from 0.9 and 0.95 B instead of B (`near_force`), and a
brake margin of three counts instead of two (`brake_margin` 15 um: a push from 17-22 um short
then ends on its first count as an arrival). The ratchet set only; nothing here is chosen.
"""

from servopneu_jax.control.fine_positioning import ENCODER_COUNT

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import cap_range


#: label: settings on top of FINE_DEFAULTS (the first row pinned as cap_range.py's)
ROWS = {"FINE_DEFAULTS": cap_range.ROWS["FINE_DEFAULTS (breakaway cap below 2 mm)"],
        **{f"one count from {force:g} B": {"near_force": force, **study.PEAK_RECORD}
           for force in (0.9, 0.95)},
        "brake margin 3 counts (15 um)": {"brake_margin": 3 * ENCODER_COUNT, **study.PEAK_RECORD}}


def main():
    rows = {label: study.with_settings(study.TUNED, **settings)
            for label, settings in ROWS.items()}
    results = {}
    text = study.outlier_section(
        f"{cap_range.RATCHET_SET[0].upper()}{cap_range.RATCHET_SET[1:]}", rows,
        cap_range.RATCHET_GRID, cap_range.RATCHET_SEEDS, results,
        "The scenarios above 1 % overshoot, beyond 20 um or hunting")
    study.write_outputs("ratchet_scan", results, text)


if __name__ == "__main__":
    main()

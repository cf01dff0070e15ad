"""FINE_DEFAULTS with the reversal wait, and the defaults before it, on fresh held-out seeds
213-242 (no study had run them): the check that follows each change of the defaults.

    python tuning/micro_steps/reversal_wait_fresh.py    # reversal_wait_fresh.md, .json (15 min)

reversal_wait.py took the wait into FINE_DEFAULTS because it changed no count on any sweep the
defaults had been measured on; these seeds are the first it did not see. Measured: both rows 0
of 32400 moves above 1 %, none beyond 20 um (max e_ss 0.018 / 0.008 mm), none hunting or
unstable, mean command activity 1426 / 1115 V (S-curves / steps), the same counts.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import one_mm_moves

TITLE = "Held-out grid, fresh noise seeds 213-242"
#: label: settings on top of FINE_DEFAULTS
ROWS = {"FINE_DEFAULTS (reversal wait 0.3 s)": study.REVERSAL_WAIT,
        "the defaults before (no reversal wait)": study.RECORD_SPEED}


def main():
    study.held_out_seed_sets("reversal_wait_fresh", ROWS, {TITLE: one_mm_moves.HELD_OUT_SEEDS})


if __name__ == "__main__":
    main()

"""FINE_DEFAULTS on fresh held-out seeds 243-302 (no study had run them): the residual's rate.

    python tuning/micro_steps/defaults_fresh.py    # defaults_fresh.md, .json (15 min)

Every check after a change of the defaults ran 30 fresh seeds against the defaults before; since
the reversal wait (reversal_wait_fresh.py, seeds 213-242) the defaults have not changed, and the
held-out record stood at 3 of 164160 moves above 1 % overshoot (1-mm moves at 2 kg, 1.01-1.21 %;
tuning/best/README.md). These 60 seeds (64800 moves) measure that rate on moves no choice saw;
encoder_overshoot.py reads every such move's overshoot through the encoder. Since the set-point
ramp joined FINE_DEFAULTS (ramp_band_steps.py) the row is pinned to the defaults it measured,
`study.REVERSAL_WAIT`.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study

TITLE = "Held-out grid, fresh noise seeds 243-302"
SEEDS = tuple(range(243, 303))


def main():
    study.held_out_seed_sets("defaults_fresh", {"FINE_DEFAULTS": study.REVERSAL_WAIT},
                             {TITLE: SEEDS})


if __name__ == "__main__":
    main()

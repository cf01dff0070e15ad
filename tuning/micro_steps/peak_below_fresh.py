"""FINE_DEFAULTS since the peak record below 3.5 mm (peak_below.py's chosen row) on fresh
held-out seeds 423-452: the rate after the change, on seeds no study had run (a measurement, not
a choice).

    python tuning/micro_steps/peak_below_fresh.py    # peak_below_fresh.md, .json (6 min)

peak_below.py held the row out on fresh seeds 393-422 beside the defaults before (a tie, one
150-mm S-curve 23.7 um off with each); peak_below_seeds.py ran it on the defaults before's seeds
303-392 (not fresh). These 30 seeds (32400 moves) are the next free ones.

Measured (peak_below_fresh.md, 5 min alone): 0 / 0 above 1 % (S-curves / steps), none beyond
20 um (max e_ss 0.014 / 0.011 mm), none hunting or unstable; command activity 1440 / 1196 V.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import peak_below

TITLE = "Held-out grid, fresh noise seeds 423-452"
SEEDS = tuple(range(423, 453))


def main():
    study.held_out_seed_sets("peak_below_fresh",
                             {peak_below.CHOSEN: peak_below.ROWS[peak_below.CHOSEN]},
                             {TITLE: SEEDS})


if __name__ == "__main__":
    main()

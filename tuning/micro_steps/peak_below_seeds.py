"""peak_below.py's chosen row (FINE_DEFAULTS since) on the held-out seeds the defaults before it
were measured on: the counts that tuning/best's criterion compares over every seed both ran.

    python tuning/micro_steps/peak_below_seeds.py    # peak_below_seeds.md, .json (15 min)

peak_below.py's rule took the peak record below 3.5 mm, and on its fresh seeds 393-422 it tied
the defaults before (one 150-mm S-curve 23.7 um off with each). The defaults before (the peak
record below 2 mm) were run on seeds 303-332 (ramp_band_steps.md), 333-362 (short_kinematic.md)
and 363-392 (short_kinematic_held_out.md), where the 3-mm step miss of seed 367 was the trace
that led to the candidate: here the row on those seeds (not fresh).
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import peak_below

#: title: seeds (the held-out seeds of ramp_band_steps.md, short_kinematic.md and
#: short_kinematic_held_out.md)
SEED_SETS = {"Held-out grid, noise seeds 303-332": tuple(range(303, 333)),
             "Held-out grid, noise seeds 333-362": tuple(range(333, 363)),
             "Held-out grid, noise seeds 363-392": tuple(range(363, 393))}


def main():
    study.held_out_seed_sets("peak_below_seeds",
                             {peak_below.CHOSEN: peak_below.ROWS[peak_below.CHOSEN]}, SEED_SETS)


if __name__ == "__main__":
    main()

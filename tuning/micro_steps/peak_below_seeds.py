"""peak_below.py's chosen row (FINE_DEFAULTS since) on the held-out seeds the defaults before it
were measured on: the counts that tuning/best's criterion compares over every seed both ran.

    python tuning/micro_steps/peak_below_seeds.py    # peak_below_seeds.md, .json (15 min)

peak_below.py's rule took the peak record below 3.5 mm, and on its fresh seeds 393-422 it tied
the defaults before (one 150-mm S-curve 23.7 um off with each). The defaults before (the peak
record below 2 mm) were run on seeds 303-332 (ramp_band_steps.md), 333-362 (short_kinematic.md)
and 363-392 (short_kinematic_held_out.md), where the 3-mm step miss of seed 367 was the trace
that led to the candidate: here the row on those seeds (not fresh).

Measured (peak_below_seeds.md, 17 min beside study.py): 3 of 97200 moves outside the bounds
against the defaults before's 5: seeds 303-332 1 / 0 above 1 % (S-curves / steps; the same 1-mm
S-curve of seed 325, 1.80 %), 333-362 0 / 0 and the same 150-mm S-curve 20.2 um off (seed 343),
363-392 1 / 0 (the 1-mm S-curve of seed 380, 1.03 %; the defaults before 2 / 1: with it the 3-mm
S-curve of seed 389 and the 3-mm step of seed 367, which end within 1 %); none hunting or
unstable, max e_ss 0.020 / 0.009 mm; command activity 1436-1438 / 1195-1196 V against
1425-1426 / 1183-1185 (+0.8 / +1.0 %).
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

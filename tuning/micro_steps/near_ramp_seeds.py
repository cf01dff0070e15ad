"""near_ramp.py's chosen row (FINE_DEFAULTS since) on the held-out seeds the defaults before it
were measured on: the counts that tuning/best's criterion compares over every seed both ran.

    python tuning/micro_steps/near_ramp_seeds.py    # near_ramp_seeds.md, .json (17 min)

near_ramp.py's rule took 1.05 F_s then 50 N/s, and on its fresh seeds 153-182 that row left
3 of 32400 moves outside the bounds against the defaults before's 2, none hunting either. The
mechanism it removes, hunting of 7-11-mm moves at 2 kg near the end stops, is rarer than one
move in 30000 on the held-out grid: the defaults before (the peak record) hunted once on seeds
23-52 (fresh_seeds.md, seed 35) and once on 93-122 (peak_record.md, seed 119). Here the row on
those seeds; neither set chose it (seed 119's hunting move was among the ten traced before the
rows were set, README.md of this folder says so).
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import near_ramp


CHOSEN = "near the target 1.05 F_s, then 50 N/s"
#: title: seeds (fresh_seeds.md's, peak_record.md's held-out seeds)
SEED_SETS = {"Held-out grid, noise seeds 23-52": tuple(range(23, 53)),
             "Held-out grid, noise seeds 93-122": tuple(range(93, 123))}


def main():
    study.held_out_seed_sets("near_ramp_seeds", {CHOSEN: near_ramp.ROWS[CHOSEN]}, SEED_SETS)


if __name__ == "__main__":
    main()

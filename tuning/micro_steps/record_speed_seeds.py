"""record_speed.py's chosen row (FINE_DEFAULTS since) on the held-out seeds the defaults before
it were measured on: the counts that tuning/best's criterion compares over every seed both ran.

    python tuning/micro_steps/record_speed_seeds.py    # record_speed_seeds.md, .json (21 min)

record_speed.py's rule took a record speed of 25 mm/s, and on its fresh seeds 183-212 that row
left 1 of 32400 moves outside the bounds against the defaults before's 2. The defaults before
(the near ramp) were run on seeds 23-52 and 93-122 (near_ramp_seeds.md) and 153-182
(near_ramp.md), where their misses of 52, 161, 165 and 169 were the traces that led to the
record speed: here the row on those seeds (not fresh).
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import record_speed


CHOSEN = "record from 25 mm/s"
#: title: seeds (near_ramp_seeds.md's and near_ramp.md's held-out seeds)
SEED_SETS = {"Held-out grid, noise seeds 23-52": tuple(range(23, 53)),
             "Held-out grid, noise seeds 93-122": tuple(range(93, 123)),
             "Held-out grid, noise seeds 153-182": tuple(range(153, 183))}


def main():
    study.held_out_seed_sets("record_speed_seeds", {CHOSEN: record_speed.ROWS[CHOSEN]},
                             SEED_SETS)


if __name__ == "__main__":
    main()

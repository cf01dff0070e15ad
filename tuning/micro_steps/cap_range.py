"""The breakaway cap also on the moves the pushes make all the way (`cap_from` 5 mm to `cap_to`
12 mm): chosen on the development grids and a ratchet set, held out on fresh seeds.

    python tuning/micro_steps/cap_range.py    # cap_range.md, .json (14 min)

At 2 kg near the end of the stroke the 10-mm moves are pushed all the way (shorter than
`track_band`), and the breakaway force B, the force target at each slip, ratchets from push to
push while the piston breaks away at a measured 38-46 N; the near band's one-count detection
then waits for a force target above the real breakaway, the finishing pushes are braked on
their second count and run past, and the move is flagged hunting (held-out seeds 35, 83, 90,
119; README.md, "The peak record on short moves"). The cap below 12 mm (cap_below.py) ended
those four, but capped the 2-5-mm moves too and left a 2.5-mm S-curve of the short-slip set
above 1 %. Here the cap acts below 2 mm as in FINE_DEFAULTS and again from 5 to 12 mm, so the
2-5-mm moves are as before. Traced first (`trace.py held-out scurve 2 0.185 0.01 --seed 119
--set cap_from=0.005 --set cap_to=0.012`, and seeds 35, 83, 90): the four end within 7.5 um,
none hunting.

The development grids show no hunting (seeds 1-6), so no remedy for it can be chosen there
alone. The ratchet set is a development grid for it: 2.05 / 2.15 kg, +-165 / 175 / 183 mm,
+-7 / 9 / 11-mm moves (no mass, position or move of the held-out grid) over development noise
seeds 7-66. Checked first with FINE_DEFAULTS on seeds 7-36: one S-curve hunting (seed 13,
2.05 kg, the +11-mm move from +183 mm, the traced pattern) of 2160, and one 11-mm step at
1.41 %. Rows on FINE_DEFAULTS over the five development grids (noise seeds 1-6), the
short-slip set (seeds 7-36) and the ratchet set; the choice rule of README.md picks a row, then
it and FINE_DEFAULTS are held out on noise seeds 123-152, which no held-out run had used.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import peak_record


#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time; a
#: later default that changes it is to be pinned here, as peak_record.py pins its own)
ROWS = {"FINE_DEFAULTS (breakaway cap below 2 mm)": {"cap_from": 0.0, "cap_to": 0.0,
                                                    **study.PEAK_RECORD},
        "breakaway cap below 2 mm and from 5 to 12 mm": {"cap_from": 5e-3, "cap_to": 1.2e-2,
                                                         **study.PEAK_RECORD}}
RATCHET_SET = "ratchet development set (2 kg, the 7-11-mm moves near the ends, seeds 7-66)"
RATCHET_GRID = ("2.05,2.15", "0.165,0.175,0.183,-0.165,-0.175,-0.183",
                "0.007,0.009,0.011,-0.007,-0.009,-0.011")
RATCHET_SEEDS = tuple(range(7, 67))
#: grid label: grid values (peak_record.py's and the ratchet set), and the seeds of those not
#: on study.DEVELOPMENT_SEEDS: the development sets of this study and of those after it
GRIDS = {**peak_record.GRIDS, RATCHET_SET: RATCHET_GRID}
GRID_SEEDS = {**peak_record.GRID_SEEDS, RATCHET_SET: RATCHET_SEEDS}
HELD_OUT = peak_record.HELD_OUT
HELD_OUT_SEEDS = tuple(range(123, 153))


def main():
    study.choose_and_hold_out("cap_range", ROWS, GRIDS, HELD_OUT, HELD_OUT_SEEDS,
                              grid_seeds=GRID_SEEDS)


if __name__ == "__main__":
    main()

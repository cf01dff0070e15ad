"""The 40-um near band and the kinematic factor 1.3 on moves shorter than 2 mm only
(`short_near_band`, `short_kinematic_speed`), and only while the reference stands
(`short_standing`): on one_mm_moves.py's development sets, the chosen row held out on fresh
seeds.

    python tuning/micro_steps/short_moves.py    # short_moves.md, .json (first run 14 min)

one_mm_moves.py tried the two changes that end the three traced 1-mm misses (seeds 100, 161,
186) on every move: together they left none of the one-mm set's moves (0.9-1.1 mm at 2.05-2.25
kg) and none of the short-slip set's (0.8-2.5 mm) outside the bounds, but 12-47 S-curves on
each of the five sets with longer moves (light, corner, 20-35-mm, wider, ratchet) ended 20-47 um
off (the kinematic factor alone 3-28 on all five, the near band alone 1-3 on four), so the
rule kept FINE_DEFAULTS. The bound is relative: 1 % of a 1-mm move is
two encoder counts, less than the 30-40 um a slip at 2 kg runs on after its brake; of a 20-mm
move it is 0.2 mm. So here both act only on moves shorter than `peak_below` (2 mm, where the
peak record acts too). A first run of that row alone left one 20-35-mm S-curve 24 um off and
two record-set S-curves above 1 %: a move's length is the reference's travel so far, so the
first 2 mm of a longer move count as short, and the pushes that track an S-curve's start ran
with the short settings (traced: `trace.py "20-35 mm" scurve 4.25 -0.175 -0.02 --seed 2`, the
trajectories part at the return's start). So a third row applies them only while the
reference stands, where the move's length is known: the 1-mm steps' misses (seeds 100, 186)
end 0.00 % with it, that S-curve is the defaults' to the last digit, and the S-curve miss (seed
161, braked while the reference still crept to its end) stays 1.21 %. FINE_DEFAULTS' summaries
on the development sets are one_mm_moves.json's and the first run's row is that run's (the
same code and settings: the new settings are off, bit-identical), not run again: rerun
one_mm_moves.py and the first run where their rows have changed. The choice rule of README.md
picks a row, which is held out on fresh seeds 213-242. A third run adds the 40-um near band
alone below 2 mm on a standing reference: the traced finishes of the second run's misses crept
because the kinematic factor left their last slips further short.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import one_mm_moves


DEFAULTS = one_mm_moves.DEFAULTS
SHORT = {"short_near_band": 4e-5, "short_kinematic_speed": 1.3, **study.RECORD_SPEED}
BELOW_2_MM = "near band 40 um, kinematic factor 1.3, below 2 mm"
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time)
STANDING = f"{BELOW_2_MM}, on a standing reference"
ROWS = {DEFAULTS: one_mm_moves.ROWS[DEFAULTS],
        BELOW_2_MM: SHORT,
        STANDING: {**SHORT, "short_standing": 1.0},
        "near band 40 um below 2 mm, on a standing reference": {
            "short_near_band": 4e-5, "short_standing": 1.0, **study.RECORD_SPEED}}
#: the study that ran each reused row: row label -> its JSON (the earlier runs' are this one's)
STORED = {DEFAULTS: "one_mm_moves.json", BELOW_2_MM: "short_moves.json",
          STANDING: "short_moves.json"}


def main():
    one_mm_moves.choose_on_these_sets("short_moves", ROWS,
                                      one_mm_moves.stored_summaries(STORED))


if __name__ == "__main__":
    main()

"""The peak record below 3.5 mm (`peak_below` 3.5 mm, FINE_DEFAULTS 2 mm): on one_mm_moves.py's
nine development sets against FINE_DEFAULTS, the chosen row held out on fresh seeds 393-422.

    python tuning/micro_steps/peak_below.py    # peak_below.md, .json (25 min)

Why: FINE_DEFAULTS' held-out 3-mm step miss of seed 367 (2 kg, 1.04 %) is the trailing record:
a slower brake's measured speed, which trails the slip, lowered the slip acceleration on record
(8.6 -> 5.6 m/s^2), and the next slip, about 8.3 m/s^2, was braked late and stopped 28 um past.
The peak record (keep the fastest slip, record from 10 mm/s) prevents that on moves shorter than
`peak_below`; a 3-mm step is outside the 2-mm gate from its start. On the three-mm tail set
(tail_rate_3mm.py, 201600 moves) FINE_DEFAULTS leave 28 S-curves and 5 steps above 1 %; with
the gate at 3.5 mm none (`screen.py --sets tail-3mm --set peak_below=3.5e-3`, printout
tail_3mm_peak_below_3.5mm.txt), and on the nine sets 2 against 3 (nine_sets_peak_below_3.5mm.txt).
FINE_DEFAULTS' summaries on the nine sets are ramp_band_steps.json's (its chosen row is
FINE_DEFAULTS of now), not run again. The choice rule of README.md picks a row; unless it is
the first, both are held out on the fresh seeds.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import one_mm_moves
import ramp_band_steps

DEFAULTS = "FINE_DEFAULTS (the peak record below 2 mm)"
CHOSEN = "peak record below 3.5 mm"
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time)
ROWS = {DEFAULTS: {}, CHOSEN: {"peak_below": 3.5e-3}}
HELD_OUT_SEEDS = tuple(range(393, 423))


def main():
    # FINE_DEFAULTS' summaries on the nine sets: ramp_band_steps.json's row, under DEFAULTS
    stored = one_mm_moves.stored_as(ramp_band_steps.CHOSEN, "ramp_band_steps.json", DEFAULTS)
    one_mm_moves.choose_on_these_sets("peak_below", ROWS, stored, HELD_OUT_SEEDS)


if __name__ == "__main__":
    main()

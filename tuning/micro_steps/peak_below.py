"""The peak record below 3.5 mm (`peak_below` 3.5 mm, FINE_DEFAULTS 2 mm): on one_mm_moves.py's
nine development sets against FINE_DEFAULTS, the chosen row held out on fresh seeds 393-422.

    python tuning/micro_steps/peak_below.py    # peak_below.md, .json (27 min)

Why: FINE_DEFAULTS' held-out 3-mm step miss of seed 367 (2 kg, 1.04 %) is the trailing record:
a slower brake's measured speed, which trails the slip, lowered the slip acceleration on record
(8.6 -> 5.6 m/s^2), and the next slip, about 8.3 m/s^2, was braked late and stopped 28 um past.
The peak record (keep the fastest slip, record from 10 mm/s) prevents that on moves shorter than
`peak_below`; a 3-mm step is outside the 2-mm gate from its start. On the three-mm tail set
(tail_rate_3mm.py, 201600 moves) FINE_DEFAULTS leave 28 S-curves and 5 steps above 1 %; with
the gate at 3.5 mm none (`screen.py --sets tail-3mm --set peak_below=3.5e-3`, printout
tail_3mm_peak_below_3.5mm.txt), and on the nine sets 2 against 3 (nine_sets_peak_below_3.5mm.txt).
FINE_DEFAULTS' summaries on the nine sets are ramp_band_steps.json's (its chosen row was
FINE_DEFAULTS then: `ramp_band_steps.chosen_summaries`), not run again. The choice rule of
README.md picks a row; unless it is the first, both are held out on the fresh seeds.

Measured (peak_below.md, 27 min beside the suite): the nine sets as screened, 2 against 3
outside the bounds, none beyond 20 um or hunting: the rule takes the row. On fresh seeds
393-422 (32400 moves a row) a tie: 0 / 0 above 1 % each (S-curves / steps), and each the same
S-curve 23.7 um off (seed 421, 2 kg from -92.5 mm by +150 mm: handed over 2.49 mm short, its
last slip stops 86 um short and the creeping finish, about 10 um per 70-80 ms, is 18 um short
when the return starts; traced, the mechanism of seed 343); command activity 1436 / 1195 V
against 1425 / 1184 (+0.8 / +0.9 %). Its case rests on the three-mm tail set (0 against 33).
FINE_DEFAULTS since (README.md, "A second tail set"): the first row is pinned to the defaults
before (`study.SET_POINT_RAMP`), the chosen one to FINE_DEFAULTS from then to the light slip
decel (`study.PEAK_BELOW`, light_slip_decel.py); peak_below_seeds.py has it on
the held-out seeds the defaults before ran (303-392).
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import one_mm_moves
import ramp_band_steps

DEFAULTS = "FINE_DEFAULTS (the peak record below 2 mm)"
CHOSEN = "peak record below 3.5 mm"
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time)
ROWS = {DEFAULTS: study.SET_POINT_RAMP, CHOSEN: {"peak_below": 3.5e-3, **study.PEAK_BELOW}}
HELD_OUT_SEEDS = tuple(range(393, 423))


def main():
    one_mm_moves.choose_on_these_sets("peak_below", ROWS,
                                      ramp_band_steps.chosen_summaries(DEFAULTS), HELD_OUT_SEEDS)


def chosen_summaries(label):
    """The chosen row's stored summaries on the nine sets (peak_below.json), their keys under
    `label`: FINE_DEFAULTS from the peak record below 3.5 mm to the light slip decel
    (`study.PEAK_BELOW`), what the studies of that time compared a candidate with."""
    return one_mm_moves.stored_as(CHOSEN, "peak_below.json", label)


if __name__ == "__main__":
    main()

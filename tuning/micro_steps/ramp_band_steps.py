"""The near ramp from 40 um on set-point references only (`ramp_band` 40 um with
`ramp_band_steps`): on one_mm_moves.py's nine development sets against FINE_DEFAULTS, the chosen
row held out on fresh seeds 303-332.

    python tuning/micro_steps/ramp_band_steps.py    # ramp_band_steps.md, .json (22 min)

Why: the step misses of FINE_DEFAULTS (46 of the tail set's 100800 steps, three of the five
held-out misses) are a push 32-37 um short, just outside the 30-um near band, that ramps at 400
N/s through the breakaway with its force target 16 N ahead and slips 10-15 um past. The ramp
band of 40 um ends them (the tail set's steps: 0 above 1 %), but it also slows the pushes that
track an S-curve's creeping end, and 4 of the tail set's S-curves and 9 of the nine sets' ended
20-25 um off (tail_ramp_band_40um.txt, nine_sets_ramp_band_40um.txt). With `ramp_band_steps`
the band widens the near ramp only on a set-point reference (one that jumped, a step, or has
stood since the start); after a velocity reference the pushes ramp as FINE_DEFAULTS'.
FINE_DEFAULTS' summaries on the nine sets are reversal_wait.json's (its row "reversal wait 0.3
s" was FINE_DEFAULTS then), not run again. The choice rule of README.md picks a row; unless it
is the first, both are held out on the fresh seeds.

Measured (ramp_band_steps.md): every S-curve summary of the nine sets as FINE_DEFAULTS', the
steps above 1 % 1 (2), none beyond 20 um or hunting: 3 against 4 moves outside the bounds, the
steps' command activity +5 to +8 %; the rule takes the row. On fresh seeds 303-332 1 / 0 above
1 % (S-curves / steps; FINE_DEFAULTS 1 / 2, the S-curve the same move), none beyond 20 um (max
e_ss 0.015 / 0.009 mm), none hunting, steps 1184 V (1115). On the tail set (`screen.py --sets
tail --set ramp_band=4e-5 --set ramp_band_steps=1` before the change, printout
tail_ramp_band_steps.txt): steps 0 of 100800 above 1 % (46), S-curves 28 (28, every seed's
summary equal), 28 against 74 outside the bounds (p < 0.001). FINE_DEFAULTS since, so the first
row is pinned to the defaults before (`study.REVERSAL_WAIT`); the chosen one was FINE_DEFAULTS
until the peak record below 3.5 mm (peak_below.py) and is pinned to them (`study.SET_POINT_RAMP`).
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import one_mm_moves
import reversal_wait

DEFAULTS = "FINE_DEFAULTS (the near ramp within 30 um on every move)"
CHOSEN = "near ramp from 40 um on set-points"
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time)
ROWS = {DEFAULTS: study.REVERSAL_WAIT,
        CHOSEN: {"ramp_band": 4e-5, "ramp_band_steps": 1.0, **study.SET_POINT_RAMP}}
HELD_OUT_SEEDS = tuple(range(303, 333))


def main():
    # FINE_DEFAULTS' summaries on the nine sets: reversal_wait.json's row, under DEFAULTS
    stored = one_mm_moves.stored_as(reversal_wait.ROW, "reversal_wait.json", DEFAULTS)
    one_mm_moves.choose_on_these_sets("ramp_band_steps", ROWS, stored, HELD_OUT_SEEDS)


def chosen_summaries(label):
    """The chosen row's stored summaries on the nine sets (ramp_band_steps.json), their keys
    under `label`: FINE_DEFAULTS from the set-point ramp to the peak record below 3.5 mm
    (`study.SET_POINT_RAMP`), what the studies of that time compared a candidate with."""
    return one_mm_moves.stored_as(CHOSEN, "ramp_band_steps.json", label)


if __name__ == "__main__":
    main()

"""The slip offset kept through a move's ending (`ending_after_move` 1, FINE_DEFAULTS 0): on
one_mm_moves.py's nine development sets against FINE_DEFAULTS, the chosen row held out on
fresh seeds 453-482 (slip_decel.py has spent them since).

    python tuning/micro_steps/ending_after_move.py    # ending_after_move.md, .json (16 min)

Why: FINE_DEFAULTS' held-out miss of seed 421 (2 kg, a 150-mm S-curve, 23.7 um short) is a
creeping finish that the slip offset was made to prevent: after a move of the two-valve
controller a push from beyond `brake_offset` (65 um) predicts its stop with `slip_offset` (30
um), so that the last slip of a long move lands near the target instead of 0.1 mm short. The
gate, `after_move`, ends when pushes follow a moving reference, and this move's pushes took
over through the approach stop while the S-curve's reference still crept onto its end (slower
than `ending_speed`, 10 mm/s): the gate closed, every push predicted with 65 um, the last slip
stopped 86 um short and one-count pushes were 18 um short when the return started. With the
setting the ending reference is not followed (a reference that starts to move still is): the
push from 166 um short is braked at 24 mm/s instead of 14 and stops 26 um short, and the move
ends 7.5 um off (traced: `trace.py held-out scurve 2 -0.0925 0.15 --seed 421 --set
ending_after_move=1`). A traced miss that a setting ends is no evidence on its own (README.md,
"How much one such move says"): the nine sets and the long-move tail set (tail_rate_long.py,
`screen.py --sets tail-long`) count. FINE_DEFAULTS' summaries on the nine sets are
peak_below.json's chosen row (`peak_below.chosen_summaries`), not run again. The choice
rule of README.md picks a row; unless it is the first, both are held out on the fresh seeds.

Measured (ending_after_move.md, 16 min beside the long-move tail set): on the nine sets a tie, 2
against 2 outside the bounds, the same two moves (a one-mm S-curve at 1.36 %, a ratchet step at
1.41 %), none beyond 20 um or hunting; only the S-curves of the sets with moves beyond the 10-mm
track band change (light, corner, 20-35-mm, wider grids: every seed's summary), command activity
-0.5 to -1.0 % there. Ties go to the first row: the rule keeps FINE_DEFAULTS and the fresh seeds
stay fresh. On the long-move tail set (`screen.py --sets tail-long --set ending_after_move=1`,
17 min beside this study; printout tail_long_ending_after_move.txt): S-curves 2 of 50400 beyond
20 um against 6 (`draw_p` 0.29, a draw), none above 1 %, 1873 V (1895); every step summary as
FINE_DEFAULTS' (a step's reference does not creep onto its end). The two left (seeds 7154, 7464:
23.3 / 20.0 um, as with FINE_DEFAULTS) are the second mechanism, taken up in slip_decel.py.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import one_mm_moves
import peak_below

DEFAULTS = "FINE_DEFAULTS"
CHOSEN = "the slip offset kept through a move's ending"
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time,
#: `study.PEAK_BELOW`)
ROWS = {DEFAULTS: study.PEAK_BELOW, CHOSEN: {**study.PEAK_BELOW, "ending_after_move": 1.0}}
HELD_OUT_SEEDS = tuple(range(453, 483))


def main():
    one_mm_moves.choose_on_these_sets("ending_after_move", ROWS,
                                      peak_below.chosen_summaries(DEFAULTS), HELD_OUT_SEEDS)


if __name__ == "__main__":
    main()

"""The slip force raised (`slip_force_raise` 1: any slip braked at a measured force above the
recorded F_s raises it) held out beside FINE_DEFAULTS on fresh seeds 543-572: a measurement
for the next study, not the choice rule's.

    python tuning/micro_steps/slip_force_raise.py   # slip_force_raise.md, .json (about 12 min)

Why: on the mid-payload tail set (tail_rate_mid.py) FINE_DEFAULTS leave two long steps 21.1 um
short at 2.5 kg (from +110 mm by +80 mm): the push after the hand-over records F_s = 30 N while
the move controller's force still decays, below the later pushes' breakaway (37-38 N), and the
near ramp, which caps each push at 1.05 F_s and rises on at 50 N/s, then takes 235 ms a push.
With the raise each later slip lifts F_s to the force it was braked at, the pushes take 60-70
ms, and both steps end 7.5 um off (traced: `trace.py mid-payload step 2.5 0.11 0.08 --seed 7629
--set slip_force_raise=1`). Screened first (`screen.py --set slip_force_raise=1`, printouts
nine_sets_ / tail_mid_ / tail_ / tail_3mm_ / tail_long_slip_force_raise.txt): on the nine sets
2 against 2 outside the bounds, the same two moves; on the mid-payload tail set 0 against 2
(`screen.draw_p` 0.5, a draw); on the one-mm tail set the same 28 S-curves above 1 % at the same
overshoots; on the three-mm and long-move tail sets 0 against 0 (README.md, "Middle payloads").
Measured here (slip_force_raise.md, 12 min beside two tail screens): a tie, 1 of 32400 above 1 %
each (the same 1-mm S-curve at 2 kg, seed 544, 1.05 %), none beyond 20 um or hunting, max e_ss
0.013 / 0.011 mm each (S-curves / steps), command activity 1393 / 1192 V against 1392 / 1192.
Seeds 543-572 are spent; the next free one is 573. Not studied yet.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study

TITLE = "Held-out grid, fresh noise seeds 543-572"
SEEDS = tuple(range(543, 573))
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time)
ROWS = {"FINE_DEFAULTS": {"slip_force_raise": 0.0},
        "the slip force raised": {"slip_force_raise": 1.0}}


def main():
    study.held_out_seed_sets("slip_force_raise", ROWS, {TITLE: SEEDS})


if __name__ == "__main__":
    main()

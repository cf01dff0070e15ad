"""The slip decel gated to light payloads and S-curves (`ending_after_move` 1, `slip_decel`
4 m/s^2 from a slip acceleration on record of 5 m/s^2, after a velocity reference only;
FINE_DEFAULTS 0 then), screened on the nine sets and the long-move tail set, held out beside
FINE_DEFAULTS on fresh seeds 483-512: a measurement for the next study, not a choice.

    python tuning/micro_steps/slip_decel_gated.py   # its .md and .json (10 min)

Why: `slip_decel` 4 m/s^2 ends the creeping finish of long S-curves at 2 kg (the long-move
tail set: 0 against 6 beyond 20 um) and overshoots moves whose brakes stop as late as `decel`
predicts: 6.5-8-kg moves, and 2-kg steps near the ends (slip_decel.py: 166 nine-set and 477
held-out moves above 1 %). The slip acceleration on record, v^2 / (2 s) at the last slip's
brake, tells the payload (6-9 m/s^2 at 2-2.25 kg, 3.2 at 5.75 kg, 1.5 at 7.9 kg, traced), so
`slip_decel_from` 5 m/s^2 keeps the slip decel to light payloads; `slip_decel_curves` 1 keeps it
to moves after a velocity reference (an S-curve's), as no step of any set ended beyond 20 um.

Screened first (`screen.py --sets all` and `--sets tail-long` with the four settings, 11 / 17
min side by side; printouts nine_sets_slip_decel_gated.txt, tail_long_slip_decel_gated.txt): on
the nine sets 2 against 2 outside the bounds, the same two moves, every step summary and every
short move's as FINE_DEFAULTS', the S-curves of the sets with moves beyond the track band at
-2 to -5 % command activity; on the long-move tail set 0 against 6 S-curves beyond 20 um
(`draw_p` 0.031), max e_ss 0.013 against 0.023 mm, 1613 against 1895 V, every step as before.
Measured here (slip_decel_gated.md, 12 min beside the tail screen): a tie, 1 of 32400 above 1 %
each (the same 1-mm S-curve at 2 kg, seed 494, 1.07 %), none beyond 20 um or hunting, max e_ss
0.013 / 0.009 mm against 0.018 / 0.009 (S-curves / steps), command activity 1396 / 1195 V
against 1439 / 1195 (-3 % on S-curves), every step summary the same. Seeds 483-512 are spent.
The row was studied since (light_slip_decel.py) and is FINE_DEFAULTS (README.md, "Long
moves"); the first row is pinned to the defaults before.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study

TITLE = "Held-out grid, fresh noise seeds 483-512"
SEEDS = tuple(range(483, 513))
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time,
#: `study.PEAK_BELOW`; the second FINE_DEFAULTS since light_slip_decel.py)
ROWS = {"FINE_DEFAULTS": study.PEAK_BELOW,
        "slip decel 4 m/s^2 from 5 m/s^2 on S-curves, the slip offset through the ending": {
            "ending_after_move": 1.0, "slip_decel": 4.0, "slip_decel_from": 5.0,
            "slip_decel_curves": 1.0}}


def main():
    study.held_out_seed_sets("slip_decel_gated", ROWS, {TITLE: SEEDS})


if __name__ == "__main__":
    main()

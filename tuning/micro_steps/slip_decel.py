"""The slip offset kept through a move's ending with its stop predicted at 4 m/s^2
(`ending_after_move` 1, `slip_decel` 4 m/s^2; FINE_DEFAULTS 0, 0): on one_mm_moves.py's nine
development sets and the long-move tail set against FINE_DEFAULTS, the chosen row held out on
fresh seeds 453-482.

    python tuning/micro_steps/slip_decel.py    # slip_decel.md, .json (40 min)

Why: the long-move tail set (tail_rate_long.py: 80 / 140-mm moves at 2.05-2.25 kg, seeds
6600-7499) holds 6 S-curves beyond 20 um with FINE_DEFAULTS, each a creeping finish: the last
slip stops 0.1 mm short and one-count pushes of 5 um each 40-55 ms have not ended when the
return starts. Two mechanisms leave the last slip short. (1) The slip offset's gate closes on
an S-curve's creeping end (ending_after_move.py): `ending_after_move` ends 4 of the 6 and ties
on the nine sets (2 against 2, the same moves), so the rule kept FINE_DEFAULTS. (2) After a
move a slip is braked on a stop predicted at `decel`, 2 m/s^2, and stops far sooner: traced
(the long-move S-curve of seed 7154, 2.25 kg from +20 mm by -140 mm, and the held-out ones of
seeds 343 and 421), brakes at 13, 27, 38, 41 mm/s true stop within 35, 80, 130, 175 um, about v
x 3-4 ms, where v^2 / (2 x 2 m/s^2) + v x 0.75 ms predicts 52, 200, 390, 450 um; each slip
then lands at half the distance and the last one 0.1 mm short. At 4 m/s^2 (3 and 6 do the
same there) the three traced moves end 7.5 um off. `slip_decel` acts on the pushes that
predict with the slip offset only: after a move of the two-valve controller (one beyond the
10-mm track band, where 1 % is 0.1 mm or more), from beyond `brake_offset`. FINE_DEFAULTS'
summaries are peak_below.json's chosen row on the nine sets and tail_rate_long.json's of the
time (`light_slip_decel.defaults_before`), not run again. The choice rule of README.md, here
over the ten sets (`light_slip_decel.GRIDS`), picks a row; unless it is the first, both are
held out on the fresh seeds.

Measured (slip_decel.md, 40 min, partly beside other runs): on the long-move tail set the row
ends all six moves beyond 20 um (max e_ss 0.012 mm against 0.023) at 15 / 20 % less command
activity (S-curves / steps: 1606 / 1255 V against 1895 / 1572); on the nine sets it leaves 166
moves above 1 % against 2 (steps of the corner, 20-35-mm, wider and ratchet sets: 29, 23, 41,
69), none beyond 20 um. Held out on fresh seeds 453-482: 43 / 434 above 1 % against 1 / 0 (305
of them 8-kg steps, 128 6.5-kg steps), none beyond 20 um either way. Traced: a stop's distance
is not one deceleration. At 7.9 kg (corner set, seed 1, the +20-mm step from -182 mm) a brake at
16.5 mm/s stops 80 um on (v x 4.8 ms); at 2.05 kg near an end (ratchet set, seed 10, the -11-mm
step from -183 mm) 32 mm/s stops 280 um on (8.8 ms), where mid-stroke 2-kg brakes stop within v
x 3-4 ms: `decel` 2 m/s^2 is the worst case, and 4 m/s^2 runs those pushes 0.1-0.4 mm past. NOT
ADOPTED. The choice rule, over the ten sets, takes the row: FINE_DEFAULTS' six long-move misses
beyond 20 um make it ineligible, and the one eligible row wins whatever its moves above 1 %. The
rule was written for rows that all pass its veto on the nine sets; where the defaults fail it on
a set, it ranks no longer (README.md, "For a person to decide"). The fresh seeds 453-482 are
spent; the next free one is 483.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import cap_range
import light_slip_decel

DEFAULTS = "FINE_DEFAULTS"
CHOSEN = "the slip offset kept through a move's ending, its stop at 4 m/s^2"
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time,
#: `study.PEAK_BELOW`)
ROWS = {DEFAULTS: study.PEAK_BELOW,
        CHOSEN: {**study.PEAK_BELOW, "ending_after_move": 1.0, "slip_decel": 4.0}}
HELD_OUT_SEEDS = tuple(range(453, 483))


def main():
    study.choose_and_hold_out("slip_decel", ROWS, light_slip_decel.GRIDS, cap_range.HELD_OUT,
                              HELD_OUT_SEEDS, grid_seeds=light_slip_decel.GRID_SEEDS,
                              stored=light_slip_decel.defaults_before(DEFAULTS))


if __name__ == "__main__":
    main()

"""The kinematic factor 1.15 on short moves, which the choice rule does not take (one short-slip
S-curve of the nine sets 20.4 um off), held out anyway beside FINE_DEFAULTS on fresh seeds
363-392: a measurement for the decision README.md leaves to a person (whether the rule should
count moves outside the bounds rather than veto on one), not a choice. Both rows are pinned
to the defaults of that time (`study.SET_POINT_RAMP`: the peak record below 2 mm).

    python tuning/micro_steps/short_kinematic_held_out.py   # its .md and .json (7 min)

Why: on the tail set 1.15 leaves 9 of 100800 S-curves above 1 % against 28 (p = 0.003) with
none beyond 20 um, and over the tail set and the nine sets 11 moves outside the bounds against
31; the rule's veto rests on one move. Held out, the question is whether the factor's cost,
moves left to creep, shows on the held-out grid's other masses and moves.

Measured (short_kinematic_held_out.md, 7 min): FINE_DEFAULTS 3 of 32400 moves outside the
bounds (a 1-mm and a 3-mm S-curve at 2 kg, 1.03 % each, seeds 380 and 389; a 3-mm step at 2 kg,
1.04 %, seed 367), the factor 1.15 1 (the same step); none beyond 20 um in either (max e_ss
0.017 / 0.009 mm, S-curves / steps, both), none hunting or unstable; command activity 1429 /
1194 V against 1425 / 1185 (+0.3 / +0.8 %). 1 against 3 is a draw on its own; with the tail set
and the nine sets, 12 against 34 (`screen.draw_p` 0.002).
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study

TITLE = "Held-out grid, fresh noise seeds 363-392"
SEEDS = tuple(range(363, 393))
#: label: settings on top of FINE_DEFAULTS
ROWS = {"FINE_DEFAULTS (kinematic factor 1 on every move)": study.SET_POINT_RAMP,
        "kinematic factor 1.15 below 2 mm": {"short_kinematic_speed": 1.15,
                                             **study.SET_POINT_RAMP}}


def main():
    study.held_out_seed_sets("short_kinematic_held_out", ROWS, {TITLE: SEEDS})


if __name__ == "__main__":
    main()

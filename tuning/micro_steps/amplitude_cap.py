"""The breakaway cap confined to short moves (`cap_below`): a prototype measured.

    python tuning/micro_steps/amplitude_cap.py    # amplitude_cap.md, amplitude_cap.json

The cap c (`breakaway_cap`: B rises above max(B, c |F - F_0|) no further), measured on every
move (branch breakaway-cap, breakaway_cap.py and .md there; README.md, "After the near band"),
cut the five development grids' overshoots 9 -> 0-5 of 9432 but left 5-177 moves beyond 20
um, all those listed 15-25-mm moves, where 1 % is 150-250 um and a slip's 10-20 um overshoot
counts for nothing. Every overshoot above 1 % left on held-out seeds 0-8 was a 1-mm move. With
`cap_below` = 2 mm the cap acts only on moves shorter than 2 mm, where 1 % of the move lies
inside the 20-um error band (the move: |x_ref - the reference where it last started to move|,
the travel so far, so the pushes that track a longer move's first 2 mm are capped too).
Rows, on top of FINE_DEFAULTS of the time (the first row: no cap, as FINE_DEFAULTS were
before this choice), over noise seeds 1-6 on the development grids that hold moves shorter
than 2 mm (smallest, light, wider; the corner and 20-35-mm grids, whose moves are all 20 mm
or more, in amplitude_cap_corners.py, run after); the choice rule of README.md picks a row, then
that row and the first are held out on noise seeds 9 and 10. study.py, rerun with the choice,
made it FINE_DEFAULTS (cap 1.4 below 2 mm); amplitude_cap_held_out.py holds it out on more
seeds.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import first_record


#: label: settings on top of FINE_DEFAULTS (pinned to the defaults before the hand-over offset,
#: those of the time)
CAP_BELOW = 2e-3  # [m]
ROWS = {"the defaults before the cap (no cap)": study.NEAR_BAND,
        **{f"breakaway cap {cap:g} below 2 mm": {**study.BREAKAWAY_CAP, "breakaway_cap": cap,
                                                 "cap_below": CAP_BELOW}
           for cap in (1.4, 1.25, 1.1)}}
#: grid label: grid values
GRIDS = {name: grid for name, grid in first_record.GRIDS.items() if "corner" not in name
         and "20-35" not in name} | {"wider development grid (study.py)":
                                    study.WIDE_DEVELOPMENT_GRID}
HELD_OUT = "held-out grid (the first check of the chosen row)"
HELD_OUT_SEEDS = (9, 10)


def main():
    study.choose_and_hold_out("amplitude_cap", ROWS, GRIDS, HELD_OUT, HELD_OUT_SEEDS)


if __name__ == "__main__":
    main()

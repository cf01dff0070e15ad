"""Near the target, pushes that ramp fast up to the last slip's measured force and slowly beyond
it (`near_ceiling`, `near_ramp`, FINE_DEFAULTS since): rows on the development grids and the
ratchet set, the chosen row held out on fresh seeds.

    python tuning/micro_steps/near_ramp.py    # near_ramp.md, .json (46 min)

A slip at 2 kg runs 20-40 um on after its second count whatever the detection (README.md,
"What B is"): the force target leads the measured force by the force loop's lag (35-43 ms), so
at the 400 N/s ramp the piston breaks away with 14-17 N more on its way. A flat ceiling at
c F_s (F_s the measured force at the brake of the last slip recorded; branch near-ceiling)
stops that, but a push whose ceiling lies below the breakaway then creeps for the rest of the
dwell (two ratchet-set S-curves 21.6 / 21.8 um off at c = 1.05). With `near_ramp` r the
target of a push that starts within `near_band` (30 um) ramps at 400 N/s up to c F_s and at r
beyond: it always breaks away, r x lag (2-4 N at 50-100 N/s) past the breakaway force. Traced
first, the ratchet set's six moves FINE_DEFAULTS leave outside the bounds (seeds 13, 46, 51,
56, 61, 63), the ceiling's two stalls (seeds 49, 59), the held-out seed-119 hunting move and
the light grid's seed-4 S-curve that `near_start` left 20.5 um short: with c = 1.05, r = 50 N/s
and with c = 1.0, r = 100 N/s all ten end within 13.5 um, none hunting (FINE_DEFAULTS: four
hunting, two 21.4 / 21.5 um off; the flat 1.05 ceiling: 21.6 / 21.8 um). Rows on FINE_DEFAULTS
over the five development grids (noise seeds 1-6), the short-slip set (seeds 7-36) and the
ratchet set (seeds 7-66); the choice rule of README.md picks a row, which is held out on fresh
seeds 153-182 (no study has run them).
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import study
import cap_range


#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time, pinned;
#: every row pinned to the defaults of the time, before the record speed)
ROWS = {"FINE_DEFAULTS (no ceiling)": study.PEAK_RECORD,
        **{f"near the target {c:g} F_s, then {r:g} N/s": {"near_ceiling": c, "near_ramp": r,
                                                          **study.NEAR_RAMP}
           for c, r in ((1.05, 50.0), (1.0, 100.0), (1.0, 50.0))}}
HELD_OUT_SEEDS = tuple(range(153, 183))


def main():
    study.choose_and_hold_out("near_ramp", ROWS, cap_range.GRIDS, cap_range.HELD_OUT,
                              HELD_OUT_SEEDS, grid_seeds=cap_range.GRID_SEEDS)


if __name__ == "__main__":
    main()

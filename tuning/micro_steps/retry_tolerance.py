"""A hold on a standing reference left only beyond a retry tolerance of 12.5 um
(`retry_tolerance`; FINE_DEFAULTS: off, `tolerance` 7.5 um), on one_mm_moves.py's nine
development sets against FINE_DEFAULTS.

    python tuning/micro_steps/retry_tolerance.py    # retry_tolerance.md, .json (11 min)

Why: traced, the pushes of a dwell end where the encoder first reads within `tolerance`, 7.5 um
short, which is a count edge (the targets sit on count centres); the bristles' sub-um
relaxation flips the reading between one and two counts, and each flip to two starts a push
that the next sub-um of creep ends as an arrival (`brake_margin`): 15 pushes from 2.905 s to
the dwell's end at 3.5 s, the true position within 1 um (held-out seed 161's S-curve: README.md,
"no push at a count edge"). With the retry tolerance a reading of two counts no longer starts a
push; three do. FINE_DEFAULTS' summaries are one_mm_moves.json's (run before
the reversal wait, which changes none of these sets' counts), not run again. The choice rule
of README.md picks a row, held out on one_mm_moves.HELD_OUT_SEEDS if it is not the first.
"""

# the folder's other scripts (each is run as a script: its folder is on sys.path)
import one_mm_moves
import study

DEFAULTS = one_mm_moves.DEFAULTS
#: label: settings on top of FINE_DEFAULTS (the first row is FINE_DEFAULTS of the time)
ROWS = {DEFAULTS: one_mm_moves.ROWS[DEFAULTS],
        "retry tolerance 12.5 um": {"retry_tolerance": 1.25e-5, **study.REVERSAL_WAIT}}


def main():
    one_mm_moves.choose_on_these_sets(
        "retry_tolerance", ROWS, one_mm_moves.stored_summaries({DEFAULTS: "one_mm_moves.json"}))


if __name__ == "__main__":
    main()

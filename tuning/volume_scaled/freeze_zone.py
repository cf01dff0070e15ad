"""What bounds the two-valve loop's steady-state error: the freeze zone, then the creep.

    python tuning/volume_scaled/freeze_zone.py   # about 3 min; writes freeze_zone.md, .json

The two-valve controller has no integrator on the position error: its pressure controller's
integrator (eqs 3.3, 3.4) drives the auxiliary pressure to p_ref, and so the piston to the
target, and it is held while |e_x| < `freeze`. The best universal tuning (refined_wide.json)
has a 0.454-mm zone and ends its held-out moves at most 0.446 mm off: the zone bounds e_ss.
Every exploration of config.toml, refine.toml and refine_wide.toml drew zones of 0.15 mm or
more. This evaluates refined_wide.json's gains with the zone narrowed (0.3 to 0.05 mm) on
the held-out grid of `servopneu evaluate` (540 S-curves and 540 steps, noise seed 0) with the
1.5-s dwell of every study, and, with the 0.1-mm zone, with dwells of 3 and 6 s: inside a
narrow zone the integrator pushes the stuck piston on, and the error left when the dwell
ends is what the creep has not yet covered.
"""

import dataclasses
import pathlib

from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.gains_json import read_gains_json
from servopneu_jax.io.json_file import write_json
from servopneu_jax.tune.held_out import evaluate_rows, grid_line, table

HERE = pathlib.Path(__file__).resolve().parent
FREEZE_ZONES = (3e-4, 2e-4, 1e-4, 5e-5)  # [m], beside refined_wide.json's own 0.454 mm
NARROW_ZONE = 1e-4  # [m], the one of FREEZE_ZONES run with the longer dwells too
DWELL = 1.5  # [s], the studies' dwell
LONGER_DWELLS = (3.0, 6.0)  # [s], for NARROW_ZONE and for refined_wide.json's own zone


def narrowed(zone):
    """The row label of refined_wide.json's gains with the freeze zone `zone` [m]."""
    return f"refined_wide.json, freeze {1e3 * zone:g} mm"


def main():
    kind, gains, _ = read_gains_json(HERE / "refined_wide.json")
    own = f"refined_wide.json (freeze {1e3 * float(gains.freeze):.3f} mm)"
    rows = {own: (kind, gains)}
    for zone in FREEZE_ZONES:
        rows[narrowed(zone)] = (kind, dataclasses.replace(gains, freeze=zone))
    first = f"dwell {DWELL:g} s"
    results = {first: evaluate_rows(rows, DWELL)}
    text = ["# The freeze zone and the dwell (refined_wide.json's gains)", "",
            f"## Narrower freeze zones, dwell {DWELL:g} s", "", grid_line(DWELL), "",
            table(results[first]), ""]
    for dwell in LONGER_DWELLS:
        title = f"dwell {dwell:g} s"
        results[title] = evaluate_rows(
            {label: rows[label] for label in (own, narrowed(NARROW_ZONE))}, dwell)
        text += [f"## Dwell {dwell:g} s", "", grid_line(dwell), "", table(results[title]), ""]
    write_json(HERE / "freeze_zone.json", results)
    atomic_write_text(HERE / "freeze_zone.md", "\n".join(text))
    print("\n".join(text))


if __name__ == "__main__":
    main()

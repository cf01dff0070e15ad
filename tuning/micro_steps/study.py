"""Fine positioning by micro-steps: how FINE_DEFAULTS were chosen, and what they give held out.

    python tuning/micro_steps/study.py      # about 80 min on 2 cores: results.md,
                                            # evaluation.json, gains.json

1. Development grid (the choice): masses 2.25, 4.25, 7.25 kg, positions -175, -60, 60, 175 mm,
   moves +-(2, 5, 20, 60, 120) mm, dwell 1.5 s, noise seed 1: no mass, position, move or seed
   of the held-out grid. Fine positioning on the volume-scaled loop with the universal
   random-search two-valve gains, from the first settings (`FIRST_FINE_SETTINGS`) to the
   micro-steps and then `FINE_DEFAULTS` (pushes that track small moves, the move's approach
   limit, the brake's lag, then the encoder's lead instead, then the brake margin, then the
   slip offset, then the kinematic speed with a lower brake offset, then the approach stop,
   then the ending reference, then the counts' speed with the record speed and a brake lag,
   then the first record, then one count near the target, then the breakaway cap on short
   moves, then the hand-over offset, then the peak record, then the near ramp, then the record
   speed raised, then the near ramp from 40 um on set-points, then the peak record below 3.5 mm,
   then the light slip decel), and each setting changed alone (S-curves; the last changes also
   on steps).
2. A wider development grid (4 masses, 7 positions, moves +-1.5 to 120 mm, seed 1, still
   disjoint from the held-out grid) for the tracking's band, the approach limit, the brake lag,
   the encoder's lead, the brake margin, the slip offset, the kinematic speed, the approach
   stop, the ending reference, the counts' speed, the first record, the near band, the
   breakaway cap, the hand-over offset, the peak record, the near ramp and the record speed;
   the last fourteen choices also over noise seeds 1-6 (counts summed; the approach stop and
   the ending reference were chosen on the grids of corners.py too, the counts' speed, the
   first record and the near band on those and on smallest.py's, the breakaway cap on
   smallest.py's and light_end.py's, the hand-over offset on light_end.py's and corners.py's,
   the peak record on those and the short-slip set, the near ramp on those and the ratchet set,
   the record speed on those and the record set: count_speed.py, first_record.py, near_band.py,
   amplitude_cap.py, handover_offset.py, peak_record.py, near_ramp.py, record_speed.py).
3. Held-out grid (the measurement, after each choice): `servopneu evaluate`'s grid (540
   S-curves and 540 steps, 2-8 kg, the usable stroke, 1-150 mm, dwell 1.5 s, seed 0),
   FINE_DEFAULTS on the volume-scaled loop (the tuned and the thesis's two-valve gains) and on
   the unscaled one, and the earlier settings (no light slip decel, peak record below 2 mm, no
   set-point ramp, record from 20 mm/s, no near ramp, no peak record, no hand-over offset, no
   breakaway cap, two-count detection, no first record, no counts' speed, no ending reference,
   no approach stop, no kinematic speed, no slip offset, no brake margin, brake lag 1.5 and 2
   ms, neither, no approach limit, the micro-steps before tracking); `gains.json` is the first
   row's gains file. Then FINE_DEFAULTS and the seventeen defaults before (no light slip decel;
   peak record below 2 mm; no set-point ramp; record from 20 mm/s; no near ramp; no peak
   record; no hand-over offset; no breakaway cap; two-count detection; no first record; no
   counts' speed; no ending reference; no approach stop; no kinematic speed; no slip offset; no
   brake margin; brake lag 1.5 ms) on noise seeds 1 and 2 of the same grid: how much the counts
   of rare events move with the noise alone.
"""

import json
import math
import pathlib
import sys

import numpy as np

from servopneu_jax.cli.main import HELD_OUT_GRID
from servopneu_jax.control.extended_gains import extend_two_valve
from servopneu_jax.control.fine_positioning import ENCODER_COUNT, FIRST_FINE_SETTINGS
from servopneu_jax.control.presets import gains_from_dict, gains_to_dict, preset_gains
from servopneu_jax.io.atomic import atomic_write_text
from servopneu_jax.io.gains_json import write_gains_json
from servopneu_jax.io.json_file import write_json
from servopneu_jax.sweep import run_sweep
from servopneu_jax.tune.held_out import distribution_summary, grid_of

HERE = pathlib.Path(__file__).resolve().parent
DWELL = 1.5
DEVELOPMENT_GRID = ("2.25,4.25,7.25", "-0.175,-0.06,0.06,0.175",
                    "0.002,0.005,0.02,0.06,0.12,-0.002,-0.005,-0.02,-0.06,-0.12")
DEVELOPMENT_SEED = 1
TUNED = extend_two_valve("fine", preset_gains("two-valve", "tuned"))


def with_settings(gains, **settings):
    """`gains` with some fine-positioning settings replaced."""
    return gains_from_dict("fine", {**gains_to_dict(gains), **settings})


def parse_settings(pairs, program):
    """{name: value} from 'name=value' strings (`program` names the script in the message)."""
    settings = {}
    for pair in pairs:
        name, separator, value = pair.partition("=")
        try:
            settings[name] = float(value)
        except ValueError:
            separator = ""
        if not separator:
            sys.exit(f"{program}: --set takes name=number, got {pair!r}")
    return settings


#: the defaults before the light slip decel: the slip offset's gate closed on a reference that
#: ends its move, every stop predicted at `decel` (light_slip_decel.py); every older row below,
#: and every older script's, builds on it
PEAK_BELOW = {"ending_after_move": 0.0, "slip_decel": 0.0, "slip_decel_from": 0.0,
              "slip_decel_curves": 0.0}
#: the defaults before the peak record below 3.5 mm: the peak record below 2 mm
#: (peak_below.py)
SET_POINT_RAMP = {"peak_below": 2e-3, **PEAK_BELOW}
#: the defaults before the near ramp from 40 um on set-points: the near ramp within `near_band`
#: on every move (ramp_band_steps.py)
REVERSAL_WAIT = {"ramp_band": 0.0, "ramp_band_steps": 0.0, **SET_POINT_RAMP}
#: the defaults before the reversal wait: a reversal waits for the force without limit (the
#: defaults since change no count of any sweep the studies ran them on: reversal_wait.py)
RECORD_SPEED = {"reversal_wait": 0.0, **REVERSAL_WAIT}
#: the defaults before the record speed: a slip's acceleration recorded from brakes faster than
#: 20 mm/s (the twentieth held-out measurement); every older row below, and every older
#: script's, builds on it. (A row that sets a key a newer constant also pins, as
#: ENDING_REFERENCE sets `record_speed`, lists the chained constant first and its own value
#: after it: the later key wins.)
NEAR_RAMP = {"record_speed": 2e-2, **RECORD_SPEED}
#: the defaults before the near ramp: pushes near the target ramp at `ramp` all the way (the
#: nineteenth)
PEAK_RECORD = {"near_ceiling": 0.0, "near_ramp": 0.0, **NEAR_RAMP}
#: the defaults before the peak record: a slip's acceleration recorded from `record_speed`, the
#: last slip's kept, on every move (the eighteenth)
HANDOVER_OFFSET = {"peak_record_speed": 0.0, **PEAK_RECORD}
#: the defaults before the hand-over offset: the move controller meets the hand-over from
#: tracking pushes as an error step (the seventeenth)
BREAKAWAY_CAP = {"handover_decay": 0.0, **HANDOVER_OFFSET}
#: the defaults before the breakaway cap: B the force target at every slip (the sixteenth)
NEAR_BAND = {"breakaway_cap": 0.0, **BREAKAWAY_CAP}
#: the defaults before the near band: two-count detection for every push (the fifteenth)
FIRST_RECORD = {"near_band": 0.0, **NEAR_BAND}
#: the defaults before the counts' speed: the kinematic speed for every push, the slip's
#: acceleration recorded from brakes faster than 10 mm/s, no brake lag (the thirteenth
#: held-out measurement)
ENDING_REFERENCE = {**FIRST_RECORD, "slip_speed": 0.0, "record_speed": 1e-2,
                    "first_record_speed": 1e-2, "brake_lag": 0.0}
#: the label of ENDING_REFERENCE in the scripts run before the counts' speed (corners.py,
#: ending.py, light_end.py, smallest.py: their rows are on top of it)
ENDING_REFERENCE_LABEL = "FINE_DEFAULTS before the counts' speed"
#: the defaults before the first record: a slip's acceleration recorded only from brakes faster
#: than `record_speed` (20 mm/s), the first slip's too (the fourteenth held-out measurement)
COUNT_SPEED = {"first_record_speed": 2e-2, **FIRST_RECORD}
#: the defaults before the ending reference: the approach stop acts on a standing reference only
#: (the twelfth)
APPROACH_STOP = {"ending_speed": 0.0, **ENDING_REFERENCE}
#: the defaults before the approach stop: a move creeping onto a standing reference is left to
#: the two-valve controller until the piston rests or `settle_time` passes (the eleventh)
KINEMATIC_SPEED = {"approach_stop": 0.0, **APPROACH_STOP}
#: the defaults before the kinematic speed: every push braked on the measured speed, micro-steps
#: within 0.1 mm (the tenth held-out measurement)
SLIP_OFFSET = {"kinematic_speed": 0.0, "brake_offset": 1e-4, **KINEMATIC_SPEED}
#: the defaults before the slip offset: the brake margin, every push predicting its stop with
#: `brake_offset` (the ninth held-out measurement)
BRAKE_MARGIN = {"slip_offset": 0.0, **SLIP_OFFSET}
#: the defaults before the brake margin: the stopping prediction on the encoder's lead (the
#: eighth)
ENCODER_LEAD = {"brake_margin": 0.0, **BRAKE_MARGIN}
#: the defaults before the encoder lead: the brake allowed for the loop's delay, not for the
#: Kalman velocity's lag (the sixth and seventh)
BRAKE_LAG = {**ENCODER_LEAD, "brake_lag": 1.5e-3, "encoder_lead": 0.0}
#: the defaults before the brake lag: the brake on the Kalman velocity alone (the fourth)
NO_BRAKE_LAG = {"brake_lag": 0.0, "encoder_lead": 0.0, **ENCODER_LEAD}
#: the micro-steps before the pushes tracked small moves (the second held-out measurement)
MICRO_STEPS = {"track_band": 0.0, "approach_decel": 0.0, **NO_BRAKE_LAG}
#: with the tracking, before the move's error was limited on approach (the third)
NO_APPROACH_LIMIT = {"approach_decel": 0.0, **NO_BRAKE_LAG}
#: label: settings on top of FINE_DEFAULTS (the two-valve part: the tuned gains)
DEVELOPMENT_ROWS = {
    "first settings (FIRST_FINE_SETTINGS)": FIRST_FINE_SETTINGS,
    "first + scaled force loops": {**FIRST_FINE_SETTINGS, "force_scaling": 1.0},
    "... + 0.1 mm brake offset": {**FIRST_FINE_SETTINGS, "force_scaling": 1.0,
                                  "brake_offset": 1e-4},
    "... + two-count detection": {**FIRST_FINE_SETTINGS, "force_scaling": 1.0,
                                  "brake_offset": 1e-4, "detect": 1.99 * ENCODER_COUNT},
    "... + preload 0.8": {**FIRST_FINE_SETTINGS, "force_scaling": 1.0, "brake_offset": 1e-4,
                          "detect": 1.99 * ENCODER_COUNT, "preload": 0.8},
    "... + decel 2 m/s^2": {**MICRO_STEPS, "brake_gain": 0.15, "resettle": 2.0},
    "... + brake gain 0.25 V/N": {**MICRO_STEPS, "resettle": 2.0},
    "... + onward pushes without waiting (resettle 30 N) = micro-steps": MICRO_STEPS,
    "micro-steps, resettle 10 N": {**MICRO_STEPS, "resettle": 10.0},
    "micro-steps, brake gain 0.2 V/N": {**MICRO_STEPS, "brake_gain": 0.2},
    "micro-steps, brake gain 0.3 V/N": {**MICRO_STEPS, "brake_gain": 0.3},
    "micro-steps, unscaled force loops": {**MICRO_STEPS, "force_scaling": 0.0},
    "micro-steps, no preload": {**MICRO_STEPS, "preload": 0.0},
    "micro-steps, preload 0.7": {**MICRO_STEPS, "preload": 0.7},
    "micro-steps, preload 0.9": {**MICRO_STEPS, "preload": 0.9},
    "micro-steps, one-count detection": {**MICRO_STEPS, "detect": 0.99 * ENCODER_COUNT},
    "micro-steps, brake offset 20 um": {**MICRO_STEPS, "brake_offset": 2e-5},
    "micro-steps, brake offset 50 um": {**MICRO_STEPS, "brake_offset": 5e-5},
    "micro-steps, brake offset 0.2 mm": {**MICRO_STEPS, "brake_offset": 2e-4},
    "micro-steps, decel 3 m/s^2": {**MICRO_STEPS, "decel": 3.0},
    "... + pushes track moves within 10 mm (track_band)": NO_APPROACH_LIMIT,
    "tracking, track band 7 mm": {**NO_APPROACH_LIMIT, "track_band": 7e-3},
    "tracking, track band 15 mm": {**NO_APPROACH_LIMIT, "track_band": 1.5e-2},
    "... + approach limit 5 m/s^2": NO_BRAKE_LAG,
    "... + brake lag 1.5 ms (the defaults before the encoder lead)": BRAKE_LAG,
    "brake lag 2 ms": {**BRAKE_LAG, "brake_lag": 2e-3},
    "brake lag 3 ms": {**BRAKE_LAG, "brake_lag": 3e-3},
    "approach limit + encoder lead 1, no brake lag (the defaults before the brake margin)":
        ENCODER_LEAD,
    "... + brake margin 10 um (the defaults before the slip offset)": BRAKE_MARGIN,
    "... + slip offset 30 um after a move (the defaults before the kinematic speed)":
        SLIP_OFFSET,
    "... + kinematic speed 1, brake offset 65 um (the defaults before the approach stop)":
        KINEMATIC_SPEED,
    "... + approach stop 0.1 mm (the defaults before the ending reference)": APPROACH_STOP,
    "... + approach stop on a reference ending below 10 mm/s (the defaults before the counts' "
    "speed)": ENDING_REFERENCE,
    "... + counts' speed 1 mm/s, record speed 20 mm/s, brake lag 0.75 ms (the defaults before "
    "the first record)": COUNT_SPEED,
    "... + first record from 10 mm/s (the defaults before the near band)": FIRST_RECORD,
    "... + one count within 30 um at B (the defaults before the breakaway cap)": NEAR_BAND,
    "... + breakaway cap 1.4 below 2 mm (the defaults before the hand-over offset)":
        BREAKAWAY_CAP,
    "... + hand-over offset decaying in 50 ms (the defaults before the peak record)":
        HANDOVER_OFFSET,
    "... + peak record from 10 mm/s below 2 mm (the defaults before the near ramp)":
        PEAK_RECORD,
    "... + near the target 1.05 F_s, then 50 N/s (the defaults before the record speed)":
        NEAR_RAMP,
    "... + record from 25 mm/s, reversal wait 0.3 s (the defaults before the set-point ramp)":
        REVERSAL_WAIT,
    "... + near ramp from 40 um on set-points (the defaults before the peak record below "
    "3.5 mm)": SET_POINT_RAMP,
    "... + peak record below 3.5 mm (the defaults before the light slip decel)": PEAK_BELOW,
    "... + light slip decel 4 m/s^2 on S-curves, the slip offset through the ending = "
    "FINE_DEFAULTS": {},
}
#: the same on the development grid's steps
DEVELOPMENT_STEP_ROWS = {"brake gain 0.15 V/N, resettle 2 N": {**MICRO_STEPS, "brake_gain": 0.15,
                                                                "resettle": 2.0},
                         "brake gain 0.25 V/N, resettle 2 N": {**MICRO_STEPS, "resettle": 2.0},
                         "micro-steps": MICRO_STEPS,
                         "micro-steps + tracking (no approach limit)": NO_APPROACH_LIMIT,
                         "+ approach limit 5 m/s^2": NO_BRAKE_LAG,
                         "approach limit 3 m/s^2": {"approach_decel": 3.0, **NO_BRAKE_LAG},
                         "approach limit 10 m/s^2": {"approach_decel": 10.0, **NO_BRAKE_LAG},
                         "+ brake lag 1.5 ms (the defaults before the encoder lead)":
                             BRAKE_LAG,
                         "brake lag 2 ms": {**BRAKE_LAG, "brake_lag": 2e-3},
                         "brake lag 3 ms": {**BRAKE_LAG, "brake_lag": 3e-3},
                         "encoder lead 1, no brake lag (the defaults before the brake margin)":
                             ENCODER_LEAD,
                         "+ brake margin 10 um (the defaults before the slip offset)":
                             BRAKE_MARGIN,
                         "+ slip offset 30 um after a move (the defaults before the kinematic "
                         "speed)": SLIP_OFFSET,
                         "+ kinematic speed 1, brake offset 65 um (the defaults before the "
                         "approach stop)": KINEMATIC_SPEED,
                         "+ approach stop 0.1 mm (the defaults before the ending "
                         "reference)": APPROACH_STOP,
                         "+ approach stop on a reference ending below 10 mm/s (the "
                         "defaults before the counts' speed)": ENDING_REFERENCE,
                         "+ counts' speed 1 mm/s, record speed 20 mm/s, brake lag 0.75 ms "
                         "(the defaults before the first record)": COUNT_SPEED,
                         "+ first record from 10 mm/s (the defaults before the near band)":
                             FIRST_RECORD,
                         "+ one count within 30 um at B (the defaults before the breakaway "
                         "cap)": NEAR_BAND,
                         "+ breakaway cap 1.4 below 2 mm (the defaults before the hand-over "
                         "offset)": BREAKAWAY_CAP,
                         "+ hand-over offset decaying in 50 ms (the defaults before the "
                         "peak record)": HANDOVER_OFFSET,
                         "+ peak record from 10 mm/s below 2 mm (the defaults before the "
                         "near ramp)": PEAK_RECORD,
                         "+ near the target 1.05 F_s, then 50 N/s (the defaults before the "
                         "record speed)": NEAR_RAMP,
                         "+ record from 25 mm/s, reversal wait 0.3 s (the defaults before "
                         "the set-point ramp)": REVERSAL_WAIT,
                         "+ near ramp from 40 um on set-points (the defaults before the peak "
                         "record below 3.5 mm)": SET_POINT_RAMP,
                         "+ peak record below 3.5 mm (the defaults before the light slip "
                         "decel)": PEAK_BELOW,
                         "+ light slip decel 4 m/s^2 on S-curves, the slip offset through the "
                         "ending = FINE_DEFAULTS": {}}
#: a second, wider development grid (added with `track_band`, whose hand-over to the move sits
#: at the move's size: the first grid has no move between 5 and 20 mm), still sharing no mass,
#: position, move or seed with the held-out grid
WIDE_DEVELOPMENT_GRID = ("2.25,4.25,5.75,7.25", "-0.175,-0.11,-0.06,0.02,0.06,0.11,0.175",
                         "0.0015,0.004,0.008,0.015,0.04,0.12,"
                         "-0.0015,-0.004,-0.008,-0.015,-0.04,-0.12")
#: the slip offset (`slip_offset`, after a move of the two-valve controller), and the brake
#: offset lowered for every push instead
SLIP_OFFSET_ROWS = {
    **{f"brake offset {1e6 * offset:g} um, every push": {**BRAKE_MARGIN, "brake_offset": offset}
       for offset in (7e-5, 5e-5)},
    **{f"slip offset {1e6 * offset:g} um after a move": {**SLIP_OFFSET, "slip_offset": offset}
       for offset in (2e-5, 4e-5, 5e-5)},
    "slip offset 30 um after a move (the defaults before the kinematic speed)": SLIP_OFFSET,
}
#: the kinematic speed (the last slip's sqrt(2 a s)) and the brake offset lowered with it
KINEMATIC_ROWS = {
    "kinematic speed 1, brake offset 0.1 mm": {**KINEMATIC_SPEED, "brake_offset": 1e-4},
    **{f"kinematic speed 1, brake offset {1e6 * offset:g} um": {**KINEMATIC_SPEED,
                                                                "brake_offset": offset}
       for offset in (7e-5, 6e-5, 5e-5)},
    "kinematic speed 1, brake offset 65 um (the defaults before the approach stop)":
        KINEMATIC_SPEED,
}
#: the approach stop: a move creeping onto a standing reference braked where a brake at `decel`
#: stops it short of the target by at most this offset (corners.py has the grids that chose it)
APPROACH_STOP_ROWS = {
    **{f"approach stop {1e6 * offset:g} um": {**APPROACH_STOP, "approach_stop": offset}
       for offset in (2e-5, 4e-5, 6.5e-5)},
    "approach stop 0.2 mm": {**APPROACH_STOP, "approach_stop": 2e-4},
    "approach stop 0.1 mm (the defaults before the ending reference)": APPROACH_STOP,
}
#: the ending reference: the approach stop also acts while the reference moves slower than this
#: speed (the end of a move)
ENDING_ROWS = {
    "approach stop on a reference ending below 5 mm/s": {**ENDING_REFERENCE,
                                                         "ending_speed": 5e-3},
    "approach stop on a reference ending below 20 mm/s": {**ENDING_REFERENCE,
                                                          "ending_speed": 2e-2},
    "approach stop on a reference ending below 10 mm/s (the defaults before the counts' speed)":
        ENDING_REFERENCE,
}
#: the counts' speed: the kinematic speed only while the encoder counts at `slip_speed` or
#: faster, the slip's acceleration recorded from brakes faster than `record_speed`, and the
#: brake lag they allow (smallest.py has the grids that chose them)
COUNT_SPEED_ROWS = {
    "counts' speed 1 mm/s alone (record speed 10 mm/s, no brake lag)": {
        **ENDING_REFERENCE, "slip_speed": 1e-3},
    "counts' speed 1 mm/s, brake lag 0.75 ms, record speed 10 mm/s": {
        **FIRST_RECORD, "record_speed": 1e-2, "first_record_speed": 1e-2},
    "counts' speed 1 mm/s, record speed 20 mm/s, brake lag 1.5 ms": {**COUNT_SPEED,
                                                                      "brake_lag": 1.5e-3},
    "counts' speed 1 mm/s, record speed 20 mm/s, brake lag 0.75 ms (the defaults before the "
    "first record)": COUNT_SPEED,
}
#: the first record: while no slip's acceleration is recorded, one is recorded from a brake
#: faster than `first_record_speed` (first_record.py has the other grids that chose it)
FIRST_RECORD_ROWS = {
    "first record from 5 mm/s": {"first_record_speed": 5e-3, **FIRST_RECORD},
    "first record from 15 mm/s": {"first_record_speed": 1.5e-2, **FIRST_RECORD},
    "first record from 10 mm/s (the defaults before the near band)": FIRST_RECORD,
}
#: the near band: a push that starts within `near_band` of the target detects at one count once
#: its force has reached the last breakaway force (near_band.py has the other grids that chose
#: it)
NEAR_BAND_ROWS = {
    "one count within 20 um at B": {"near_band": 2e-5, **NEAR_BAND},
    "one count within 40 um at B": {"near_band": 4e-5, **NEAR_BAND},
    "one count within 30 um at B (the defaults before the breakaway cap)": NEAR_BAND,
}
#: the breakaway cap: B rises above max(B, 1.4 |F - F_0|) no further, on moves shorter than
#: `cap_below` (amplitude_cap.py has the other grids that chose it, and its held-out checks)
BREAKAWAY_CAP_ROWS = {
    "breakaway cap 1.4 on every move": {"cap_below": 0.0, **BREAKAWAY_CAP},
    "breakaway cap 1.25 below 2 mm": {"breakaway_cap": 1.25, **BREAKAWAY_CAP},
    "breakaway cap 1.4 below 2 mm (the defaults before the hand-over offset)": BREAKAWAY_CAP,
}
#: the hand-over offset: after tracking pushes hand a moving reference over, the move
#: controller follows it less the hand-over error decaying in `handover_decay`
#: (handover_offset.py has the other grids that chose it, and its held-out check)
HANDOVER_ROWS = {
    **{f"hand-over offset decaying in {1e3 * tau:g} ms": {"handover_decay": tau,
                                                          **HANDOVER_OFFSET}
       for tau in (0.1, 0.2)},
    "hand-over offset decaying in 50 ms (the defaults before the peak record)": HANDOVER_OFFSET,
}
#: the peak record: on moves shorter than `peak_below` a slip's acceleration is recorded from
#: `peak_record_speed` and the fastest kept (peak_record.py has the other grids and the
#: short-slip set that chose it, and its held-out check)
PEAK_RECORD_ROWS = {
    "peak record from 10 mm/s below 5 mm": {**PEAK_RECORD, "peak_below": 5e-3},
    "peak record from 10 mm/s below 2 mm (the defaults before the near ramp)": PEAK_RECORD,
}
#: the near ramp: a push that starts within `near_band` ramps at `ramp` up to `near_ceiling`
#: times the last slip's measured force and at `near_ramp` beyond (near_ramp.py has the other
#: grids, the short-slip and ratchet sets that chose it, and its held-out check)
NEAR_RAMP_ROWS = {"near the target 1.05 F_s, then 50 N/s (the defaults before the record speed)":
                  NEAR_RAMP}
#: the record speed raised: a slip's acceleration recorded from brakes faster than 25 mm/s
#: (record_speed.py has the record set and the other grids that chose it, and its held-out check)
RECORD_SPEED_ROWS = {"record from 25 mm/s, reversal wait 0.3 s (the defaults before the set-point "
                     "ramp)": REVERSAL_WAIT}
#: the near ramp from 40 um on set-point references (ramp_band_steps.py has the nine sets and the
#: tail set that chose it, and its held-out check)
SET_POINT_RAMP_ROWS = {"near ramp from 40 um on set-points (the defaults before the peak record "
                       "below 3.5 mm)": SET_POINT_RAMP}
#: the peak record below 3.5 mm (peak_below.py has the nine sets that chose it and its held-out
#: check; tail_rate_3mm.py the three-mm tail set that showed it)
PEAK_BELOW_ROWS = {"peak record below 3.5 mm (the defaults before the light slip decel)":
                   PEAK_BELOW}
#: the slip offset through a move's ending, its stop at 4 m/s^2 after a slip on record of 5
#: m/s^2 or faster on S-curves (light_slip_decel.py has the nine sets and the long-move tail
#: set that chose it, and its held-out check; tail_rate_long.py the tail set that showed it)
SLIP_DECEL_ROWS = {"light slip decel 4 m/s^2 on S-curves, the slip offset through the ending = "
                   "FINE_DEFAULTS": {}}
WIDE_DEVELOPMENT_ROWS = {
    "micro-steps": MICRO_STEPS,
    "tracking, track band 10 mm (no approach limit)": NO_APPROACH_LIMIT,
    "tracking, track band 7 mm": {**NO_APPROACH_LIMIT, "track_band": 7e-3},
    "tracking, track band 15 mm": {**NO_APPROACH_LIMIT, "track_band": 1.5e-2},
    "tracking, track band 20 mm": {**NO_APPROACH_LIMIT, "track_band": 2e-2},
    "tracking, brake gain 0.3 V/N": {**NO_APPROACH_LIMIT, "brake_gain": 0.3},
    "tracking, brake offset 0.12 mm": {**NO_APPROACH_LIMIT, "brake_offset": 1.2e-4},
    "tracking + approach limit 5 m/s^2": NO_BRAKE_LAG,
    "approach limit 3 m/s^2": {"approach_decel": 3.0, **NO_BRAKE_LAG},
    "approach limit 10 m/s^2": {"approach_decel": 10.0, **NO_BRAKE_LAG},
    "+ brake lag 1.5 ms (the defaults before the encoder lead)": BRAKE_LAG,
    "brake lag 1 ms": {**BRAKE_LAG, "brake_lag": 1e-3},
    "brake lag 2 ms": {**BRAKE_LAG, "brake_lag": 2e-3},
    "brake lag 3 ms": {**BRAKE_LAG, "brake_lag": 3e-3},
    "brake lag 4 ms": {**BRAKE_LAG, "brake_lag": 4e-3},
    "brake lag 7 ms": {**BRAKE_LAG, "brake_lag": 7e-3},
    "encoder lead 1, no brake lag (the defaults before the brake margin)": ENCODER_LEAD,
    "encoder lead 0.5": {**ENCODER_LEAD, "encoder_lead": 0.5},
    "encoder lead 0.75": {**ENCODER_LEAD, "encoder_lead": 0.75},
    "encoder lead 1.5": {**ENCODER_LEAD, "encoder_lead": 1.5},
    "encoder lead 2": {**ENCODER_LEAD, "encoder_lead": 2.0},
    "encoder lead 1, brake lag 0.5 ms": {**ENCODER_LEAD, "brake_lag": 5e-4},
    "encoder lead 1, brake lag 1 ms": {**ENCODER_LEAD, "brake_lag": 1e-3},
    "encoder lead 1, brake lag 1.5 ms": {**ENCODER_LEAD, "brake_lag": 1.5e-3},
    "encoder lead 0.5, brake lag 1 ms": {**ENCODER_LEAD, "encoder_lead": 0.5, "brake_lag": 1e-3},
    "encoder lead 1, decel 1.5 m/s^2": {**ENCODER_LEAD, "decel": 1.5},
    "encoder lead 1, decel 2.5 m/s^2": {**ENCODER_LEAD, "decel": 2.5},
    "encoder lead 1, decel 3 m/s^2": {**ENCODER_LEAD, "decel": 3.0},
    "encoder lead 1, brake gain 0.2 V/N": {**ENCODER_LEAD, "brake_gain": 0.2},
    "encoder lead 1, brake gain 0.3 V/N": {**ENCODER_LEAD, "brake_gain": 0.3},
    "encoder lead 1, brake offset 80 um": {**ENCODER_LEAD, "brake_offset": 8e-5},
    "encoder lead 1, brake offset 0.12 mm": {**ENCODER_LEAD, "brake_offset": 1.2e-4},
    "encoder lead 1, preload 0.85": {**ENCODER_LEAD, "preload": 0.85},
    **{f"brake margin {1e6 * margin:g} um": {**BRAKE_MARGIN, "brake_margin": margin}
       for margin in (5e-6, 7.5e-6, 1.25e-5, 1.5e-5)},
    "brake margin 10 um (the defaults before the slip offset)": BRAKE_MARGIN,
    **SLIP_OFFSET_ROWS,
    **KINEMATIC_ROWS,
    **APPROACH_STOP_ROWS,
    **ENDING_ROWS,
    **COUNT_SPEED_ROWS,
    **FIRST_RECORD_ROWS,
    **NEAR_BAND_ROWS,
    **BREAKAWAY_CAP_ROWS,
    **HANDOVER_ROWS,
    **PEAK_RECORD_ROWS,
    **NEAR_RAMP_ROWS,
    **RECORD_SPEED_ROWS,
    **SET_POINT_RAMP_ROWS,
    **PEAK_BELOW_ROWS,
    **SLIP_DECEL_ROWS,
}
#: the last choice over several noise seeds of the wider grid: its rare events (a move beyond
#: 20 um, hunting) are a few per thousand, too few for one seed to rank settings
SEED_ROWS = {"brake lag 1.5 ms (the defaults before the encoder lead)": BRAKE_LAG,
             "encoder lead 1, no brake lag (the defaults before the brake margin)": ENCODER_LEAD,
             "encoder lead 1, decel 2.5 m/s^2": {**ENCODER_LEAD, "decel": 2.5},
             "brake margin 7.5 um": {**BRAKE_MARGIN, "brake_margin": 7.5e-6},
             "brake margin 10 um (the defaults before the slip offset)": BRAKE_MARGIN,
             "brake margin 12.5 um": {**BRAKE_MARGIN, "brake_margin": 1.25e-5},
             **SLIP_OFFSET_ROWS, **KINEMATIC_ROWS, **APPROACH_STOP_ROWS, **ENDING_ROWS,
             **COUNT_SPEED_ROWS, **FIRST_RECORD_ROWS, **NEAR_BAND_ROWS, **BREAKAWAY_CAP_ROWS,
             **HANDOVER_ROWS, **PEAK_RECORD_ROWS, **NEAR_RAMP_ROWS, **RECORD_SPEED_ROWS,
             **SET_POINT_RAMP_ROWS, **PEAK_BELOW_ROWS, **SLIP_DECEL_ROWS}
DEVELOPMENT_SEEDS = (1, 2, 3, 4, 5, 6)
HELD_OUT_ROWS = {  # label: (gains, volume_scaling)
    "FINE_DEFAULTS on the volume-scaled loop, random-search tuned gains": (TUNED, True),
    "peak record below 3.5 mm, no light slip decel (the defaults before the light slip decel), "
    "volume-scaled loop, tuned gains": (with_settings(TUNED, **PEAK_BELOW), True),
    "set-point ramp, peak record below 2 mm (the defaults before the peak record below 3.5 mm), "
    "volume-scaled loop, tuned gains": (with_settings(TUNED, **SET_POINT_RAMP), True),
    "record speed, reversal wait, no set-point ramp (the defaults before the set-point ramp), "
    "volume-scaled loop, tuned gains": (with_settings(TUNED, **REVERSAL_WAIT), True),
    "near ramp, record from 20 mm/s (the defaults before the record speed), volume-scaled loop, "
    "tuned gains": (with_settings(TUNED, **NEAR_RAMP), True),
    "peak record, no near ramp (the defaults before the near ramp), volume-scaled loop, tuned "
    "gains": (with_settings(TUNED, **PEAK_RECORD), True),
    "hand-over offset, no peak record (the defaults before the peak record), volume-scaled "
    "loop, tuned gains": (with_settings(TUNED, **HANDOVER_OFFSET), True),
    "breakaway cap, no hand-over offset (the defaults before the hand-over offset), "
    "volume-scaled loop, tuned gains": (with_settings(TUNED, **BREAKAWAY_CAP), True),
    "one count near the target, no breakaway cap (the defaults before the cap), volume-scaled "
    "loop, tuned gains": (with_settings(TUNED, **NEAR_BAND), True),
    "first record, two-count detection (the defaults before the near band), volume-scaled "
    "loop, tuned gains": (with_settings(TUNED, **FIRST_RECORD), True),
    "counts' speed, no first record (the defaults before the first record), volume-scaled loop, "
    "tuned gains": (with_settings(TUNED, **COUNT_SPEED), True),
    "ending reference, no counts' speed (the defaults before the counts' speed), volume-scaled "
    "loop, tuned gains": (with_settings(TUNED, **ENDING_REFERENCE), True),
    "approach stop on a standing reference only (the defaults before the ending reference), "
    "volume-scaled loop, tuned gains": (with_settings(TUNED, **APPROACH_STOP), True),
    "kinematic speed, no approach stop (the defaults before the approach stop), volume-scaled "
    "loop, tuned gains": (with_settings(TUNED, **KINEMATIC_SPEED), True),
    "slip offset, no kinematic speed (the defaults before the kinematic speed), volume-scaled "
    "loop, tuned gains": (with_settings(TUNED, **SLIP_OFFSET), True),
    "brake margin, no slip offset (the defaults before the slip offset), volume-scaled loop, "
    "tuned gains": (with_settings(TUNED, **BRAKE_MARGIN), True),
    "encoder lead, no brake margin (the defaults before the brake margin), volume-scaled loop, "
    "tuned gains": (with_settings(TUNED, **ENCODER_LEAD), True),
    "brake lag 1.5 ms (the defaults before the encoder lead), volume-scaled loop, tuned gains": (
        with_settings(TUNED, **BRAKE_LAG), True),
    "brake lag 2 ms, volume-scaled loop, tuned gains": (
        with_settings(TUNED, **{**BRAKE_LAG, "brake_lag": 2e-3}), True),
    "encoder lead without the approach limit, volume-scaled loop, tuned gains": (
        with_settings(TUNED, approach_decel=0.0, **ENCODER_LEAD), True),
    "neither brake lag nor encoder lead, volume-scaled loop, tuned gains": (
        with_settings(TUNED, **NO_BRAKE_LAG), True),
    "tracking, no approach limit, neither lag nor lead, on the volume-scaled loop, "
    "random-search tuned gains": (with_settings(TUNED, **NO_APPROACH_LIMIT), True),
    "micro-steps (track band 0) on the volume-scaled loop, random-search tuned gains": (
        with_settings(TUNED, **MICRO_STEPS), True),
    "FINE_DEFAULTS on the volume-scaled loop, thesis universal gains": (preset_gains("fine"),
                                                                       True),
    "FINE_DEFAULTS on the unscaled loop, random-search tuned gains": (TUNED, False),
}
#: held out again on other noise seeds (a measurement of the counts' spread, not a choice)
HELD_OUT_SEED_ROWS = {
    "FINE_DEFAULTS": TUNED,
    "peak record below 3.5 mm, no light slip decel (the defaults before the light slip decel)":
        with_settings(TUNED, **PEAK_BELOW),
    "set-point ramp, peak record below 2 mm (the defaults before the peak record below 3.5 mm)":
        with_settings(TUNED, **SET_POINT_RAMP),
    "record speed, reversal wait, no set-point ramp (the defaults before the set-point ramp)":
        with_settings(TUNED, **REVERSAL_WAIT),
    "near ramp, record from 20 mm/s (the defaults before the record speed)": with_settings(
        TUNED, **NEAR_RAMP),
    "peak record, no near ramp (the defaults before the near ramp)": with_settings(
        TUNED, **PEAK_RECORD),
    "hand-over offset, no peak record (the defaults before the peak record)": with_settings(
        TUNED, **HANDOVER_OFFSET),
    "breakaway cap, no hand-over offset (the defaults before the hand-over offset)":
        with_settings(TUNED, **BREAKAWAY_CAP),
    "one count near the target, no breakaway cap (the defaults before the cap)": with_settings(
        TUNED, **NEAR_BAND),
    "first record, two-count detection (the defaults before the near band)": with_settings(
        TUNED, **FIRST_RECORD),
    "counts' speed, no first record (the defaults before the first record)": with_settings(
        TUNED, **COUNT_SPEED),
    "ending reference, no counts' speed (the defaults before the counts' speed)": with_settings(
        TUNED, **ENDING_REFERENCE),
    "approach stop on a standing reference only (the defaults before the ending reference)":
        with_settings(TUNED, **APPROACH_STOP),
    "kinematic speed, no approach stop (the defaults before the approach stop)": with_settings(
        TUNED, **KINEMATIC_SPEED),
    "slip offset, no kinematic speed (the defaults before the kinematic speed)": with_settings(
        TUNED, **SLIP_OFFSET),
    "brake margin, no slip offset (the defaults before the slip offset)": with_settings(
        TUNED, **BRAKE_MARGIN),
    "encoder lead, no brake margin (the defaults before the brake margin)": with_settings(
        TUNED, **ENCODER_LEAD),
    "brake lag 1.5 ms (the defaults before the encoder lead)": with_settings(TUNED, **BRAKE_LAG)}
HELD_OUT_OTHER_SEEDS = (1, 2)
SEED_HEADER = ("| settings | shape | seeds | overshoot > 1 % | beyond 20 um | hunting | unstable "
               "| max e_ss mm | mean command TV V |\n" + "|---" * 9 + "|")
HEADER = ("| fine-positioning settings | shape | max e_ss mm | e_ss p50 / p90 / p99 mm | "
          "share <= 20 um | mean e_ss mm | overshoot > 1 % | by move (mm: count) | "
          "max overshoot % | unstable | hunting | mean command TV V | worst |\n"
          + "|---" * 13 + "|")


def sweep(gains, grid, seed, volume_scaling=True):
    """The fine-positioning `SweepResult` of one row: `gains` over `grid` on noise `seed`."""
    return run_sweep(grid, "fine", gains, seed=seed, progress=False,
                     volume_scaling=volume_scaling)


def evaluate(gains, grid, seed, volume_scaling=True):
    """Sweep summary plus e_ss percentiles, overshoot counts (all, and by the move's size [mm])
    and the count of scenarios beyond 20 um of one row."""
    return summarise(sweep(gains, grid, seed, volume_scaling), grid)


def summarise(result, grid):
    """`evaluate`'s summary of one sweep `result` over `grid`."""
    overshoot = result.columns["max_overshoot_pct"]
    move = np.abs(grid.amplitude)
    by_move = {f"{1e3 * a:g}": int(np.sum((overshoot > 1.0) & (move == a)))
               for a in np.unique(move)}
    return {**distribution_summary(result), "overshoot_over_1pct": int(np.sum(overshoot > 1.0)),
            "overshoot_over_1pct_by_move_mm": by_move,
            "beyond_20um": int(np.sum(result.columns["max_ess_m"] > 2e-5))}


#: a summary's timings, which differ from run to run
TIMINGS = ("compile_s", "run_s", "sim_seconds_per_second")


def same_outcome(summary, stored):
    """Whether a fresh `summary` equals a `stored` one (read from JSON) in every number but the
    timings, up to rounding: floats within 1e-9 relative (runs compiled apart can differ in the
    last digits, as evaluation.json's do from a rerun's by 1e-10; a move that went otherwise
    changes them by far more), counts exactly."""
    def close(a, b):
        if isinstance(a, dict) and isinstance(b, dict):
            return a.keys() == b.keys() and all(close(a[key], b[key]) for key in a)
        if isinstance(a, list) and isinstance(b, list):
            return len(a) == len(b) and all(map(close, a, b))
        if isinstance(a, float) or isinstance(b, float):
            return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-15)
        return a == b

    fresh = json.loads(json.dumps(summary))
    return close({key: value for key, value in fresh.items() if key not in TIMINGS},
                 {key: value for key, value in stored.items() if key not in TIMINGS})


def line(label, shape, s):
    p, w = s["ess_percentiles_m"], s["worst"]
    by_move = ", ".join(f"{a}: {n}" for a, n in s["overshoot_over_1pct_by_move_mm"].items())
    return (f"| {label} | {shape} | {1e3 * s['max_ess_m']:.3f} | {1e3 * p['50']:.3f} / "
            f"{1e3 * p['90']:.3f} / {1e3 * p['99']:.3f} | {100 * s['within_20um']:.1f} % | "
            f"{1e3 * s['mean_ess_m']:.4f} | {s['overshoot_over_1pct']} / {s['scenarios']} | "
            f"{by_move} | "
            f"{s['max_overshoot_pct']:.1f} | {s['unstable_count']} | {s['hunting_count']} | "
            f"{s['mean_command_tv_V']:.0f} | {w['mass_kg']:g} kg, {1e3 * w['x0_m']:+g} mm, "
            f"{1e3 * w['amplitude_m']:+g} mm |")


def seed_line(label, shape, seeds, summaries):
    """One row of counts summed over noise seeds."""
    count = lambda key: sum(s[key] for s in summaries)
    return (f"| {label} | {shape} | {', '.join(map(str, seeds))} | "
            f"{count('overshoot_over_1pct')} / {count('scenarios')} | "
            f"{count('beyond_20um')} | "
            f"{count('hunting_count')} | {count('unstable_count')} | "
            f"{1e3 * max(s['max_ess_m'] for s in summaries):.3f} | "
            f"{np.mean([s['mean_command_tv_V'] for s in summaries]):.0f} |")


def outliers(result):
    """Indices of the scenarios of `result` that overshoot by more than 1 %, end beyond 20 um
    or hunt."""
    c = result.columns
    return np.flatnonzero((c["max_overshoot_pct"] > 1.0) | (c["max_ess_m"] > 2e-5)
                          | (c["hunting_count"] > 0))


def outlier_rows(result, grid, seed, shape, name):
    """Table rows (| `name` | seed | shape | mass | start | move | overshoot | e_ss | hunting |)
    of the `outliers` of `result`."""
    c = result.columns
    return [f"| {name} | {seed} | {shape} | {grid.mass[i]:g} kg | {1e3 * grid.x0[i]:+g} mm | "
            f"{1e3 * grid.amplitude[i]:+g} mm | {c['max_overshoot_pct'][i]:.2f} % | "
            f"{1e6 * c['max_ess_m'][i]:.1f} um | {int(c['hunting_count'][i])} |"
            for i in outliers(result)]


def outlier_header(first_column="grid"):
    """The header lines of a table of `outlier_rows`, its first column named `first_column`."""
    return [f"| {first_column} | seed | shape | mass | start | move | max overshoot | max e_ss | "
            "hunting moves |", "|---" * 9 + "|"]


def seed_table_caption(title, grid_values, seeds):
    """The line above a `seed_table`: `title`, then the grid's values, the dwell, the noise
    seeds, the loop and the two-valve gains."""
    return (f"{title}: masses {grid_values[0]}, positions {grid_values[1]}, amplitudes "
            f"{grid_values[2]}, dwell {DWELL} s, noise seeds {', '.join(map(str, seeds))} "
            "(counts summed); volume-scaled loop, random-search tuned two-valve gains")


def seed_table(rows, grid_values, seeds, results, on_sweep=None, stored=None):
    """Rows of counts summed over `seeds`, both shapes; each seed's summary into `results`;
    `on_sweep(label, shape, seed, result, grid)`, when given, sees each sweep's result. A
    summary in `stored` ({"label / shape / seed N": summary}, an earlier study's of the same
    settings on the same grid) is taken from there, not run again."""
    table = [SEED_HEADER]
    for label, gains in rows.items():
        for shape in ("scurve", "step"):
            grid = grid_of(shape, DWELL, grid_values)
            summaries = []
            for seed in seeds:
                key = f"{label} / {shape} / seed {seed}"
                if stored is not None and key in stored:
                    summaries.append(stored[key])
                else:
                    result = sweep(gains, grid, seed)
                    if on_sweep is not None:
                        on_sweep(label, shape, seed, result, grid)
                    summaries.append(summarise(result, grid))
                results[key] = summaries[-1]
            table.append(seed_line(label, shape, seeds, summaries))
            print(table[-1], flush=True)
    return table


def choose(rows, results):
    """The label of `rows` the choice rule (README.md) takes from `results` ({grid: {"label /
    shape / seed N": summary}}): no move beyond 20 um, none hunting or unstable, then the
    fewest moves above 1 % overshoot summed over the grids and shapes (ties: the first row);
    None when no row qualifies."""
    def counts(label):
        summaries = [s for grid in results.values() for key, s in grid.items()
                     if key.startswith(f"{label} / ")]
        outside = sum(s["beyond_20um"] + s["hunting_count"] + s["unstable_count"]
                      for s in summaries)
        return outside, sum(s["overshoot_over_1pct"] for s in summaries)

    eligible = [label for label in rows if counts(label)[0] == 0]
    return min(eligible, key=lambda label: counts(label)[1]) if eligible else None


def seed_section(title, rows, grid_values, seeds, results, on_sweep=None, stored=None):
    """A `seed_table` under its `seed_table_caption(title, ...)`, with a blank line after
    each: the lines of one grid's section of a .md file."""
    table = seed_table(rows, grid_values, seeds, results, on_sweep, stored)
    return [seed_table_caption(title, grid_values, seeds), "", *table, ""]


def outlier_section(title, rows, grid_values, seeds, results, caption,
                    first_column="settings"):
    """A `seed_section`, then under `caption` the table of every sweep's `outlier_rows` (its
    first column named `first_column`, holding the row's label)."""
    listing = outlier_header(first_column)

    def list_outliers(label, shape, seed, result, grid):
        listing.extend(outlier_rows(result, grid, seed, shape, label))

    section = seed_section(title, rows, grid_values, seeds, results, list_outliers)
    return [*section, caption, "", *listing, ""]


def write_outputs(name, results, text):
    """A study's outputs: `results` as HERE / `name`.json, the lines `text` as `name`.md (each
    file written whole or not at all), and the lines printed."""
    write_json(HERE / f"{name}.json", results)
    atomic_write_text(HERE / f"{name}.md", "\n".join(text))
    print("\n".join(text))


def held_out_seed_sets(name, settings_rows, seed_sets):
    """The rows of `settings_rows` ({label: settings on top of FINE_DEFAULTS}) on the held-out
    grid over each of `seed_sets` ({title: seeds}), their outliers listed: HERE / `name`.md
    and .json."""
    rows = {label: with_settings(TUNED, **settings) for label, settings in settings_rows.items()}
    results, text = {}, []
    for title, seeds in seed_sets.items():
        results[title] = {}
        text += outlier_section(title, rows, HELD_OUT_GRID, seeds, results[title],
                                "The scenarios above 1 % overshoot, beyond 20 um or hunting")
    write_outputs(name, results, text)


def choose_and_hold_out(name, settings_rows, grids, held_out_title, held_out_seeds,
                        grid_seeds=None, stored=None):
    """One setting's study: the rows of `settings_rows` ({label: settings on top of
    FINE_DEFAULTS}, the first the defaults before) over DEVELOPMENT_SEEDS (or a grid's seeds
    in `grid_seeds`, {title: seeds}) on `grids` ({title: grid values}); the choice rule
    (`choose`); unless it takes the first row, that row and the chosen one on the held-out
    grid's `held_out_seeds`, its outliers listed. Development summaries in `stored` ({title:
    {"label / shape / seed N": summary}}, an earlier study's JSON) are taken from there.
    Writes HERE / `name`.md and `name`.json (with the choice under "chosen")."""
    results, text = {}, []
    rows = {label: with_settings(TUNED, **settings) for label, settings in settings_rows.items()}
    for title, grid_values in grids.items():
        results[title] = {}
        section = seed_section(f"{title[0].upper()}{title[1:]}", rows, grid_values,
                               (grid_seeds or {}).get(title, DEVELOPMENT_SEEDS),
                               results[title], stored=(stored or {}).get(title))
        text += section
        print("\n".join(section), flush=True)
    chosen = choose(settings_rows, results)
    text += [f"The choice rule takes: {chosen}", ""]
    before = next(iter(settings_rows))
    if chosen is not None and chosen != before:
        results[held_out_title] = {}
        text += outlier_section(
            f"{held_out_title[0].upper()}{held_out_title[1:]}",
            {label: rows[label] for label in (before, chosen)}, HELD_OUT_GRID, held_out_seeds,
            results[held_out_title],
            "The held-out scenarios above 1 % overshoot, beyond 20 um or hunting")
    write_outputs(name, {"chosen": chosen, **results}, text)


def main():
    results = {"held_out": {}, "wide development, seeds": {}, "held_out, other seeds": {}}
    development = [HEADER]
    wide = [HEADER]
    for table, key, grid_values, rows in (
            (development, "development", DEVELOPMENT_GRID, (("scurve", DEVELOPMENT_ROWS),
                                                            ("step", DEVELOPMENT_STEP_ROWS))),
            (wide, "wide development", WIDE_DEVELOPMENT_GRID,
             (("scurve", WIDE_DEVELOPMENT_ROWS), ("step", WIDE_DEVELOPMENT_ROWS)))):
        results[key] = {}
        for shape, shape_rows in rows:
            grid = grid_of(shape, DWELL, grid_values)
            for label, settings in shape_rows.items():
                s = evaluate(with_settings(TUNED, **settings), grid, DEVELOPMENT_SEED)
                results[key][f"{label} / {shape}"] = s
                table.append(line(label, shape, s))
                print(table[-1], flush=True)
    seeds = seed_table({label: with_settings(TUNED, **settings)
                        for label, settings in SEED_ROWS.items()}, WIDE_DEVELOPMENT_GRID,
                       DEVELOPMENT_SEEDS, results["wide development, seeds"])
    held_out = [HEADER]
    for label, (gains, scaling) in HELD_OUT_ROWS.items():
        for shape in ("scurve", "step"):
            s = evaluate(gains, grid_of(shape, DWELL), 0, scaling)
            results["held_out"][f"{label} / {shape}"] = s
            held_out.append(line(label, shape, s))
            print(held_out[-1], flush=True)
    other_seeds = seed_table(HELD_OUT_SEED_ROWS, HELD_OUT_GRID, HELD_OUT_OTHER_SEEDS,
                             results["held_out, other seeds"])
    write_gains_json(HERE / "gains.json", "fine", TUNED,
                     {"source": "FINE_DEFAULTS on the two-valve random-search tuning "
                                "(tuning/universal/baseline.json), tuning/micro_steps/",
                      "settings": {"volume_scaling": True}})
    write_json(HERE / "evaluation.json", results)
    text = "\n".join([
        f"Development grid (the choice): masses {DEVELOPMENT_GRID[0]}, positions "
        f"{DEVELOPMENT_GRID[1]}, amplitudes {DEVELOPMENT_GRID[2]}, dwell {DWELL} s, "
        f"noise seed {DEVELOPMENT_SEED}; volume-scaled loop, random-search tuned two-valve gains",
        "", *development, "",
        f"Wide development grid: masses {WIDE_DEVELOPMENT_GRID[0]}, positions "
        f"{WIDE_DEVELOPMENT_GRID[1]}, amplitudes {WIDE_DEVELOPMENT_GRID[2]}, the rest as above",
        "", *wide, "",
        f"Wide development grid over noise seeds {', '.join(map(str, DEVELOPMENT_SEEDS))} "
        "(counts summed over the seeds)", "", *seeds, "",
        f"Held-out grid (the measurement): masses {HELD_OUT_GRID[0]}, positions "
        f"{HELD_OUT_GRID[1]}, amplitudes {HELD_OUT_GRID[2]}, dwell {DWELL} s, noise seed 0, "
        "thesis plant", "", *held_out, "",
        f"Held-out grid on noise seeds {', '.join(map(str, HELD_OUT_OTHER_SEEDS))} (a "
        "measurement of the counts' spread with the noise alone; counts summed)", "",
        *other_seeds, ""])
    atomic_write_text(HERE / "results.md", text)
    print(text)


if __name__ == "__main__":
    main()

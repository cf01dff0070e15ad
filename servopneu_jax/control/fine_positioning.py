"""Fine positioning at standstill: the two-valve controller's moves, finished by force pushes.

Why: through stick-slip the PID family stops where the friction catches the piston, 0.1-1 mm
from the target (tuning/universal, tuning/state_feedback). Yet one breakaway need not move
far: a force ramp that brakes with both valves as soon as the encoder counts moves the piston
8-14 um (tuning/stick_slip_limit.md). So once a move is over, this controller stops
regulating position with the linear law and steers the friction instead:

    mode 0, move:   the two-valve controller (section 3.3) drives the valves. While the
                    reference stands still it sees the error e replaced by
                    sign(e) min(|e|, sqrt(2 `approach_decel` |e|) / K_pos): its velocity
                    command K_pos e then asks no more than the speed from which the piston
                    stops within |e| at `approach_decel` [m/s^2] (0: no limit).
    enter:          |e| < `band` (e = x_ref - x), and the reference stands still and the
                    piston rests (|v_hat| < `v_rest`) or the reference has stood still for
                    `settle_time` [s]; or (`approach_stop` > 0 [m]) the reference stands
                    still or ends (it moved slower than `ending_speed` [m/s] over the last
                    sample) and a brake at `decel` would stop the piston short of x_ref by
                    at most `approach_stop`: c <= d e <= c + `approach_stop`, c = v_hat^2 /
                    (2 `decel`), d = sign of v_hat (d e < c: too late for a brake to F_0,
                    the move brakes on): if it still moves, brake (mode 2, d = sign of v_hat);
                    else hold (mode 3) if |e| <= `tolerance`, else push. (The two-valve
                    controller limit-cycles within a few mm of the end stops, where the
                    auxiliary chamber is mostly dead volume; `settle_time` ends that.)
    mode 1, push:   a force loop on both valves about their equilibrium commands,
                    u_A = u_A0 + k (F_t - F), u_B = u_B0 - k (F_t - F), k = `force_gain`,
                    F = p_A A_A - p_B A_B - p_atm A_h from the pressure readings (eq 2.5).
                    F_t starts at F_0 + d `preload` B (d = sign of e at the start, F_0 =
                    `hold_force` the external load, 0 N on the thesis's horizontal axis: the
                    force that needs no friction to hold the piston; B = |F_t - F_0| when the
                    last push braked, its breakaway force, 0 before the first push) and ramps
                    at `ramp` [N/s] towards the error while the piston rests (|v_hat| <
                    `v_rest`), held while it moves. Once the encoder has moved `detect` from
                    the start, the push ends when the remaining error d e is at most what
                    the piston covers before the brake acts, v `brake_lag`, plus its
                    predicted stopping distance v^2 / (2 `decel`) + `brake_offset`, or at
                    once if the piston moves `detect` the wrong way. A push that starts more
                    than `brake_offset` from the target after a move of the two-valve
                    controller (from mode 0 until pushes next follow a moving reference;
                    with `ending_after_move` 1 a reference that ends its move, slower than
                    `ending_speed` and not starting one, is not followed: the pushes that
                    take over there finish the move) predicts with `slip_offset` in place of
                    `brake_offset` (0: off), and with `slip_decel` > 0 its stop at
                    `slip_decel` in place of `decel` (0: `decel`): once the slip acceleration
                    on record is at least `slip_decel_from` [m/s^2] (0: always), and with
                    `slip_decel_curves` 1 only after a velocity reference (not on a set-point
                    one; 0: on both). The
                    speed v is the Kalman estimate's, d v_hat, raised by `encoder_lead` times
                    the encoder's lead over it, max(0, d (v_enc - v_hat)), v_enc = (x_k -
                    x_{k-1}) / T the encoder's backward difference (T the sample time), and
                    with `kinematic_speed` k > 0 at least sqrt(2 k a s), s the push's travel
                    and a the last slip's mean acceleration from rest, v_m^2 / (2 s) at its
                    brake, v_m the speed without this bound (recorded once v_m >
                    `record_speed`, or > `first_record_speed` while none is recorded; 0
                    before the first slip), while the encoder counts at
                    `slip_speed` or faster (0: always): the speed between counts, the
                    travel gained at the last count over the time since the count before (or
                    since the push's start), at least the counts beyond one gained in one
                    sample, over the sample time. A push also ends, on any movement of the
                    encoder the right way, once the remaining error d e is at most
                    `brake_margin` (0: off); such an arrival leaves B as it was. A push
                    that starts within `near_band` of the target (0: off) detects at one
                    count once its force |F_t - F_0| has reached `near_force` B; with
                    `near_start` s > 0 it starts its force target at F_0 + d s F_s instead
                    of F_0 + d `preload` B, F_s the measured force |F - F_0| at the brake of
                    the last slip whose acceleration was recorded (0 before: `preload` B;
                    with `slip_force_raise` 1 also of any slip braked at a higher measured
                    force, recorded or not: a record made while the move controller's force
                    decays lies below the breakaway; 0: off);
                    with `near_ceiling` c > 0 its target ramps at `ramp` up to
                    F_0 + d c F_s and at `near_ramp` beyond (once an F_s is recorded); that
                    ramp acts on the pushes that start within `ramp_band` [m] instead where
                    > 0 (0: within `near_band`, the one-count band); with `ramp_band_steps`
                    1 only on a set-point reference, one that jumped (a step: it changed
                    from standing, with v_ref = 0) or has stood since the start, and within
                    `near_band` on a move that followed a velocity reference (an S-curve's;
                    0: on every move).
                    With `breakaway_cap` c > 0, on moves shorter than `cap_below` (0: every
                    move; the move: |x_ref - the reference where it last started to move|,
                    the travel so far: a longer move's first `cap_below` counts too),
                    and, with `cap_to` > 0 [m], on moves from `cap_from` up to `cap_to`
                    (0: no such range; the move as for `cap_below`), a slip's B rises above
                    max(B, c |F - F_0|) no further. With `peak_record_speed` r > 0 [m/s]
                    (0: off), on moves shorter than `peak_below` (0: every move; the move
                    as for `cap_below`), a slip's acceleration is recorded from brakes
                    faster than r and the record keeps the fastest, max(a, v_m^2 / (2 s)),
                    instead of the last. On moves shorter than `peak_below` (0: every move),
                    `short_near_band` [m] and `short_kinematic_speed` k_s replace
                    `near_band` and `kinematic_speed` where > 0 (0: not replaced); with
                    `short_standing` 1 only while the reference stands (0: also while it
                    moves, the move its travel so far). With `far_preload` p > 0, a push
                    that starts more than `far_from` [m] from a standing reference, on a
                    move shorter than `far_below` (0: every move; the move as for
                    `cap_below`), starts at F_0 + d p B instead of F_0 + d `preload` B.
    force loops:    on the volume-scaled loop (`TwoValveController(volume_scaling=True)`)
                    each valve's deviation k (F_t - F) is multiplied by 1 + `force_scaling`
                    (V(x) / V(0) - 1) of its chamber, as the move controller's are: the force
                    loop's gain then stays at its mid-stroke value along the stroke.
    mode 2, brake:  the force loop with gain `brake_gain` back to F_0, until d v_hat <= 0
                    with the force within `settled` of F_0, or for at most `brake_time`.
    mode 3, hold:   F_t = F_0 with gain k; when |e| > `tolerance`, the piston rests and the
                    force is back within `settled` [N] of F_0 (within `resettle` [N] if the
                    push goes the same way as the last), push again; with `reversal_wait`
                    > 0 [s] also once the hold has lasted that long (0: no limit). With
                    `retry_tolerance` r > `tolerance` [m] (0: off), on a standing reference
                    a hold is left only once |e| > r: the pushes end where the reading first
                    comes within `tolerance`, so the piston rests on a count edge, and
                    without r each flip of the reading there starts a push that the next
                    flip back, a sub-um creep of the bristles, ends. Not in FINE_DEFAULTS:
                    r = 12.5 um saves 12-25 % of the valve activity and leaves moves up to
                    12.5 um short (tuning/micro_steps/README.md, "no push at a count edge").
    tracking:       a new move (the reference changes) returns to mode 0 from any mode, unless
                    fine positioning already holds the piston and |e| < `track_band`: then
                    the pushes, braked and resumed as above, follow the moving reference
                    (an onward push needs the force within `resettle` of F_0 whatever its
                    direction) until |e| leaves the band, and the two-valve controller's
                    integrators are held meanwhile, so that it takes over from the values
                    it had. A move shorter than `track_band` is pushed all the way.
                    With `handover_decay` tau > 0 [s] (0: off), when the pushes hand a
                    moving reference over (it moved in this and the last sample: not a
                    step), the move controller follows x_ref - d with velocity reference
                    v_ref + d / tau from the next sample on, d the error at the hand-over
                    decaying as exp(-t / tau): it starts from where the piston is instead
                    of from an error step of `track_band`.

Why these defaults (tuning/micro_steps/, chosen on a development grid disjoint from the
held-out one): below the breakaway force the piston moves by pre-sliding (the LuGre bristles,
eqs 2.7-2.9): a push braked as soon as the encoder has moved two counts advances it 5-6 um and
it does not slip. `brake_offset` (65 um, below) makes every push that starts within it of the
target such a micro-step; `detect` = two counts (one count fires on the bristles' sub-um
creep when the piston rests on a count edge); `preload` = 0.8 starts each push near the
force that moved the piston last time instead of ramping 0.1 s from F_0 (without it a
micro-step takes 0.13 s and a dwell of 1.5 s ends before the error is gone); the scaled
force loops end the stroke-end rebounds (near the end stop the small chamber made the brake
push the piston back 70-100 um); `brake_gain` = 0.25 V/N brakes the first, long push of a
move harder (on the development grid it overshot by more than 1 % in 37 of 120 S-curves
with 0.15 V/N, 14 with 0.25); `resettle` = 30 N starts the next micro-step in the same
direction as soon as the brake has stopped the piston, instead of waiting 30-40 ms for the
force to return within 2 N of F_0 (a micro-step cycle 70 -> about 35 ms: 100 um of
micro-steps took 1.4 s, longer than some dwells); `reversal_wait` = 0.3 s (`settle_time`) ends
the wait of a reversal for that force after 0.3 s: with the defaults before the near ramp and
`near_force` 0.9, a hold ended 2 N off F_0 and the 9-mm step back waited 1.21 s for it and
ended 3.3 mm short (0.3 s: 8.3 um); added to FINE_DEFAULTS it changes no count of the nine
development sets or of the held-out grid's seeds 0-2 and 23-212, and of the development sets'
moves 11 at all (waits of up to 0.47 s ended at 0.3 s: e_ss 7.5-8.0 -> 7.5 um, 100-360 V more
command activity each; tuning/micro_steps/reversal_wait.md). `track_band` = 10 mm: a small
move made by the two-valve controller starts by sticking while the reference leaves (0.35 s,
1 mm at 7.25 kg near a stroke end), then jumps 0.6 mm past a 2-mm target when the built-up
force breaks it away; pushes that follow the reference end 1.5-8 mm moves within 2.3 % (S-curves
overshooting by more than 1 %: 74 -> 8 of 336 on the wider development grid, 17 -> 3 of 120
on the first). Holding the two-valve integrators while the pushes track counts: with them
running, the hand-over of moves just longer than the band overshot (13 / 24 with bands of
10 / 15 mm, 8 held). Bands of 7, 10, 15 mm: 8 / 8 / 8 and 4 / 3 / 3 on the two grids.
`approach_decel` = 5 m/s^2: the long steps overshot during the move (the P position loop's
K_pos e asks 4.5 m/s at 150 mm, more than the piston can brake from within the rest of the
move at 7-8 kg); limited, the 120-mm steps of the wider development grid overshoot by at most
0.1 % instead of 5.8 % (15 -> 0 of 56) and settle sooner (at most 0.47 -> 0.42 s); all steps
above 1 %: 39 -> 25 of 336 and 18 -> 6 of 120 (3 / 10 m/s^2 do about the same). S-curves end
close to the target, where the limit (it acts for |e| > 2 approach_decel / K_pos^2, 11 mm
with the tuned K_pos) changes nothing. Held out, the limit cuts the overshooting steps 82 ->
33 of 540 but one step scenario is then flagged hunting (tuning/micro_steps/README.md).
`encoder_lead` = 1 (the encoder's backward difference where it runs ahead of the Kalman
velocity) and `brake_lag` 0 (0.75 ms since `slip_speed`, below): the first push of a small
move at light payloads braked late. At
2 kg a push breaks the piston free and it accelerates at about 10 m/s^2 (the Stribeck drop:
breakaway 38.5 N against 20 N sliding); the Kalman velocity of eqs 3.5-3.15 trails the slip
by about 2 ms (traced, a 1-mm step back to -185 mm: true speed 41 mm/s, v_hat 24 mm/s, the
encoder's difference 35 mm/s), so the stopping prediction was met a sample late, at 50 mm/s,
and the piston stopped 56 um past the target (5.6 %). The first remedy, `brake_lag` = 1.5 ms
(the zero-order hold and the 100 Hz pressure filter of eq 2.125, 1.6 ms), added distance for
the delay but not the missing speed. Wider development grid over noise seeds 1-6 (2016
S-curve and 2016 step scenarios, each a move out and back; tuning/micro_steps/), brake lag
1.5 ms -> encoder lead: scenarios overshooting by more than 1 % 22 / 75 -> 2 / 17, S-curves
ending beyond 20 um 4 -> 6 (every step within 8 um), no hunting in either, command activity
+3 % / +5 %. The misses are 120-mm S-curves whose first push after the move stops just
beyond `brake_offset`: the micro-steps that finish them, about 5 um per 40 ms, do not end
within the dwell. On seed 1, leads 0.5 / 0.75 overshoot more (2 / 13 and 3 / 9 against
0 / 5), leads 1.5 / 2 and a brake lag on top of the lead (0.5-1.5 ms) leave S-curves
21-37 um off or hunting. Held out (noise seeds 0-2, 1620 + 1620 scenarios), the lead cuts
the overshooting scenarios 18 / 41 -> 15 / 28, but S-curves beyond 20 um rise 1 -> 5 and
moves flagged hunting 3 -> 4 (tuning/micro_steps/README.md).
`brake_margin` = two counts (10 um): the last micro-step of a move braked only after two counts
of travel, so one that started two counts short braked when the encoder read the target, and
at 2 kg it then slipped on (traced, held out, a 1-mm S-curve at 2 kg from -92.5 mm: from 12 um
short the push crept 4 um, broke away, braked on the second count and stopped 29 um past,
2.9 %). With the margin that push brakes on its first count and the move ends 7 um short.
The arrival keeps the breakaway force B of the last slip: an arrival can be the one count a
resting piston creeps at a count edge, with the force still below the breakaway, and
recording that force made the next pushes start low and finish late (a prototype that did:
S-curves beyond 20 um 6 -> 12 of 2016). Margins of 5-15 um on the wider development grid
(seed 1; 7.5-12.5 um over seeds 1-6: tuning/micro_steps/README.md): over seeds 1-6, 10 um cut
the overshooting scenarios 2 / 17 -> 1 / 9 with the same 6 S-curves beyond 20 um and no
hunting, at 12-19 % more command activity, the moves ending about one count short (mean
e_ss 3.3 -> 6.9 um). Held out (seeds 0-2): overshooting 15 / 28 -> 15 / 21 of 1620, S-curves
beyond 20 um 5 -> 3, scenarios flagged hunting 4 -> 0.
`slip_offset` = 30 um: the moves that still ended beyond 20 um were long S-curves whose first
pushes stopped just beyond `brake_offset`, leaving 0.1 mm to micro-steps of about 5 um every
46 ms (traced, held out, 6.5 kg, the -100-mm S-curve from +46.25 mm: from 498 um short the
slip braked 312 um short at 33 mm/s and stopped 122 um short, the next push stopped 98 um
short, and 16 micro-steps left it 23-32 um off when the dwell ended). A smaller brake offset
for every push finishes them but overshoots the small moves that pushes follow (1.5 and 4 mm,
where 1 % is 15-40 um; wider development grid, seeds 1-6: 70 / 50 um, no move beyond 20 um,
overshooting 1 / 9 -> 31 / 70 and 89 / 190), so the smaller offset acts only after a move of
the two-valve controller, where 1 % is 0.1 mm or more; within `brake_offset` the pushes stay
micro-steps. After a move, 20 / 30 / 40 / 50 um: overshooting 1 / 9 in each, S-curves beyond
20 um 6 -> 0 / 0 / 0 / 1, no hunting, command activity 7-13 % lower (fewer micro-steps).
Held out, seed 0: beyond 20 um 1 -> 0 (max e_ss 0.032 -> 0.017 mm), overshooting 3 / 5 ->
1 / 6, no hunting; seeds 1-2: 12 / 16 -> 10 / 16, beyond 20 um 2 -> 0 (tuning/micro_steps/).
`kinematic_speed` = 1 with `brake_offset` = 65 um: at the light end of the payload range a
slip accelerates at about 10 m/s^2 and the measured speed trails it by about a sample, so the
pushes that finish the small moves braked late (light development grid, 2.1 kg, seed 6, the
-1.5-mm step from -60 mm: braked 129 um short at 33.7 mm/s, stopped 55 um past, 3.86 %). The
payload and the breakaway force repeat from slip to slip, so the last slip's mean
acceleration a gives a speed sqrt(2 a s) at travel s that does not trail. Alone it ends those
overshoots but brakes every push earlier and leaves the 15-mm S-curves at 2.1-2.25 kg to
micro-steps slowed by drained chambers (21-51 um off); a lower brake offset leaves fewer
micro-steps. Wider + light development grids, seeds 1-6, S-curves / steps: overshooting
1 / 9 + 6 / 3 -> 4 / 0 + 4 / 2, hunting 1 -> 0, no move beyond 20 um, command activity within
2 % (70 um: one S-curve 23 um off; 60 / 50 um: 17 / 31 overshooting). Held out, seed 0:
overshooting 1 / 6 -> 6 / 1, max e_ss 0.017 / 0.0075 -> 0.0075 / 0.0075 mm, no hunting;
seeds 1-2: 10 / 16 -> 5 / 7, every move within 7.5 um (tuning/micro_steps/).
`approach_stop` = 0.1 mm: near the corners of the payload range and the stroke the 20-35-mm
steps overshot in the move itself. At 7.9 kg the two-valve move slows to 15-17 mm/s about 3 mm
short and creeps on, neither resting nor past `settle_time`, so fine positioning did not enter
and the move's own braking stopped it past the target (traced, corner development grid of
tuning/micro_steps/corners.py, seed 1, the +20-mm step back to -130 mm: 0.29 mm past,
1.44 %). Braked once a brake would stop it at most 0.1 mm short, it stops 114 um short and the
pushes finish it within 7.5 um. The lower bound c <= d e leaves faster approaches to the move's
active braking: a brake to F_0 decelerates a 7.9-kg piston by friction alone, about
3.4 m/s^2 (a version without the bound braked the +35-mm step from +90 mm 2 mm short at
136 mm/s, and it stopped 0.63 mm past). Development grids, seeds 1-6, S-curves / steps above
1 %: corner grid (3.4 / 7.9 kg, +-90-182 mm, +-20-35 mm) 1 / 17 -> 1 / 0 of 432, the 20-35-mm
moves on the wider grid's masses and positions 2 / 20 -> 2 / 0 of 1008, the wider and light
grids unchanged (4 / 0, 4 / 2); 20 / 40 / 65 um / 0.2 mm: corner-grid steps 4 / 1 / 1 / 0, no
hunting and no move beyond 20 um in any; command activity within 4 %. Held out, seed 0:
overshooting 6 / 1 -> 6 / 0, seeds 1-2: 5 / 7 -> 5 / 4, no hunting, every move within 7.5 um
(tuning/micro_steps/).
`ending_speed` = 10 mm/s: the approach stop on a standing reference came too late for moves
that catch up with the end of an S-curve. Traced (corner development grid, seed 2, 3.4 kg, the
-35-mm S-curve back to +182 mm): the two-valve move sticks 0.79 mm short while the reference
ends, breaks away in its last 10 ms and crosses the target at 60 mm/s, stopping 0.89 mm past
(2.54 %); once the reference stands still a brake to F_0 can no longer stop it short. With the
approach stop on a reference slower than 10 mm/s it is braked 0.53 mm short at 44 mm/s, stops
0.30 mm short and the pushes finish it. The speed is the reference's backward difference, so
a step (a jump of the set-point) never counts as ending. Development grids, seeds 1-6,
S-curves / steps above 1 %: corner grid 1 / 0 -> 0 / 0, the 20-35-mm moves, the wider and the
light grids unchanged (2 / 0, 4 / 0, 4 / 2), the same with 5 and 20 mm/s; no hunting and no
move beyond 20 um in any; command activity within 1.1 %. Held out, S-curves / steps above 1 %:
seed 0 6 / 0 -> 3 / 0, seeds 1-2 5 / 4 -> 2 / 4 (these seeds were seen before the choice),
seeds 3-4 (first run after it) 14 / 1 -> 10 / 1, no hunting, every move within 8.1 um
(tuning/micro_steps/ending.md).
`slip_speed` = 1 mm/s, `record_speed` = 20 mm/s (25 since: below), `brake_lag` = 0.75 ms: at
2-3 kg the pushes
that finish the smallest moves slipped past the target (development grid of
tuning/micro_steps/smallest.py, +-0.8-2.5-mm moves at 2.05-3.2 kg: 24 / 25 of 756 + 756 above 1
%). Traced (light development grid, seed 4, 2.1 kg, the +1.5-mm S-curve from -60 mm, 1.67 %): a
push from 91 um short creeps 5 um, breaks away and is braked at 19 mm/s; it stops 25 um past. A
brake lag brakes such slips earlier, but alone it also braked, on their second count, the pushes
from beyond `brake_offset` that only crept on the bristles (the kinematic speed takes every push
for a slip): they moved 5 um per 50 ms and a 15-mm S-curve at 2.1 kg ended 60 um short when the
dwell ended. In the encoder's last sample the two look the same (one count); the time between
the counts tells them apart: 3 ms for the slip, 34 ms for the creep. With the kinematic speed
counted only while the counts come at 1 mm/s or faster, a creeping push goes on to its breakaway
and its slip is braked (that S-curve: 7.3 um off). A slip's acceleration is recorded only from
brakes faster than 20 mm/s: a slower brake's measured speed trails the slip (traced, smallest
grid, seed 1, 2.6 kg, the -0.8-mm step back to -60 mm: a push braked at a measured 10 mm/s, 17.6
mm/s true, recorded 1.4 m/s^2 against 7.3 before, and the next push passed the target by 32 um,
4.03 %). Development grids (tuning/micro_steps/count_speed.md), seeds 1-6, S-curves / steps
above 1 %: smallest 24 / 25 -> 17 / 16, light 4 / 2 -> 2 / 1, wider 4 / 0 -> 0 / 0, corner 0 / 0
-> 0 / 0, 20-35 mm 2 / 0 -> 1 / 0; no move beyond 20 um and no hunting in any (every move within
17 um); command activity +3-10 %. Brake lag 1.5 ms instead: 17 / 12, 0 / 3, 0 / 1, 0 / 0, 3 / 0
but 5 moves 21-28 um off; the counts' speed without the record speed: 16 / 18, 1 / 2, 0 / 0 with
one wider-grid S-curve hunting; the counts' speed alone: 25 / 23, 4 / 1, 4 / 0. Held out, seeds
3-4 (first run after the choice): 10 / 1 -> 6 / 0, no hunting, every move within 14 um (brake
lag 1.5 ms, run first: 4 / 1); seed 0 3 / 0 -> 1 / 1, seeds 1-2 2 / 4 -> 3 / 4, every move
within 7.5 um, no hunting, command activity 1256 / 904 -> 1329 / 995 V
(tuning/micro_steps/results.md). Raised to 2 mm/s later (creeping_finish.md), the slips' onsets
that creep in at 1-2 mm/s between counts brake a count later: no move beyond 20 um on the nine
development sets of one_mm_moves.py, but 4 -> 62 of 59232 above 1 %, 58 of them 0.8-2.5-mm
moves at 2.05-3.2 kg (traced: the bigger steps leave pushes 30-46 um short, where a slip at 2 kg
runs 30-40 um on).
`first_record_speed` = 10 mm/s: the seed-0 S-curve left above (6.5 kg, 1 mm from +92.5 mm,
4.0 %) is a slip at 6.5 kg braked on the measured speed alone: at that payload every slip brakes
slower than 20 mm/s, so no acceleration was recorded and the kinematic speed never acted. While
none is recorded, the first slip braked faster than 10 mm/s (2 `v_rest`, the record speed
before) is recorded; after that only those faster than `record_speed`. Development grids
(tuning/micro_steps/first_record.md, results.md), seeds 1-6, S-curves / steps above 1 %:
smallest 17 / 16 -> 9 / 16, light 2 / 1, wider 0 / 0, corner 0 / 0 and 20-35 mm 1 / 0 unchanged
(5 and 15 mm/s: the same counts), none beyond 20 um, no hunting, command activity within 2 %.
Held out: seeds 5-6 (the first check after the choice) 3 / 6 -> 6 / 6 of 1080 + 1080, every one
a 1-mm move at 2 kg; seed 0 1 / 1 -> 0 / 1 (the 6.5-kg S-curve within 1 %: 0.70 %), seeds
1-2 3 / 4 -> 2 / 4; every move within 7.5 um, no hunting, command activity +0.3 %. The 1-mm
moves at 2 kg that remain are one mechanism: a push from 22-27 um short slips, is braked on its
second count (10 um) already at 5-7 mm/s, and coasts 15-30 um more; the first record changes
only which of them slip (tuning/micro_steps/README.md, "The first record").
`near_band` = 30 um, `near_force` = 1: once a push's force has reached the last breakaway
force B, a count is the slip's start, not the bristles' creep, so a push from within `near_band`
of the target brakes on its first count (0: off, the code before). Development grids
(tuning/micro_steps/near_band.md), seeds 1-6: 29 -> 9 of 9432 moves above 1 %, every move within
19 um, command activity +5-7 % (S-curves) / +9-16 % (steps); 20 um left 16, 40 um 3 but two
moves 21 um off; without the force condition the band stalled moves on a count's edge. Held
out: seeds 7-8 (the first check) 3 / 2 -> 1 / 1 S-curves / steps above 1 % of 1080 + 1080,
seeds 0-6 10 / 11 -> 3 / 1 (tuning/micro_steps/results.md, README.md "One count near the
target"); every move within 14 um, no hunting, command activity +6-7 % / +9-10 %.
`breakaway_cap` = 1.4 below `cap_below` = 2 mm: B is the force target at the slip, and the
target leads the measured force (the pressures lag the ramp), so from push to push B
ratcheted up (traced, held out, seed 0, the return of the 1-mm S-curve at 2 kg from -138.75
mm: 50.8 -> 69.6 N over ten pushes while every slip broke away at a measured 38-41 N); the last
push then starts from 0.8 B, above the breakaway, and its slip runs 14 um past the target.
Capped at 1.4 times the measured force on every move, B left 13 development moves beyond 20 um
(S-curves of 15-25 mm, where 1 % is 150-250 um); below 2 mm, where 1 % of the move lies inside
the 20-um error band, it leaves none. Development grids with such moves
(tuning/micro_steps/amplitude_cap.md), seeds 1-6: 8 -> 0 of 6552 moves above 1 %, every move
within 16 um (caps 1.25 / 1.1: 1 / 0 above 1 % but 1 / 9 beyond 20 um); the corner and
20-35-mm grids (amplitude_cap_corners.md) 1 -> 1 of 2880. Held out (amplitude_cap.md,
amplitude_cap_held_out.md, results.md), S-curves + steps above 1 % of 540 + 540 per seed:
seeds 9-10 (the first check) 1 -> 1 (a 3-mm S-curve, a move the cap does not act on), fresh
seeds 11-16 5 -> 3, seeds 0-8 (whose 1-mm misses led to the gate) 6 -> 1, of them seeds 0-2
2 -> 0; every move within 18 um, no hunting, command activity +1 %.
`handover_decay` = 50 ms: when the tracking pushes fell `track_band` behind an S-curve, the
two-valve controller took the move over with a 10-mm error step while the reference still
moved (traced, held out, seed 27, 8 kg, the return of the 30-mm S-curve to +185 mm: the pushes
10 mm behind at 2.351 s with the reference at about 80 mm/s; the move passed the target by
0.42 mm, 1.39 %). The controller does not know where the reference stops, so it cannot
re-plan the move; the decaying offset turns the step back into a reference it tracks from
the piston's position. The five traced hand-overs (held-out seeds 14, 27, 49, 63; the
20-35-mm grid's seed 2; 1.37-3.26 %) end within 0.03 %. Development grids with moves longer
than the band (tuning/micro_steps/handover_offset.md), seeds 1-6: 1 -> 0 of 7920 moves above
1 % with 50, 100 and 200 ms alike, none beyond 20 um, no hunting, steps unchanged to the volt
(a step's reference moves for one sample: never handed over), S-curves' command activity
-0.6 to +0.9 % (100 / 200 ms: up to +1.0 / +2.6 %). Held out on fresh seeds 53-82: above 1 %
8 -> 7 of 32400 (the one hand-over, seed 63, 8 kg, 1.37 %, ends within 1 %; the other seven,
1-3-mm moves at 2-3.5 kg, unchanged), none beyond 20 um, no hunting, the same command
activity (1430 / 1099 V).
`peak_record_speed` = 10 mm/s below `peak_below` = 3.5 mm (2 mm when adopted; raised later, see
below): those short moves at 2-3.5 kg were
slips braked late, faster than the slip acceleration recorded (traced, development seed 7,
3.2 kg, the 0.8-mm S-curve back to -175 mm: a push braked at 22 mm/s true on a record of
2.5 m/s^2 against about 4.8; it stopped 20-23 um past, 2.85 %). On short moves the record now
keeps the fastest slip and records from 10 mm/s, so slower brakes count and cannot lower it.
On every move it also left 15-120-mm S-curves up to 32 um off (their finishing pushes braked
too early); below 2 mm (the travel so far: a longer move's first 2 mm count too) it leaves
none. Development grids (tuning/micro_steps/peak_record.md), seeds 1-6: none above 1 % with
or without it (9432 moves), none beyond 20 um; the short-slip set (smallest.py's grid over
seeds 7-36, 3780 + 3780) 9 / 2 -> 0 / 0 (5 mm alike, at more command activity); command
activity +0-4 %. Held out on fresh seeds 93-122: above 1 % 2 / 4 -> 1 / 1 of 16200 + 16200
(the one S-curve new, 1.06 %), none beyond 20 um, hunting 1 -> 1 (the same 10-mm S-curve at
2 kg near +185 mm), command activity +0.4 %; seed 0 0 / 0 before and after, seeds 1-2 0 -> 1
(a 1-mm S-curve at 2 kg, 1.42 %), seeds 23-52 (rerun; their misses had led to it) 6 -> 0,
and their 20.7-um S-curve within 20 um.
`peak_below` raised from 2 to 3.5 mm: the held-out 3-mm step miss of seed 367 (2 kg, 1.04 %)
was the trailing record the peak record prevents, outside its 2-mm gate (traced: a slower
brake's measured speed, which trails the slip, lowered the record 8.6 -> 5.6 m/s^2, and the
next slip, about 8.3 m/s^2, was braked late and stopped 28 um past). On a three-mm tail set
(2.75-3.25-mm moves at 2.05-2.25 kg, 1800 seeds, 100800 S-curves + 100800 steps;
tuning/micro_steps/tail_rate_3mm.py) 28 / 5 moves above 1 % with 2 mm, 0 / 0 with 3.5 mm
(p < 0.001), none beyond 20 um with either, command activity +5 / +7 %. On the nine
development sets 2 against 3 moves outside the bounds, none beyond 20 um or hunting (the
one-mm set's 240 seed summaries unchanged: its moves are below 2 mm); fresh held-out seeds
393-422 a tie, 0 / 0 above 1 % each, one 150-mm S-curve at 2 kg 23.7 um off with both (a
creeping finish), command activity +0.8 / +0.9 % (tuning/micro_steps/peak_below.md). The
gate also sets where `short_near_band` and `short_kinematic_speed` act (both off), and the
record speed (below) now acts from 3.5 mm: the 3-mm moves it was chosen on are under the peak
record, as the three-mm tail set measured them.
`cap_from` = `cap_to` = 0 (no second range of capped moves): the cap also on the 5-12-mm
moves, which the pushes make all the way, ended the hunting of the ratchet set (2.05-2.15 kg,
7-11-mm moves near the end stops, seeds 7-66: 4 -> 0 of 4320 S-curves) but left 19 of its
S-curves 20-22 um off (2 before): with B held low the pushes that finish a move creep 5 um
each instead of 10-25 (tuning/micro_steps/cap_range.md, README.md "What B is").
`near_start` = 0 (pushes near the target start at `preload` B too): from 1.0 F_s they ended
the ratchet set's six misses, but left a 15-mm S-curve at 2.1 kg 20.5 um short and a short-slip
step 1.31 % past on the development sets, and on fresh held-out seeds 123-152 four 1-mm steps
at 2 kg above 1 %, where FINE_DEFAULTS leave none of 32400 moves outside the bounds
(tuning/micro_steps/near_start.md, near_start_held_out.md).
`near_ceiling` = 1.05, `near_ramp` = 50 N/s: a push that starts within `near_band` ramps at
`ramp` up to 1.05 F_s (F_s the measured force at the brake of the last slip recorded) and at
50 N/s beyond. B, the force target at a slip, ratchets up to 75-86 N at 2 kg while the piston
breaks away at 40-46 N measured: the target leads the force by the force loop's lag (35-43 ms,
14-17 N at 400 N/s), so a push near the target breaks away with that much more on its way and
runs 20-40 um on (tuning/micro_steps/README.md, "What B is"): the hunting of 7-11-mm S-curves at
2 kg near the end stops. At 50 N/s the lag carries the force 2 N past the breakaway; a flat
ceiling (`near_ramp` 0) stalls where the ceiling lies below it. Development grids
(tuning/micro_steps/near_ramp.md), seeds 1-6: none beyond 20 um or hunting, one smallest-grid
S-curve above 1 % (0 before); the short-slip set 0 / 0 above 1 %; the ratchet set (2.05-2.15 kg,
7-11-mm moves near the ends, seeds 7-66) S-curves outside the bounds 6 (4 hunting) -> 0, max
e_ss 22 -> 16 um; command activity -5 to +8 %. Held out on fresh seeds 153-182: 2 -> 3 of 32400
above 1 % (1.01-1.57 %), none beyond 20 um, none hunting either; on seeds 23-52 and 93-122
(near_ramp_seeds.md) 1 and 1 above 1 %, none hunting (FINE_DEFAULTS before: one hunting on
each, and 2 above 1 % on 93-122). Over the three sets, 97200 moves: 6 -> 5 outside the bounds,
hunting 2 -> 0; seed 0 0 -> 0, seeds 1-2 1 -> 0 of 2160 (study.py).
`record_speed` = 25 mm/s (20 before): of the five held-out moves the near ramp left above 1 %,
four were pushes from 0.10-0.36 mm short braked late on a slip acceleration recorded low. A
slip's mean acceleration from rest, v_m^2 / (2 s) at its brake, comes out low from a short,
slow brake twice over: the measured speed trails the slip (the Kalman estimate by about 10 mm/s
there, the encoder's backward difference by half a sample and one count per sample, 5 mm/s),
and a slip accelerates faster as it speeds up (the Stribeck drop), so its mean over a short
travel is lower. Traced (held out, seed 169, 3.5 kg, the 3-mm S-curve from -92.5 mm, 1.57 %):
after records of 4.9-5.7 m/s^2 from brakes at 33-51 mm/s true, a push braked after 75 um at 27
mm/s true (measured 20.1 mm/s) recorded 2.7 m/s^2, and the next push, predicted on it, braked
0.13 mm short at 27 mm/s true and stopped 44-47 um past. From 25 mm/s that brake does not
record, the next push brakes at 14 mm/s true and the move ends within 1 % (0.00 %), as do the
traced 3-mm misses of seeds 52 and 165. Moves shorter than `peak_below` record from
`peak_record_speed` and are not changed. Development (tuning/micro_steps/record_speed.md): a
record set for it (+-2.75-4-mm moves at 2.05-3.35 kg, seeds 7-66, 10080 + 10080) 4 / 0 -> 0 / 0
above 1 %; the five development grids, the short-slip and the ratchet sets the same counts (one
S-curve and one step above 1 %, none beyond 20 um or hunting; 30 mm/s the same there); command
activity -0.1 to +1.2 %. Held out on fresh seeds 183-212: 2 -> 1 of 32400 above 1 % (the 3-mm
S-curve at 2 kg, 1.01 %, within 1 %; the 1-mm step at 2 kg, 1.01 %, left), none beyond 20 um,
none hunting in either; command activity 1420 -> 1427 / 1110 -> 1115 V. On the seeds the
defaults before were run on (record_speed_seeds.md; not fresh) 23-52, 93-122, 153-182: 1 / 1 /
3 -> 0 / 1 / 1 of 32400; seeds 0-2 none before or after (study.py).
`short_near_band` = `short_kinematic_speed` = 0, `short_standing` = 0 (off): the three held-out
moves left above 1 % (1-mm moves at 2 kg, 1.01-1.21 %) end within 1 % with a 40-um near band
and the kinematic factor 1.3 (traced: a push from 32-37 um short braked at two counts, a slip
faster than the peak record), and so do a one-mm development set's (0.9-1.1 mm at 2.05-2.25
kg, seeds 7-126: 1 / 1 -> 0 / 0), but on every move they leave 12-47 S-curves of each
development set with longer moves 20-47 um off; below 2 mm (`peak_below` then) only one
20-35-mm S-curve 24 um off
and two 2.75-4-mm S-curves above 1 % (a move's length is the reference's travel so far, so the
first 2 mm of a longer move count as short); below 2 mm on a standing reference (the band
with or without the factor) nothing leaks into longer moves, but the one-mm set's S-curves end
2 above 1 % and one 22 um off, and a 1.5-mm S-curve of the wider grid 20.2 um off: pushes from
within 0.1 mm are braked on creep at two counts, and a last slip that stops further short
leaves more to creep (tuning/micro_steps/one_mm_moves.md, short_moves.md).
`ramp_band` = 40 um with `ramp_band_steps` = 1 (the near ramp from 40 um, on set-point references
only): a push from 32-37 um short, just outside the 30-um near band, ramped at 400 N/s through
the breakaway with its force target 16 N ahead and slipped 10-15 um past (three of the five
held-out misses of the defaults before, 1-mm steps at 2 kg; 46 of the one-mm tail set's 100800
steps, tuning/micro_steps/tail_rate.py); from 40 um on a set-point the tail set's steps end 0
above 1 %. On every move (`ramp_band_steps` 0) it also slows the pushes that track an S-curve's
creeping end: 4 of the tail set's S-curves and 9 of the nine development sets' ended 20-25 um
off (0 before), so the band acts only on a reference that jumped (a step) or has stood since the
start, and after a velocity reference the pushes ramp as before: every S-curve summary of the
tail set and the nine sets is the defaults' before. Nine sets: 3 moves above 1 % (4 before),
none beyond 20 um; fresh held-out seeds 303-332: 1 / 0 (1 / 2); the steps' command activity
+5 to +8 % (tuning/micro_steps/ramp_band_steps.py). From 40 / 50 um on every move with the
counts' speed at 2 mm/s to end the creeping finish, 18-28 of the one-mm set's 6720 S-curves
overshoot 1 % (a push from 88 um short braked at 14 mm/s runs 20 um past; ramp_band.py).
`far_preload` = 0 (every push from `preload` B): at 0.9 from beyond 65 um with the 40-um short
band, on every move (a prototype), the three held-out misses end 0.00 % (traced), but 13 of the
nine development sets' 59232 moves end above 1 % (FINE_DEFAULTS 4), 6 of them 2.75-4-mm moves;
kept to a standing reference below 2 mm, alone or with the 40-um short band or the 50-um ramp
band, 3-6 of the one-mm set's 13440 moves end above 1 % (FINE_DEFAULTS 2), from 100 um with the
ramp band 1 and one 20.4 um off: a push from 86 um that starts at 0.9 B is braked after 20 um
at 12.7 mm/s true and stops 9 um past (tuning/micro_steps/README.md, "a faster force rise for
pushes far from the target").
`ending_after_move` = 1, `slip_decel` = 4 m/s^2, `slip_decel_from` = 5 m/s^2,
`slip_decel_curves` = 1 (the light slip decel; all 0 before): the long S-curves at 2 kg whose
last slip stopped 80-100 um short and whose one-count pushes had not finished when the return
started (long-move tail set, 80 / 140-mm moves at 2.05-2.25 kg over 900 seeds: 6 of 50400
S-curves 20-23 um short with them 0). Traced, the slip offset's gate closed where the pushes
take over an S-curve's creeping end, and a stop predicted at `decel` is 1.5-3 times what a
2-kg brake at mid-stroke takes (13-41 mm/s true: 35-175 um, about v x 3-4 ms).
`ending_after_move` 1 keeps the gate open: alone 2 of the 6 left, a draw, and the nine
development sets tie (2 against 2 outside the bounds). With `slip_decel` 4 m/s^2 too none is
left, at 15-20 % less valve activity there, but ungated 6.5-8-kg moves and 2-kg moves near the
ends, whose brakes stop as late as `decel` predicts (7.9 kg: 16.5 mm/s stops 80 um on; 2.05 kg
near an end: 32 mm/s 280 um), overshoot: 166 of the nine sets' moves above 1 % (2), held out
on seeds 453-482 477 of 32400 (1). So it is gated to light payloads (`slip_decel_from` 5
m/s^2: the slip on record accelerated at 5 m/s^2 or more; 6-9 at 2-2.25 kg, 1.5-3.2 at
5.75-7.9 kg) and to moves after a velocity reference (`slip_decel_curves` 1): the nine sets'
two misses and no other, every step as before, none of the six long-move misses, 15 % less
valve activity on those S-curves; held out on fresh seeds 483-512 a tie (1 of 32400 above 1 %
each, the same 1-mm S-curve; max e_ss 0.013 against 0.018 mm), on fresh seeds 513-542, the
check of the choice rule's pick (tuning/micro_steps/light_slip_decel.py), 0 against 0, max
e_ss 0.015 against 0.020 mm, -3 % valve activity on S-curves, every step the same.
The first settings (`FIRST_FINE_SETTINGS`) planned one slip per push and hunted at 2 kg,
where a slip travels 0.1-0.2 mm.

Decision: F_0 is a setting, not the force measured on entry. A first version held the force
the piston had stopped under; that force lies anywhere in the stiction band, up to the
breakaway force, and holding it let the piston creep away (to the stroke end, on the thesis
route at 4 kg). With F_0 = the load, the first push ramps through the whole band (at
400 N/s, about 0.1 s to breakaway; the later ones start at `preload` B) but the piston is held
without friction's help.

The two-valve controller steps every sample (its state stays current; inside its freeze zone
and while pushes track a moving reference its integrators are held), its commands are used in
mode 0 only. The law switches on measured quantities: the gradient of anything through it
with respect to the thresholds is zero (tune them by search, not by gradient).
"""

import equinox as eqx
import jax.numpy as jnp

from servopneu_jax.control.extended_gains import extended_gains, two_valve_part
from servopneu_jax.control.observation import CYLINDER, measured_pneumatic_force, saturate
from servopneu_jax.control.two_valve import TwoValveController, TwoValveState

ENCODER_COUNT = 5e-6  # [m]

#: Chosen on the development grid of tuning/micro_steps/ (disjoint from the held-out grid) on
#: the volume-scaled loop with the universal random-search two-valve gains (module docstring);
#: held-out results there. Units in `FineGains`' docstring; `preload` and `force_scaling` are
#: fractions.
FINE_DEFAULTS = {
    "band": 3e-3, "tolerance": 7.5e-6, "v_rest": 5e-3, "ramp": 400.0, "force_gain": 0.05,
    "detect": 1.99 * ENCODER_COUNT, "decel": 2.0, "brake_offset": 6.5e-5, "brake_gain": 0.25,
    "brake_time": 0.03, "settled": 2.0, "hold_force": 0.0, "settle_time": 0.3, "preload": 0.8,
    "force_scaling": 1.0, "resettle": 30.0, "track_band": 1e-2, "approach_decel": 5.0,
    "brake_lag": 7.5e-4, "encoder_lead": 1.0, "brake_margin": 2 * ENCODER_COUNT,
    "slip_offset": 3e-5, "kinematic_speed": 1.0, "approach_stop": 1e-4, "ending_speed": 1e-2,
    "slip_speed": 1e-3, "record_speed": 2.5e-2, "first_record_speed": 1e-2, "near_band": 3e-5,
    "near_force": 1.0, "breakaway_cap": 1.4, "cap_below": 2e-3, "handover_decay": 5e-2,
    "peak_record_speed": 1e-2, "peak_below": 3.5e-3, "cap_from": 0.0, "cap_to": 0.0,
    "near_start": 0.0, "near_ceiling": 1.05, "near_ramp": 50.0, "short_near_band": 0.0,
    "short_kinematic_speed": 0.0, "short_standing": 0.0, "ramp_band": 4e-5,
    "far_preload": 0.0, "far_from": 0.0, "far_below": 0.0, "reversal_wait": 0.3,
    "retry_tolerance": 0.0, "ramp_band_steps": 1.0, "ending_after_move": 1.0,
    "slip_decel": 4.0, "slip_decel_from": 5.0, "slip_decel_curves": 1.0,
    "slip_force_raise": 0.0,
}

#: The first settings, chosen by hand on the thesis route: one-count detection, a 20 um brake
#: offset, decel 3 m/s^2, brake gain 0.15 V/N, every push ramped from F_0, unscaled force
#: loops. The studies tuning/fine/, tuning/volume_scaled/ and tuning/from-trace/ used them
#: (preset `first`; their gains files hold them).
FIRST_FINE_SETTINGS = {
    "band": 3e-3, "tolerance": 7.5e-6, "v_rest": 5e-3, "ramp": 400.0, "force_gain": 0.05,
    "detect": 0.99 * ENCODER_COUNT, "decel": 3.0, "brake_offset": 2e-5, "brake_gain": 0.15,
    "brake_time": 0.03, "settled": 2.0, "hold_force": 0.0, "settle_time": 0.3, "preload": 0.0,
    "force_scaling": 0.0, "resettle": 2.0, "track_band": 0.0, "approach_decel": 0.0,
    "brake_lag": 0.0, "encoder_lead": 0.0, "brake_margin": 0.0, "slip_offset": 0.0,
    "kinematic_speed": 0.0, "approach_stop": 0.0, "ending_speed": 0.0, "slip_speed": 0.0,
    "record_speed": 1e-2, "first_record_speed": 1e-2, "near_band": 0.0, "near_force": 1.0,
    "breakaway_cap": 0.0, "cap_below": 0.0, "handover_decay": 0.0, "peak_record_speed": 0.0,
    "peak_below": 0.0, "cap_from": 0.0, "cap_to": 0.0, "near_start": 0.0, "near_ceiling": 0.0,
    "near_ramp": 0.0, "short_near_band": 0.0, "short_kinematic_speed": 0.0,
    "short_standing": 0.0, "ramp_band": 0.0, "far_preload": 0.0, "far_from": 0.0,
    "far_below": 0.0, "reversal_wait": 0.0, "retry_tolerance": 0.0, "ramp_band_steps": 0.0,
    "ending_after_move": 0.0, "slip_decel": 0.0, "slip_decel_from": 0.0,
    "slip_decel_curves": 0.0, "slip_force_raise": 0.0,
}

FineGains = extended_gains(
    "FineGains", __name__, FINE_DEFAULTS,
    "The two-valve gains (`TwoValveGains`) and the fine-positioning settings: `band`, "
    "`tolerance`, `detect`, `brake_offset`, `brake_margin` [m]; `v_rest` [m/s]; `ramp` "
    "[N/s]; `settled`, `hold_force`, `resettle` [N]; `settle_time` [s]; `preload`, "
    "`force_scaling` (fractions); `force_gain` and `brake_gain` [V/N]; `decel` [m/s^2]; "
    "`brake_time` [s]; `track_band` [m]; `approach_decel`, `slip_decel`, `slip_decel_from` "
    "[m/s^2]; `brake_lag` [s]; `encoder_lead` (a fraction); `slip_offset` [m]; "
    "`kinematic_speed` (a fraction); `approach_stop` [m]; `ending_speed`, `slip_speed`, "
    "`record_speed`, "
    "`first_record_speed` [m/s]; `near_band` [m]; `near_force` (a fraction of the last "
    "breakaway force); `breakaway_cap` (a ratio to the measured force); `cap_below` [m]; "
    "`handover_decay` [s]; `peak_record_speed` [m/s]; `peak_below`, `cap_from`, `cap_to` "
    "[m]; `near_start`, `near_ceiling` (fractions of the last slip's measured force); "
    "`near_ramp` [N/s]; `short_near_band` [m]; `short_kinematic_speed` (a fraction); "
    "`short_standing` (1: on, 0: off); `ramp_band` [m]; `far_preload` (a fraction); "
    "`far_from`, `far_below` [m]; `reversal_wait` [s]; `retry_tolerance` [m]; "
    "`ramp_band_steps`, `ending_after_move`, `slip_decel_curves`, `slip_force_raise` (1: on, "
    "0: off) (module docstring).\n\n"
    "    Example (preset `fine universal`: the thesis's two-valve gains and FINE_DEFAULTS):\n\n"
    "    >>> from servopneu_jax.control.presets import preset_gains\n"
    "    >>> gains = preset_gains('fine')\n"
    "    >>> float(gains.K_pos), float(gains.track_band), float(gains.preload)\n"
    "    (35.0, 0.01, 0.8)\n")

MOVE, PUSH, BRAKE, HOLD = 0, 1, 2, 3


def reference_moves(obs):
    """True while the reference moves: a velocity reference, or a set-point that changed this
    sample (a step).

    Example:

    >>> from servopneu_jax.control.observation import Observation
    >>> obs = Observation(x=0.0, p_A=3e5, p_B=3e5, v_hat=0.0, a_hat=0.0, x_ref=0.01,
    ...                   v_ref=0.0, x_ref_prev=0.0)
    >>> bool(reference_moves(obs)), bool(reference_moves(eqx.tree_at(lambda o: o.x_ref_prev,
    ...                                                                obs, 0.01)))
    (True, False)
    """
    return (obs.v_ref != 0.0) | (obs.x_ref != obs.x_ref_prev)


class FineState(eqx.Module):
    """`two_valve` the move controller's state; `mode` (MOVE .. HOLD); `force_target` F_t [N];
    `x_start` the encoder reading at the push's start [m]; `sense` d (+1 / -1);
    `in_mode` how long the current mode has lasted [s] (the brake's time in BRAKE, the hold's
    in HOLD); `still` how long the reference has stood still [s]; `breakaway` B,
    |F_t - F_0| when the last push braked [N]; `x_last` the last sample's encoder reading [m];
    `after_move` whether the pushes finish a move of the two-valve controller (True from
    mode MOVE until pushes follow a moving reference); `slip_acceleration` a, the last slip's
    mean acceleration from rest v^2 / (2 travel) at its brake [m/s^2] (0 before the first);
    `count_age` the time since the encoder last counted the push's way (or since the push
    started) [s]; `count_speed` the speed between counts at the last count [m/s];
    `move_from` the reference where it last started to move [m]; `reference_moved` whether
    the reference moved in the last sample; `handover_offset` d, the move controller's
    reference offset after a hand-over from tracking pushes [m] (0 when off); `slip_force`
    F_s, the measured force |F - F_0| at the brake of the last slip whose acceleration was
    recorded [N] (0 before the first); `set_point` whether the reference is a set-point: it
    last changed by a jump from standing with v_ref = 0 (a step), or has stood since the
    start (False from a sample with a velocity reference on).

    Example:

    >>> state = FineController().init()
    >>> int(state.mode) == MOVE, float(state.breakaway), float(state.slip_acceleration)
    (True, 0.0, 0.0)
    """

    two_valve: TwoValveState
    mode: jnp.ndarray
    force_target: jnp.ndarray
    x_start: jnp.ndarray
    sense: jnp.ndarray
    in_mode: jnp.ndarray
    still: jnp.ndarray
    breakaway: jnp.ndarray
    x_last: jnp.ndarray
    after_move: jnp.ndarray
    slip_acceleration: jnp.ndarray
    count_age: jnp.ndarray
    count_speed: jnp.ndarray
    move_from: jnp.ndarray
    reference_moved: jnp.ndarray
    handover_offset: jnp.ndarray
    slip_force: jnp.ndarray
    set_point: jnp.ndarray

    @property
    def direction(self):
        """+1 forward, -1 backward (the two-valve controller's active pair)."""
        return self.two_valve.direction


class FineController(eqx.Module):
    """**Fields:** `two_valve` the `TwoValveController` of the moves; `cylinder` (A_A, A_B,
    A_h [m^2], p_atm [Pa]: what the controller knows of the cylinder, `observation.CYLINDER`);
    `sample_time` [s].

    Example: at rest 0.5 mm short of a standing reference, fine positioning starts a push
    forward, its force target one ramp step (400 N/s x 1 ms) above F_0 = 0 N:

    >>> from servopneu_jax.control.observation import Observation
    >>> from servopneu_jax.control.presets import preset_gains
    >>> at = lambda x, x_ref, v_ref=0.0: Observation(
    ...     x=x, p_A=3e5, p_B=3e5, v_hat=0.0, a_hat=0.0, x_ref=x_ref, v_ref=v_ref,
    ...     x_ref_prev=x_ref - v_ref * 1e-3)
    >>> controller, gains = FineController(), preset_gains("fine")
    >>> state, _ = controller.step(gains, controller.init(), at(0.0095, 0.01))
    >>> int(state.mode) == PUSH, float(state.sense), round(float(state.force_target), 3)
    (True, 1.0, 0.4)
    """

    two_valve: TwoValveController = TwoValveController()
    cylinder: tuple = CYLINDER
    sample_time: float = eqx.field(static=True, default=1e-3)

    def init(self):
        """The controller state at rest: the two-valve controller's, mode MOVE.

        Example:

        >>> int(FineController().init().mode)
        0
        """
        zero = jnp.asarray(0.0)
        return FineState(two_valve=self.two_valve.init(), mode=jnp.asarray(MOVE),
                         force_target=zero, x_start=zero, sense=jnp.asarray(1.0),
                         in_mode=zero, still=zero, breakaway=zero, x_last=zero,
                         after_move=jnp.asarray(False), slip_acceleration=zero,
                         count_age=zero, count_speed=zero, move_from=zero,
                         reference_moved=jnp.asarray(False), handover_offset=zero,
                         slip_force=zero, set_point=jnp.asarray(True))

    def rest_commands(self):
        """(u_A, u_B) [V] at rest: the two-valve controller's forward equilibrium (Table 2.4).

        Example:

        >>> [float(u) for u in FineController().rest_commands()]
        [4.4, 4.428]
        """
        return self.two_valve.rest_commands()

    def approach(self, move_gains, decel, obs):
        """`obs` with the move controller's error e limited, while the reference stands still,
        to the one whose velocity command K_pos e the piston can stop from at `decel` within
        |e|: sqrt(2 decel |e|) / K_pos (0: no limit).

        Example: 150 mm from a standing reference, K_pos = 35 1/s, 5 m/s^2: the move sees
        sqrt(2 x 5 x 0.15) / 35 = 35 mm:

        >>> from servopneu_jax.control.observation import Observation
        >>> from servopneu_jax.control.presets import preset_gains
        >>> at = lambda x, x_ref, v_ref=0.0: Observation(
        ...     x=x, p_A=3e5, p_B=3e5, v_hat=0.0, a_hat=0.0, x_ref=x_ref, v_ref=v_ref,
        ...     x_ref_prev=x_ref - v_ref * 1e-3)
        >>> from servopneu_jax.control.extended_gains import two_valve_part
        >>> gains = preset_gains("fine")
        >>> seen = FineController().approach(two_valve_part(gains), gains.approach_decel,
        ...                                  at(0.0, 0.15))
        >>> round(float(seen.x_ref), 6)
        0.034993
        """
        magnitude = jnp.maximum(jnp.abs(obs.x_ref - obs.x), 1e-12)  # [m], kept off sqrt(0)
        limit = jnp.sqrt(2.0 * decel * magnitude) / jnp.abs(move_gains.K_pos)
        shift = jnp.where(~reference_moves(obs) & (decel > 0.0) & (limit < magnitude),
                          jnp.sign(obs.x_ref - obs.x) * (limit - magnitude), 0.0)
        return eqx.tree_at(lambda o: (o.x_ref, o.x_ref_prev), obs,
                           (obs.x_ref + shift, obs.x_ref_prev + shift))

    def step(self, gains, state, obs):
        """One sample: returns the new state and the valve commands (u_A, u_B) [V].

        Example: from hold, a reference that starts moving is tracked by pushes while the
        error stays within `track_band` (10 mm); a move that leaves it goes to the two-valve
        controller:

        >>> from servopneu_jax.control.observation import Observation
        >>> from servopneu_jax.control.presets import preset_gains
        >>> at = lambda x, x_ref, v_ref=0.0: Observation(
        ...     x=x, p_A=3e5, p_B=3e5, v_hat=0.0, a_hat=0.0, x_ref=x_ref, v_ref=v_ref,
        ...     x_ref_prev=x_ref - v_ref * 1e-3)
        >>> import dataclasses
        >>> controller, gains = FineController(), preset_gains("fine")
        >>> hold = dataclasses.replace(controller.init(), mode=HOLD)
        >>> [int(controller.step(gains, hold, at(0.0, x_ref, v_ref=0.1))[0].mode)
        ...  for x_ref in (2e-3, 20e-3)]
        [1, 0]
        """
        move_gains = two_valve_part(gains)
        # after a hand-over the move controller follows x_ref - d, d = the error at the
        # hand-over decaying as exp(-t / `handover_decay`), and v_ref - dd/dt = v_ref + d / tau
        decay = jnp.maximum(gains.handover_decay, 1e-9)  # [s], kept off a division by 0
        d = state.handover_offset  # [m]
        handed_over = eqx.tree_at(lambda o: (o.x_ref, o.x_ref_prev, o.v_ref), obs,
                                  (obs.x_ref - d, obs.x_ref_prev - d, obs.v_ref + d / decay))
        two_valve, (u_A_move, u_B_move) = self.two_valve.step(
            move_gains, state.two_valve,
            self.approach(move_gains, gains.approach_decel, handed_over))
        force = measured_pneumatic_force(obs.p_A, obs.p_B, self.cylinder)
        error = obs.x_ref - obs.x
        at_rest = jnp.abs(obs.v_hat) < gains.v_rest
        moving_reference = reference_moves(obs)
        mode, sense, x_start = state.mode, state.sense, state.x_start
        target = state.force_target

        # transitions, on this sample's readings
        still = jnp.where(moving_reference, 0.0, state.still + self.sample_time)
        off_hold = jnp.abs(force - gains.hold_force)  # [N]
        settled = off_hold < gains.settled
        # a move that creeps onto a standing or ending reference is braked where a brake
        # stops it short
        reference_speed = jnp.abs(obs.x_ref - obs.x_ref_prev) / self.sample_time  # [m/s]
        ending = ~moving_reference | (reference_speed < gains.ending_speed)
        ahead = jnp.sign(obs.v_hat) * error  # [m] the error in the direction of motion
        coasting = obs.v_hat**2 / (2.0 * gains.decel)  # [m] a brake's stop at `decel`
        brake_stops_short = (gains.approach_stop > 0.0) & ending & (ahead > 0.0) & (
            ahead >= coasting) & (ahead <= coasting + gains.approach_stop)
        enter = (mode == MOVE) & (jnp.abs(error) < gains.band) & (
            (~moving_reference & (at_rest | (still >= gains.settle_time)))
            | brake_stops_short)
        stop_first = enter & ~at_rest
        onward = jnp.sign(error) == sense  # the next push goes the same way as the last
        resettled = off_hold < jnp.where(onward | moving_reference, gains.resettle, gains.settled)
        # with `reversal_wait` > 0 a push from hold waits for the force that long at most (0:
        # without limit): a hold whose force loop creeps towards F_0 leaves the move short
        waited = (gains.reversal_wait > 0.0) & (state.in_mode >= gains.reversal_wait)
        # a hold on a standing reference is left for an error beyond `retry_tolerance` only
        # (0: `tolerance`): a piston left just inside `tolerance` rests on a count edge, and
        # the bristles' sub-um relaxation flips the reading back out
        retry = jnp.where(moving_reference, gains.tolerance,
                          jnp.maximum(gains.tolerance, gains.retry_tolerance))  # [m]
        start = at_rest & (
            ((mode == HOLD) & (jnp.abs(error) > retry) & (resettled | waited))
            | (enter & (jnp.abs(error) > gains.tolerance)))
        settle = enter & at_rest & (jnp.abs(error) <= gains.tolerance)
        starts_moving = moving_reference & ~state.reference_moved  # it stood the last sample
        move_from = jnp.where(starts_moving, obs.x_ref_prev, state.move_from)  # [m]
        move_length = jnp.abs(obs.x_ref - move_from)  # [m] the move so far

        def shorter_than(limit):  # [m], 0: every move
            return (limit <= 0.0) | (move_length < limit)

        # on a move shorter than `peak_below`, where 1 % is less than a slip's overshoot,
        # `short_near_band` and `short_kinematic_speed` replace `near_band` and
        # `kinematic_speed` (0: not replaced); with `short_standing` only while the reference
        # stands: the move's length is then known, a longer move's first `peak_below` not short
        short_move = shorter_than(gains.peak_below) & (
            (gains.short_standing <= 0.0) | ~moving_reference)
        near_band = jnp.where(short_move & (gains.short_near_band > 0.0), gains.short_near_band,
                              gains.near_band)  # [m]
        kinematic_factor = jnp.where(short_move & (gains.short_kinematic_speed > 0.0),
                                     gains.short_kinematic_speed, gains.kinematic_speed)
        travel = sense * (obs.x - x_start)
        encoder_step = obs.x - state.x_last  # [m] since the last sample
        encoder_speed = encoder_step / self.sample_time  # [m/s]
        # the speed between counts: the counts gained this sample over the time since the
        # encoder last counted the push's way (at least the counts beyond one in this sample)
        gained = sense * encoder_step  # [m]
        counted = gained > 0.5 * ENCODER_COUNT
        age = state.count_age + self.sample_time
        count_speed = jnp.where(counted, jnp.maximum(gained / age, (
            gained - ENCODER_COUNT) / self.sample_time), state.count_speed)  # [m/s]
        slipping = (gains.slip_speed <= 0.0) | (count_speed >= gains.slip_speed)
        measured_speed = sense * obs.v_hat + gains.encoder_lead * jnp.maximum(
            0.0, sense * (encoder_speed - obs.v_hat))  # [m/s]
        # a push accelerates from rest as the last slip did (the payload and the breakaway
        # force repeat): sqrt(2 a travel) does not trail the slip as the measured speed does
        squared = 2.0 * kinematic_factor * state.slip_acceleration * jnp.maximum(travel, 0.0)
        kinematic = jnp.where(squared > 0.0, jnp.sqrt(jnp.where(squared > 0.0, squared, 1.0)),
                              0.0)  # [m/s], kept off the gradient of sqrt at 0
        onward_speed = jnp.where((kinematic_factor > 0.0) & slipping,
                                 jnp.maximum(measured_speed, kinematic), measured_speed)
        start_error = sense * (obs.x_ref - x_start)  # [m] from the push's start
        starts_far = start_error > gains.brake_offset
        with_slip_offset = (gains.slip_offset > 0.0) & starts_far & state.after_move
        offset = jnp.where(with_slip_offset, gains.slip_offset, gains.brake_offset)  # [m]
        # `slip_decel` where the slip on record accelerated at `slip_decel_from` or faster (a
        # light payload: its brakes stop sooner), with `slip_decel_curves` after an S-curve's
        # velocity reference only (not a step's, which near an end stops later)
        decel = jnp.where(
            with_slip_offset & (gains.slip_decel > 0.0)
            & (state.slip_acceleration >= gains.slip_decel_from)
            & ((gains.slip_decel_curves <= 0.0) | ~state.set_point),
            gains.slip_decel, gains.decel)  # [m/s^2]
        stopping = sense * error <= (onward_speed * gains.brake_lag
                                     + onward_speed**2 / (2.0 * decel) + offset)
        # near the target, once the force has reached the last breakaway force B, a count is
        # the slip's start, not the bristles' creep: detected at one count
        at_breakaway = (state.breakaway > 0.0) & (
            jnp.abs(target - gains.hold_force) >= gains.near_force * state.breakaway)
        detect = jnp.where((near_band > 0.0) & (start_error <= near_band)
                           & at_breakaway, 0.99 * ENCODER_COUNT, gains.detect)  # [m]
        slipped = ((travel >= detect) & stopping) | (travel <= -gains.detect)
        arrived = (gains.brake_margin > 0.0) & (travel > 0.0) & (
            sense * error <= gains.brake_margin)
        brake = ((mode == PUSH) & (slipped | arrived)) | stop_first
        stopped = (mode == BRAKE) & (((sense * obs.v_hat <= 0.0) & settled)
                                     | (state.in_mode >= gains.brake_time))

        sense = jnp.where(start, jnp.sign(error), jnp.where(stop_first, jnp.sign(obs.v_hat), sense))
        x_start = jnp.where(start, obs.x, x_start)
        count_age = jnp.where(start | counted, 0.0, age)
        count_speed = jnp.where(start, 0.0, count_speed)
        # an arrival may be one count of creep before the breakaway: B stays the last slip's
        slip_braked = slipped & (mode == PUSH)
        # B is the force target at the slip, and the target leads the measured force (the
        # pressures lag the ramp): on a short move, where 1 % is less than a slip's overshoot,
        # `breakaway_cap` c > 0 keeps B from rising above max(B, c |F - F_0|); with `cap_to`
        # also from `cap_from` to `cap_to`, on the moves the pushes make all the way
        capped = (gains.breakaway_cap > 0.0) & (
            shorter_than(gains.cap_below)
            | ((gains.cap_to > 0.0) & (move_length >= gains.cap_from)
               & (move_length < gains.cap_to)))
        recorded = jnp.abs(target - gains.hold_force)  # [N]
        recorded = jnp.where(capped, jnp.minimum(
            recorded, jnp.maximum(state.breakaway, gains.breakaway_cap * off_hold)), recorded)
        breakaway = jnp.where(slip_braked, recorded, state.breakaway)
        # a slip's mean acceleration from rest, measured once it is faster than creep: from a
        # brake faster than `record_speed`, or than `first_record_speed` while none is recorded;
        # on a short move with `peak_record_speed` from that speed on, keeping the fastest (a
        # slower brake's measured speed trails the slip, and at 2-3 kg a short slip can
        # accelerate twice as fast as the last one recorded)
        peak = (gains.peak_record_speed > 0.0) & shorter_than(gains.peak_below)
        record_from = jnp.where(
            peak, gains.peak_record_speed,
            jnp.where(state.slip_acceleration > 0.0, gains.record_speed,
                      gains.first_record_speed))  # [m/s]
        measured_acceleration = measured_speed**2 / (
            2.0 * jnp.maximum(travel, ENCODER_COUNT))  # [m/s^2]
        slip_recorded = slip_braked & (travel > 0.0) & (measured_speed > record_from)
        slip_acceleration = jnp.where(
            slip_recorded,
            jnp.where(peak, jnp.maximum(measured_acceleration, state.slip_acceleration),
                      measured_acceleration),
            state.slip_acceleration)  # [m/s^2]
        # the measured force at a slip's brake, recorded as its acceleration is (not a creep's)
        # with `slip_force_raise` also at any slip's brake that measures more: a record made
        # as the move controller's force decayed lies below the breakaway
        raised = (gains.slip_force_raise > 0.0) & slip_braked & (travel > 0.0) & (
            off_hold > state.slip_force)
        slip_force = jnp.where(slip_recorded | raised, off_hold, state.slip_force)  # [N]
        # a push starts at F_0 + d preload B; near the target, with `near_start`, at a fraction
        # of the force the last slip was braked at (B, the force target at a slip, ratchets
        # far above it: README.md of tuning/micro_steps, "What B is")
        near_start = (gains.near_start > 0.0) & (near_band > 0.0) & (
            jnp.abs(error) <= near_band) & (slip_force > 0.0)
        # with `far_preload` p > 0, a push that starts more than `far_from` from a standing
        # target, on a move shorter than `far_below`, starts at F_0 + d p B: it reaches the
        # breakaway sooner, so the creep before it is shorter
        far_start = (gains.far_preload > 0.0) & ~moving_reference & (
            jnp.abs(error) > gains.far_from) & shorter_than(gains.far_below)
        start_force = jnp.where(near_start, gains.near_start * slip_force,
                                jnp.where(far_start, gains.far_preload,
                                          gains.preload) * breakaway)  # [N]
        target = jnp.where(brake | settle, gains.hold_force, target)
        target = jnp.where(start, gains.hold_force + jnp.sign(error) * start_force, target)
        mode = jnp.where(start, PUSH, jnp.where(settle | stopped, HOLD,
                                                jnp.where(brake, BRAKE, mode)))
        pushes_keep_up = (mode != MOVE) & (jnp.abs(error) < gains.track_band)
        # pushes that tracked a moving reference (it moved in the last sample too: not a step)
        # hand it over to the move controller, which starts from the piston's position
        hand_over = (state.mode != MOVE) & moving_reference & state.reference_moved & (
            ~pushes_keep_up)
        mode = jnp.where(moving_reference & ~pushes_keep_up, MOVE, mode)
        handover_offset = jnp.where(
            gains.handover_decay > 0.0,
            jnp.where(hand_over, error, d * jnp.exp(-self.sample_time / decay)), 0.0)  # [m]
        target = jnp.where((mode == PUSH) & at_rest,
                           target + sense * gains.ramp * self.sample_time, target)
        # a push that starts within `ramp_band` (0: `near_band`) ramps at `ramp` up to
        # `near_ceiling` F_s, then on at `near_ramp` only: it reaches the breakaway slowly, so
        # that the force loop's lag (35-43 ms) carries it only near_ramp x lag past it (0: off;
        # near_ramp 0: a ceiling)
        # with `ramp_band_steps` only on a set-point reference: an S-curve's pushes track its
        # creeping end, and a slower force rise there leaves the piston behind it
        set_point = jnp.where(obs.v_ref != 0.0, False,
                              jnp.where(starts_moving, True, state.set_point))
        widened = (gains.ramp_band > 0.0) & ((gains.ramp_band_steps <= 0.0) | set_point)
        ramp_band = jnp.where(widened, gains.ramp_band, near_band)  # [m]
        ceiling_push = (mode == PUSH) & (gains.near_ceiling > 0.0) & (slip_force > 0.0) & (
            ramp_band > 0.0) & (sense * (obs.x_ref - x_start) <= ramp_band)
        pushed_before = jnp.where((state.mode == PUSH) & ~start,
                                  sense * (state.force_target - gains.hold_force), 0.0)  # [N]
        ceiling = jnp.maximum(gains.near_ceiling * slip_force,
                              pushed_before + gains.near_ramp * self.sample_time)  # [N]
        target = jnp.where(ceiling_push, gains.hold_force + sense * jnp.minimum(
            sense * (target - gains.hold_force), ceiling), target)
        in_mode = jnp.where(mode == state.mode, state.in_mode, 0.0) + self.sample_time
        # with `ending_after_move` a reference that ends its move (slower than `ending_speed`,
        # not one that starts to move) keeps it: the pushes that take over there finish it
        follows = moving_reference & ((gains.ending_after_move <= 0.0) | ~ending | starts_moving)
        after_move = (mode == MOVE) | (state.after_move & ~follows)

        # commands
        u0_A, u0_B = self.two_valve.rest_commands()
        du = jnp.where(mode == BRAKE, gains.brake_gain, gains.force_gain) * (target - force)
        scale_A, scale_B = (1.0 + gains.force_scaling * (factor - 1.0)
                            for factor in self.two_valve.volume_factors(obs.x))
        u_A = jnp.where(mode == MOVE, u_A_move, saturate(u0_A + scale_A * du))
        u_B = jnp.where(mode == MOVE, u_B_move, saturate(u0_B - scale_B * du))
        # while pushes track a moving reference the move controller's integrators are held (at
        # standstill its freeze zone holds them): integrating, they made the hand-over to the
        # move overshoot
        tracking = moving_reference & (mode != MOVE)
        two_valve = eqx.tree_at(
            lambda tv: (tv.integral_fwd, tv.integral_bwd), two_valve,
            (jnp.where(tracking, state.two_valve.integral_fwd, two_valve.integral_fwd),
             jnp.where(tracking, state.two_valve.integral_bwd, two_valve.integral_bwd)))
        new_state = FineState(two_valve=two_valve, mode=mode, force_target=target,
                              x_start=x_start, sense=sense,
                              in_mode=in_mode, still=still, breakaway=breakaway,
                              x_last=obs.x, after_move=after_move,
                              slip_acceleration=slip_acceleration, count_age=count_age,
                              count_speed=count_speed, move_from=move_from,
                              reference_moved=moving_reference, handover_offset=handover_offset,
                              slip_force=slip_force, set_point=set_point)
        return new_state, (u_A, u_B)

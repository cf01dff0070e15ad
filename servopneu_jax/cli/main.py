"""The `servopneu` command line.

Every command validates its input before any tracing, prints a one-line message and exits
with status 2 on bad input, 3 when a simulation goes non-finite, and never leaves a
half-written output file (outputs are written atomically).
"""

import argparse
import json
import os
import re
import sys

from servopneu_jax.io.errors import SEED_MAX, InputError, check_seed

EXIT_INPUT = 2
EXIT_NUMERICAL = 3
#: the controller kinds and preset names (control/presets.py; listed here so that `--help`
#: needs no JAX import; tests/test_state_feedback.py checks they agree)
CONTROLLER_CHOICES = ("classical", "two-valve", "state-feedback", "scheduled", "decoupled",
                      "fine", "volume-scaled")
PRESET_CHOICES = ("universal", "specific", "tuned", "lqr", "payload", "design", "first")


def _seed(text):
    """argparse type of --seed: an integer in 0..SEED_MAX (`io.errors.check_seed`)."""
    try:
        return check_seed(int(text), "--seed")
    except (ValueError, InputError):
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer in 0..{SEED_MAX}") from None


def _add_params(parser):
    parser.add_argument("--params", metavar="FILE",
                        help="TOML file with any subset of the plant parameters (see `params`)")


def _add_plant(parser):
    parser.add_argument("--plant", action="append", metavar="FIT.json",
                        help="an identification result (`identify friction`/`valve --out`): "
                             "its fitted parameters replace the plant's (on top of --params); "
                             "repeat for a friction and a valve fit")


def _add_mass(parser, default=None):
    parser.add_argument("--mass", type=float, default=default, metavar="KG",
                        help="moving mass (payload) [kg]; default 4 kg")


class UsageError(Exception):
    """A command line argparse refuses (unknown option, missing or malformed value).

    Example:

    >>> try:
    ...     build_parser().parse_args(["simulate", "--mass"])
    ... except UsageError as error:
    ...     print(error)
    servopneu simulate: error: argument --mass: expected one argument (see servopneu simulate --help)
    """


class Parser(argparse.ArgumentParser):
    """argparse, with its errors as one line ("servopneu simulate: error: ...") and exit 2
    through `main`, instead of the usage block and a SystemExit in the middle of a caller.

    Example:

    >>> Parser(prog="servopneu demo").error("unrecognized arguments: --fast")
    Traceback (most recent call last):
    ...
    servopneu_jax.cli.main.UsageError: servopneu demo: error: unrecognized arguments: --fast (see servopneu demo --help)
    """

    def error(self, message):
        """Raise `UsageError` with argparse's message on one line (argparse calls this).

        Example:

        >>> try:
        ...     Parser(prog="servopneu").error("the following arguments are required: command")
        ... except UsageError as error:
        ...     print(error)
        servopneu: error: the following arguments are required: command (see servopneu --help)
        """
        raise UsageError(f"{self.prog}: error: {message} (see {self.prog} --help)")


def build_parser():
    """The argparse parser of every `servopneu` command (no JAX import: `--help` is instant).

    Example:

    >>> args = build_parser().parse_args(["equilibrium", "--uA", "4.4", "--uB", "4.428"])
    >>> args.command, args.uA, args.x, args.json
    ('equilibrium', 4.4, 0.0, False)
    """
    parser = Parser(
        prog="servopneu",
        description="Differentiable simulator of the thesis's two-valve servo-pneumatic system.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    demo = sub.add_parser("demo", help="simulate the thesis system on defaults, print a summary, "
                                       "write servopneu_demo.png")
    demo.add_argument("--out", default="servopneu_demo.png", help="figure path (PNG)")
    _add_params(demo)

    params = sub.add_parser("params", help="write every plant parameter to a TOML file")
    params.add_argument("--out", required=True, metavar="FILE")
    _add_params(params)

    valve = sub.add_parser("valve", help="write the valve characteristic C1, b1, C2, b2 over 0-10 V")
    valve.add_argument("--out", required=True, metavar="FILE")
    valve.add_argument("--step", type=float, default=0.01, metavar="V", help="grid step [V]")
    _add_params(valve)

    equilibrium = sub.add_parser("equilibrium", help="rest state for given valve commands")
    equilibrium.add_argument("--uA", type=float, required=True, metavar="V")
    equilibrium.add_argument("--uB", type=float, required=True, metavar="V")
    equilibrium.add_argument("--x", type=float, default=0.0, metavar="M", help="position [m]")
    _add_mass(equilibrium)
    equilibrium.add_argument("--json", action="store_true", help="print JSON")
    _add_params(equilibrium)

    linearise = sub.add_parser("linearise", help="4th-order linear model at the forward equilibrium")
    linearise.add_argument("--x", type=float, default=0.0, metavar="M", help="position [m]")
    linearise.add_argument("--uA0", type=float, default=4.4, metavar="V",
                           help="equilibrium command of valve A [V] (Table 2.4: 4.4)")
    linearise.add_argument("--uB0", type=float, default=4.428, metavar="V",
                           help="equilibrium command of valve B [V] (Table 2.4: 4.428)")
    _add_mass(linearise)
    linearise.add_argument("--json", action="store_true", help="print JSON")
    linearise.add_argument("--bode", metavar="PNG", help="also write the Bode plots of x/u_A, "
                                                         "v/u_B (G22, eq 2.114), p_A/u_A and "
                                                         "p_B/u_A (G41, eq 2.115)")
    _add_params(linearise)

    simulate = sub.add_parser(
        "simulate", help="closed loop along a route (--route), or open loop of held commands "
                         "(--inputs)")
    source = simulate.add_mutually_exclusive_group(required=True)
    source.add_argument("--route", metavar="NAME|CSV",
                        help="closed loop: a named route (thesis, sweep, random) or a route CSV "
                             "(t_s,xref_m[,vref_m_s])")
    source.add_argument("--inputs", metavar="CSV",
                        help="open loop: commands t_s,uA_V,uB_V, each held until the next time")
    simulate.add_argument("--controller", choices=CONTROLLER_CHOICES,
                          help="closed loop: the controller (default two-valve, or the one "
                               "named in --gains)")
    simulate.add_argument("--preset", choices=PRESET_CHOICES,
                          help="closed loop: the thesis's tuning (default universal)")
    simulate.add_argument("--gains", metavar="JSON", help="closed loop: a gains file")
    simulate.add_argument("--shape", choices=("scurve", "step"), default="scurve",
                          help="closed loop: move shape of a named route")
    simulate.add_argument("--strategy", type=int, choices=(1, 2), default=2,
                          help="two-valve switching strategy (section 3.3.4)")
    simulate.add_argument("--volume-scaling", action="store_true",
                          help="closed loop: the two-valve loops' gains held at their "
                               "mid-stroke values (what the volume-scaled kind does; for "
                               "the scheduled and fine controllers)")
    simulate.add_argument("--ideal-sensors", action="store_true",
                          help="closed loop: exact position and pressures, no noise, no filter")
    simulate.add_argument("--seed", type=_seed, default=0,
                          help="sensor noise (closed loop) or random route seed")
    _add_mass(simulate)
    simulate.add_argument("--x0", type=float, default=0.0, metavar="M",
                          help="open loop: initial position [m]")
    simulate.add_argument("--pA0", type=float, metavar="PA",
                          help="open loop: initial p_A [Pa abs]; default: rest pressure of the "
                               "first command")
    simulate.add_argument("--pB0", type=float, metavar="PA")
    simulate.add_argument("--duration", type=float, metavar="S",
                          help="simulated time [s]; default: the route's or the last command "
                               "time (a route is held at its last set-point when extended)")
    simulate.add_argument("--model", choices=("full", "reduced"), default="full")
    simulate.add_argument("--substeps", type=int, default=10,
                          help="integrator substeps per 1 ms sample")
    simulate.add_argument("--out", required=True, metavar="CSV")
    _add_params(simulate)

    reproduce = sub.add_parser("reproduce", help="the thesis's chapter 4 with both controllers "
                                                 "(and the controllers beyond the thesis "
                                                 "beside them): "
                                                 "DIR/report.md, DIR/metrics.json, figures")
    reproduce.add_argument("--out", required=True, metavar="DIR")
    reproduce.add_argument("--json", action="store_true", help="also print metrics.json")
    reproduce.add_argument("--seed", type=_seed, default=0, help="sensor noise seed")
    reproduce.add_argument("--draws", type=int, default=3, metavar="N",
                           help="noise draws of the two-valve step and S-curve tests, for their "
                                "spread (1: the main run only; default 3)")
    reproduce.add_argument("--beyond", default="all", metavar="KINDS",
                           help="the columns beyond the thesis: 'all' (default), 'none' or a "
                                "comma-separated list of state-feedback, scheduled, decoupled, "
                                "fine, volume-scaled (the thesis's classical and two-valve "
                                "columns are always run)")
    reproduce.add_argument("--model", choices=("full", "reduced"), default="full")
    _add_params(reproduce)

    sweep = sub.add_parser("sweep", help="the closed loop over payloads x start positions x "
                                         "moves: one CSV row per scenario, e_ss heatmaps")
    _add_scenario_options(sweep, "2,4,6,8", "-0.15,0,0.15", "0.005,0.05")
    sweep.add_argument("--figure", metavar="PNG", help="heatmaps (default OUT_ess.png)")
    sweep.add_argument("--json", action="store_true", help="print a JSON summary")
    sweep.add_argument("--out", required=True, metavar="CSV")
    sweep.add_argument("--checkpoint", metavar="FILE",
                       help="finished blocks are saved here and a rerun of the same sweep "
                            "resumes from them (default OUT.checkpoint; removed once OUT is "
                            "written)")

    evaluate = sub.add_parser("evaluate", help="exact metrics of a gains file on a fresh "
                                               "scenario grid (as in sweep), as JSON")
    _add_scenario_options(evaluate, *HELD_OUT_GRID)
    evaluate.add_argument("--json", action="store_true", help="print JSON (default: a summary)")
    evaluate.add_argument("--out", metavar="CSV", help="also write the rows (as sweep does)")

    tune = sub.add_parser("tune", help="tune a controller's gains with optax on a batch of "
                                       "scenarios (config: see tuning/README.md)")
    tune.add_argument("--config", required=True, metavar="TOML")
    tune.add_argument("--out", required=True, metavar="JSON", help="the tuned gains file")
    tune.add_argument("--checkpoint", metavar="FILE",
                      help="checkpoint to write and resume from (default OUT.checkpoint)")
    _add_params(tune)
    _add_plant(tune)

    identify = sub.add_parser("identify", help="fit friction or valve parameters to a recorded "
                                               "trace (see identification/README.md)")
    targets = identify.add_subparsers(dest="target", required=True, metavar="TARGET")
    _add_friction_identification(targets)
    _add_valve_identification(targets)

    bench = sub.add_parser("bench", help="closed-loop throughput (simulated s per s), against "
                                         "SciPy, and the gradient's cost")
    bench.add_argument("--batch", type=int, default=64, help="scenarios in one batch")
    bench.add_argument("--duration", type=float, default=10.0, metavar="S",
                       help="simulated time per scenario [s]")
    _add_dtype(bench)
    bench.add_argument("--repeats", type=int, default=2, help="runs timed; the fastest counts")
    bench.add_argument("--conventional", type=float, default=0.5, metavar="S",
                       help="simulated seconds of the SciPy Radau baseline (0: skip)")
    bench.add_argument("--gradient", action="store_true",
                       help="also time the reverse-mode gradient of a tracking loss")
    bench.add_argument("--gradient-batch", type=int, default=64)
    bench.add_argument("--gradient-duration", type=float, default=10.0, metavar="S")
    bench.add_argument("--json", action="store_true", help="print JSON")
    return parser


def _add_identification_common(parser):
    parser.add_argument("--out", required=True, metavar="JSON", help="the fit's result file")
    parser.add_argument("--report", metavar="DIR", help="also write DIR/report.md and figures")
    parser.add_argument("--json", action="store_true", help="also print the result JSON")
    parser.add_argument("--checkpoint", metavar="FILE",
                        help="trace fits: the solver's state is saved here after every step "
                             "and a rerun of the same fit resumes from it (default "
                             "OUT.checkpoint; removed once OUT is written)")
    parser.add_argument("--initial", metavar="JSON",
                        help="initial guess: {name: value} or an earlier result file")
    parser.add_argument("--window", type=float, metavar="S",
                        help="shooting window length [s]")
    parser.add_argument("--validation-every", type=int, default=4, metavar="N",
                        help="hold out every N-th 1-s block for validation (0: none; default 4)")
    parser.add_argument("--pressure-lowpass-hz", type=float, metavar="HZ",
                        help="first-order low-pass the DAQ applied to the pressures (default: "
                             "the trace's metadata pressure_lowpass_hz, else none)")
    parser.add_argument("--max-relative-stderr", type=float, default=0.1, metavar="R",
                        help="a parameter counts as identified up to this relative standard "
                             "error (default 0.1)")
    parser.add_argument("--max-steps", type=int, default=200,
                        help="Levenberg-Marquardt steps per pass")
    parser.add_argument("--substeps", type=int, default=10, help="integrator steps per sample")
    _add_params(parser)


def _add_friction_identification(targets):
    friction = targets.add_parser(
        "friction", help="friction (and mass, offset) of m a = F - F_friction - offset")
    friction.add_argument("--trace", required=True, metavar="CSV",
                          help="recorded trace (t_s, x_m or x_mm, pressures or F_N, ...)")
    _add_identification_common(friction)
    friction.set_defaults(window=0.01)
    mass = friction.add_mutually_exclusive_group(required=True)
    mass.add_argument("--mass", type=float, metavar="KG", help="the known moving mass [kg]")
    mass.add_argument("--fit-mass", action="store_true", help="fit the moving mass")
    friction.add_argument("--fit-offset", action="store_true",
                          help="fit a constant force offset (on the friction side)")
    friction.add_argument("--model", choices=("lugre", "stribeck", "coulomb-viscous"),
                          default="lugre")
    friction.add_argument("--init", choices=("inverse", "given"), default="inverse",
                          help="static parameters from inverse-model least squares (default) "
                               "or from the given guess (--initial / --params)")
    friction.add_argument("--force-smoothing", type=int, default=3, metavar="N",
                          help="zero-phase local quadratic smoothing of the driving force over "
                               "+-N samples (0: none; default 3)")
    friction.add_argument("--no-held-check", dest="check_held", action="store_false",
                          help="skip the refits with each held parameter halved and doubled")
    friction.add_argument("--encoder-resolution", type=float, metavar="M",
                          help="position quantum [m] (default: metadata encoder_resolution_m, "
                               "else the smallest step in the trace)")


def _add_valve_identification(targets):
    valve = targets.add_parser(
        "valve", help="the valve characteristic C(u) from a trace (chamber mass balance) or "
                      "from the thesis's steady-state tables")
    source = valve.add_mutually_exclusive_group(required=True)
    source.add_argument("--trace", metavar="CSV",
                        help="recorded trace with t_s, x, pA, pB, uA_V, uB_V")
    source.add_argument("--tables", metavar="DIR",
                        help="a calibration folder (config.toml + thesis tables as CSV), "
                             "e.g. identification/valve")
    _add_identification_common(valve)
    valve.set_defaults(window=0.1)
    valve.add_argument("--model", choices=("full", "reduced"), default="full",
                       help="chamber model of the mass balance (default full: energy model)")
    valve.add_argument("--fit", metavar="NAMES",
                       help="comma-separated parameters to fit (default all ten: "
                            "C{1,2}_leak, kappa{1,2}, u{1,2}_edge, C{1,2}_gain, C{1,2}_max)")
    valve.add_argument("--no-held-check", dest="check_held", action="store_false",
                       help="skip the refits with each held parameter halved and doubled")


#: The default held-out grid of `evaluate`: 2-8 kg, the whole usable stroke, 1-150 mm moves
#: both ways (moves that would leave the stroke are mirrored).
HELD_OUT_GRID = ("2:8:5", "-0.185:0.185:9",
                 "0.001,0.003,0.01,0.03,0.1,0.15,-0.001,-0.003,-0.01,-0.03,-0.1,-0.15")


def _add_scenario_options(parser, masses, positions, amplitudes):
    """The scenario grid and the closed loop's options, shared by sweep and evaluate."""
    parser.add_argument("--masses", default=masses, metavar="LIST",
                        help=f"payloads [kg]: a,b,c or start:stop:count (default {masses})")
    parser.add_argument("--positions", default=positions, metavar="LIST",
                        help=f"start positions x0 [m] (default {positions})")
    parser.add_argument("--amplitudes", default=amplitudes, metavar="LIST",
                        help=f"signed moves [m] from x0 and back (default {amplitudes})")
    parser.add_argument("--outside", choices=("mirror", "refuse"), default="mirror",
                        help="a move that would leave the stroke: make it the other way "
                             "(default) or refuse the grid")
    parser.add_argument("--controller", choices=CONTROLLER_CHOICES,
                        help="default two-valve, or the one named in --gains")
    parser.add_argument("--preset", choices=PRESET_CHOICES)
    parser.add_argument("--gains", metavar="JSON", help="a gains file")
    parser.add_argument("--strategy", type=int, choices=(1, 2), default=2,
                        help="two-valve switching strategy (section 3.3.4)")
    parser.add_argument("--volume-scaling", action="store_true",
                        help="the two-valve loops' gains held at their mid-stroke values "
                             "(what the volume-scaled kind does; for the scheduled and fine "
                             "controllers)")
    parser.add_argument("--shape", choices=("scurve", "step"), default="scurve")
    parser.add_argument("--dwell", type=float, default=2.0, metavar="S",
                        help="time from each move to the next and after the last [s]")
    parser.add_argument("--seed", type=_seed, default=0, help="sensor noise seed")
    parser.add_argument("--ideal-sensors", action="store_true")
    parser.add_argument("--model", choices=("full", "reduced"), default="full")
    parser.add_argument("--substeps", type=int, default=10)
    parser.add_argument("--chunk", type=int, default=64, metavar="N",
                        help="scenarios per device per compiled call (memory grows with it)")
    _add_dtype(parser)
    parser.add_argument("--coordinator", metavar="HOST:PORT",
                        help="multi-process run: address of process 0 (jax.distributed)")
    parser.add_argument("--num-processes", type=int, metavar="N")
    parser.add_argument("--process-id", type=int, metavar="I")
    _add_params(parser)
    _add_plant(parser)
    parser.add_argument("--plant-samples", type=int, default=1, metavar="N",
                        help="with --plant: run scenario g on plant g mod N of N plants drawn "
                             "from the fit (plant 0 the fitted one; default 1: only it)")
    parser.add_argument("--unidentified-range", type=float, default=3.0, metavar="R",
                        help="with --plant-samples: a parameter the fit did not identify "
                             "spans value/R..value*R (default 3)")


def _add_dtype(parser):
    parser.add_argument("--dtype", choices=("float64", "float32"), default="float64",
                        help="floating-point precision of the whole run (default float64)")


NEGATIVE_LIST = re.compile(r"^-\.?\d.*[,:]")


def _negative_value(token):
    """A list (-0.15,0,0.15), or a number argparse does not see as one (-5e-3, -inf, -nan)."""
    if NEGATIVE_LIST.match(token):
        return True
    try:
        float(token)
    except ValueError:
        return False
    return token.startswith("-")


def join_negative_lists(argv):
    """`--positions -0.15,0,0.15` as `--positions=-0.15,0,0.15`, `--x -5e-3` as `--x=-5e-3`:
    argparse takes a value that starts with '-' and is not a plain decimal for an option.

    Example:

    >>> join_negative_lists(["sweep", "--positions", "-0.15,0,0.15", "--out", "a.csv"])
    ['sweep', '--positions=-0.15,0,0.15', '--out', 'a.csv']
    """
    joined = []
    for token in argv:
        if joined and joined[-1].startswith("--") and "=" not in joined[-1] \
                and _negative_value(token):
            joined[-1] = f"{joined[-1]}={token}"
        else:
            joined.append(token)
    return joined


def main(argv=None):
    """Entry point of `servopneu`; returns the exit status.

    Example (0 for success; 2 for bad input, its message on stderr, no traceback):

    >>> main(["equilibrium", "--uA", "4.4", "--uB", "4.428"])
    p_A = 2.7549 bar, p_B = 3.0139 bar, T = 293.15 K, x = 0 m; net pneumatic force 1.95 N: friction holds the piston
    0
    >>> main(["equilibrium", "--uA", "12", "--uB", "4.428"])
    2
    """
    parser = build_parser()
    try:
        args = parser.parse_args(join_negative_lists(sys.argv[1:] if argv is None else list(argv)))
    except UsageError as error:
        print(error, file=sys.stderr)
        return EXIT_INPUT
    from servopneu_jax._precision import use_precision
    from servopneu_jax.cli import commands

    use_precision(getattr(args, "dtype", "float64"))
    try:
        return getattr(commands, f"run_{args.command}")(args)
    except InputError as error:
        print(f"servopneu {args.command}: error: {error}", file=sys.stderr)
        return EXIT_INPUT
    except commands.NumericalFailure as error:
        print(f"servopneu {args.command}: numerical failure: {error}", file=sys.stderr)
        return EXIT_NUMERICAL
    except KeyboardInterrupt:
        print(f"servopneu {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as error:  # a bug: say so briefly; SERVOPNEU_DEBUG=1 shows the traceback
        if os.environ.get("SERVOPNEU_DEBUG"):
            raise
        print(f"servopneu {args.command}: internal error: {type(error).__name__}: {error} "
              "(set SERVOPNEU_DEBUG=1 for the traceback)", file=sys.stderr)
        return 1


def print_json(payload):
    """Print `payload` as indented JSON on stdout.

    Example:

    >>> print_json({"holds": True})
    {
      "holds": true
    }
    """
    print(json.dumps(payload, indent=2))


if __name__ == "__main__":
    sys.exit(main())

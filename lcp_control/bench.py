"""``lcp-bench``: the paper's basis-size study, Monte-Carlo studies and sweeps from the command
line.

Defaults reproduce the study on the shipped SCARA: sizes 11 13 15 17 19 × the six scenarios of
the grid {exact, uncertain model} × {Legendre, u_r = 0, conventional}, 10 s each. The scenarios
whose controller uses no basis (no-robust, conventional and their uncertain- twins) are
simulated once and their row repeated on every size, marked ``=`` in the table and
``"shared": true`` in the files (:mod:`lcp_control.study`). ``--sweep`` and the sensing
options run the study at every point of a grid of Setup values (:mod:`lcp_control.sweeps`).

Examples::

    lcp-bench                                 # the paper's table, into ./lcp-bench-results
    lcp-bench --sizes 11:31:2 --scenarios nominal uncertain --jobs 2
    lcp-bench --robot ur5 --basis chebyshev --duration 5 --out ur5 --format csv
    lcp-bench --monte-carlo 1000 --vary mass=20% R=10% payload=0:1 --scenarios nominal --jobs 2
    lcp-bench --dt 2.5e-4 --friction-coulomb 0.46 --friction-static 0.6 --joint-stiffness 43 \
        --monte-carlo 20 --vary friction=30% stiffness=20%
    lcp-bench --sizes 11 --rate 1000 --dt 5e-4 --estimator dirty \
              --current-noise 0,0.01,0.03,0.1 --noise-seed 0:4:lin:5 --jobs 2
    lcp-bench --sizes 11 --sweep gamma=1e3:1e5:log:3 lam=1e-5:1e-3:log:3
    lcp-bench --sizes 11 --path 'waypoints:0.55,0.15,0.37/0.5;0.4,0.3,0.3/0.5@v=0.2,a=1' \
              --duration 4 --sweep path.v=0.1,0.2
    lcp-bench --sizes 11 --path csv:seam.csv --monte-carlo 20 --vary mass=20%
    lcp-bench --sizes 11 --law mylaws:fixed_bound --law-parameter rho=2 --jobs 2
    lcp-bench --sizes 11 --law mylaws:fixed_bound --sweep law.rho=0.5,1,2

A law of your own (:mod:`lcp_control.law_registry`): ``--law NAME`` adds the scenarios NAME
(exact model) and uncertain-NAME to the study, where NAME is an import path
``package.module:Attribute`` or a name registered in the entry-point group ``lcp_control.laws``;
``--scenarios`` takes any ``<model>-NAME`` too. ``--law-parameter KEY=VALUE`` sets
``Setup.law_parameters[KEY]`` (VALUE read as JSON, so ``2`` is an int, ``2.0`` a float,
``true`` a bool, ``[1,2]`` a list, and anything else a string); each law receives the keys its
factory names, and a key no law of the study accepts exits 2. ``--sweep law.KEY=v1,v2`` sweeps
one. A run's file name carries the parameters its law received, so changing one redoes that
law's runs and reuses the others'.

Writes into ``--out``: ``runs/<run>.json`` (each run as its batch finishes), ``results.csv``,
``results.json`` (every parameter and the library versions) and ``results.png``; a Monte-Carlo
study (:mod:`lcp_control.montecarlo`) one row per drawn plant and ``statistics.csv``.
Re-running with the same ``--out`` skips the runs already finished there (``--force`` redoes
them).
Exit status: 0 done, 2 bad arguments, unusable output folder or a law that failed (one line
per law naming its run and error; every finished run is written and reused by a rerun, the
tracebacks are in ``--out``/failures.log), 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TextIO

from tqdm import tqdm

from . import report
from .drive import MODELS
from .exceptions import LcpError, ParameterError
from .files import json_text
from .loading import load_robot
from .paths import path_kind
from .robot import Robot
from .scenarios import SCENARIOS, Setup, arm_setup, scenario_name
from .study import (
    DEFAULT_BATCH,
    StudyPlan,
    parse_sizes,
    plan_monte_carlo,
    plan_study,
    run_study,
    write_best_html,
)
from .sweeps import Sweep, merge, parse_sweep, parse_values
from .variations import VariationSpec

PROG = "lcp-bench"
_DEFAULT = Setup()


def build_parser() -> argparse.ArgumentParser:
    """The command line of ``lcp-bench``."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Basis-size study of the Legendre robust voltage controller "
        "(C_f, IAE, RMS, voltage, feedback and speed per size and scenario), or with "
        "--monte-carlo its robustness over drawn true plants.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--sizes", nargs="+", default=["11:19:2"], metavar="M",
                        help="basis sizes (numbers of terms): whole numbers or inclusive "
                        "ranges start:stop[:step]")
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS), metavar="NAME",
                        help=f"scenarios among {', '.join(SCENARIOS)}, or '<model>-<law>' "
                        "and '<law>' for a law of your own (see --law)")
    parser.add_argument("--law", action="extend", nargs="+", default=[], metavar="NAME",
                        help="add the scenarios NAME and uncertain-NAME: a law by import path "
                        "package.module:Attribute, a factory(nominal, kp, **parameters) "
                        "returning a Controller, or by a name registered in the entry-point "
                        "group lcp_control.laws (repeatable)")
    parser.add_argument("--law-parameter", action="extend", nargs="+", default=[],
                        metavar="KEY=VALUE",
                        help="a parameter of the registered laws (Setup.law_parameters), VALUE "
                        "as JSON (2, 2.0, true, [1,2]) or else a string; each law receives the "
                        "keys its signature names (repeatable; sweep one with --sweep "
                        "law.KEY=...)")
    parser.add_argument("--robot", default=_DEFAULT.robot,
                        help="'scara' (the paper's path), a URDF file or an example-robot-data "
                        "name (a circle about the tip's start)")
    parser.add_argument("--tip", default=None, metavar="FRAME",
                        help="task frame of --robot (default: its end effector)")
    parser.add_argument("--path", default=_DEFAULT.path, metavar="PATH",
                        help="desired path: circle, figure-eight, "
                        "waypoints:X,Y,Z[/DWELL];...@v=SPEED,a=ACCEL (or @T=T1;T2...), "
                        "csv:FILE (rows t,x,y,z) or MODULE:FUNCTION; world frame [m, s] "
                        "(a circle or figure-eight on an arm other than the SCARA: about the "
                        "tip's start)")
    parser.add_argument("--basis", default=_DEFAULT.basis,
                        help="basis of the bound estimate: legendre, chebyshev or fourier")
    parser.add_argument("--duration", type=float, default=_DEFAULT.duration,
                        help="length of each run [s]")
    parser.add_argument("--dt", type=float, default=_DEFAULT.dt, help="RK4 step [s]")
    parser.add_argument("--record-every", type=int, default=_DEFAULT.record_every, metavar="N",
                        help="keep every N-th step's sample in the run files (the metrics use "
                             "every step): a long run fits in memory")
    parser.add_argument("--seed", type=int, default=_DEFAULT.seed,
                        help="seed of the random initial coefficients P̂(0)")
    parser.add_argument("--gamma", type=float, default=_DEFAULT.gamma,
                        help="adaptation gain γ of the Legendre law (eq. 18)")
    parser.add_argument("--lam", type=float, default=_DEFAULT.lam,
                        help="boundary-layer width λ of the robust term (eq. 15)")
    parser.add_argument("--jobs", type=int, default=1, metavar="N",
                        help="simulate in N local processes")
    parser.add_argument("--scheduler", metavar="ADDRESS", default=None,
                        help="send the runs to this Dask distributed scheduler instead "
                        "(needs lcp-control[distributed])")
    parser.add_argument("--out", default="lcp-bench-results", metavar="DIR",
                        help="output folder (runs/, results.csv/json/png)")
    parser.add_argument("--format", choices=("table", "csv", "json"), default="table",
                        help="what to print on stdout")
    parser.add_argument("--force", action="store_true",
                        help="redo finished runs; replace an output folder of other parameters")
    parser.add_argument("--html", action="store_true",
                        help="also write best.html, a meshcat page of the best run")
    parser.add_argument("--ensemble", action="store_true",
                        help="also run every cell with its start moved by 1e-15 … 1e-12 m and "
                             "report a chaotic cell as its median and range")
    parser.add_argument("--batch", type=int, default=DEFAULT_BATCH, metavar="B",
                        help="runs per call of the compiled engine (results do not depend on "
                        "it)")
    mc = parser.add_argument_group(
        "Monte-Carlo robustness",
        "Run each scenario (basis size: the first of --sizes) on N true plants drawn around "
        "the nominal one; the controllers keep the nominal model. Spreads: mass, R, L, k_b, "
        "J_m, B_m, r, v_max as 20% (uniform factor in [0.8, 1.2]) or normal:20% (σ = 0.2, "
        "truncated at 3σ); payload [kg at the tip] as LO:HI or normal:MEAN:SD.")
    mc.add_argument("--monte-carlo", type=int, default=None, metavar="N",
                    help="number of drawn plants")
    mc.add_argument("--vary", nargs="+", default=None, metavar="NAME=SPREAD",
                    help="spreads, e.g. mass=20%% R=10%% k_b=5%% payload=0:1")
    mc.add_argument("--vary-file", default=None, metavar="TOML",
                    help="the spreads from the [vary] table of a TOML file instead")
    mc.add_argument("--draw-seed", type=int, default=0, metavar="S",
                    help="seed of the drawn plants (run i draws from the stream (S, i))")
    sense = parser.add_argument_group(
        "Sensing, digital control and disturbances",
        "Defaults: the paper's exact continuous-time feedback. Options marked LIST take one "
        "value or several (v1,v2,... or LO:HI:lin:N / LO:HI:log:N): several make the study run "
        "at each of them, like --sweep.")
    sense.add_argument("--rate", type=float, default=None, metavar="HZ",
                       help="digital control at this sample rate (zero-order hold); 1/rate "
                       "must be a whole number of --dt steps")
    sense.add_argument("--delay", type=int, default=0, metavar="N",
                       help="computation delay [samples] (needs --rate)")
    sense.add_argument("--estimator", choices=("ideal", "dirty", "difference"),
                       default="ideal", help="how Ẋ and İ_a are obtained for the conventional "
                       "law: the plant's own (ideal), a dirty derivative s/(τs+1) or a finite "
                       "difference at --rate, of the measured X and I_a")
    sense.add_argument("--tau", type=float, default=_DEFAULT.derivative_tau, metavar="S",
                       help="time constant τ of the dirty derivative [s]")
    for flag, unit in (("--current-noise", "A"), ("--position-noise", "m"),
                       ("--joint-noise", "rad")):
        sense.add_argument(flag, default=None, metavar="LIST",
                           help=f"σ of white measurement noise per sample [{unit}]")
    sense.add_argument("--noise-seed", default=None, metavar="LIST",
                       help="seed(s) of the noise realisation, the same for every controller")
    sense.add_argument("--encoder-counts", type=int, default=None, metavar="N",
                       help="quantise q: encoder counts per revolution (per metre if prismatic)")
    sense.add_argument("--adc-bits", type=int, default=None, metavar="N",
                       help="quantise I_a: ADC bits over ±--adc-range")
    sense.add_argument("--adc-range", type=float, default=_DEFAULT.adc_range, metavar="A",
                       help="full scale of the current ADC [A]")
    sense.add_argument("--current-bandwidth", type=float, default=None, metavar="HZ",
                       help="first-order bandwidth of the current sensors [Hz]")
    sense.add_argument("--disturbance", default=None, metavar="PHI",
                       help="φ(t) of eq. (4) on every motor: step:A@T, sine:A:F, "
                       "noise:RMS:BAND[:SEED], joined by + (volts, seconds, Hz)")
    sense.add_argument("--disturbance-bound", type=float, default=None, metavar="V",
                       help="bound φ̄ stated to the conventional law (default: the true max "
                       "‖φ(t)‖ of the run)")
    sense.add_argument("--bound-norm", default="frobenius", choices=("frobenius", "spectral"),
                       help="norm of the model-error matrix in the conventional law's eq. (8)")
    sense.add_argument("--payload", type=float, default=0.0, metavar="KG",
                       help="point mass the tip picks up at --payload-time")
    sense.add_argument("--payload-time", type=float, default=0.0, metavar="S",
                       help="when the payload is picked up [s]")
    drive = parser.add_argument_group(
        "drive", "joint friction and a flexible gear (lcp_control.drive), every value on the "
        "motor side of the gear, the same for every joint")
    for flag, field, metavar, text in _DRIVE_OPTIONS:
        drive.add_argument(flag, type=float, default=getattr(_DEFAULT, field), metavar=metavar,
                           help=text)
    drive.add_argument("--friction-side", choices=("joint", "motor"),
                       default=_DEFAULT.friction_side,
                       help="the velocity friction acts on with a flexible gear")
    drive.add_argument("--friction-model", choices=MODELS, default=_DEFAULT.friction_model,
                       help="tanh: the sign regularised on v_ε, no state (a joint held below "
                       "F_s creeps); lugre: a bristle state per joint (it sticks), "
                       "σ0 = F_s/z_s")
    drive.add_argument("--motor-encoder", action="store_true",
                       help="measure q on the motor side (θ) of the flexible gear")
    drive.add_argument("--no-urdf-dynamics", action="store_true",
                       help="drop the URDF's <dynamics damping friction>")
    parser.add_argument("--sweep", nargs="+", default=None, metavar="FIELD=VALUES",
                        help="run the study at every combination of these Setup fields' "
                        "values: FIELD=v1,v2 or FIELD=LO:HI:lin:N or LO:HI:log:N")
    return parser


#: The drive's number options: (flag, Setup field, metavar, help).
_DRIVE_OPTIONS = (
    ("--friction-coulomb", "friction_coulomb", "NM", "Coulomb friction F_c [N·m]"),
    ("--friction-static", "friction_static", "NM", "static friction F_s [N·m] (default F_c)"),
    ("--friction-viscous", "friction_viscous", "NMS", "viscous friction F_v [N·m·s/rad] "
     "beyond B_m"),
    ("--stribeck-velocity", "stribeck_velocity", "RAD_S", "Stribeck velocity v_s [rad/s]"),
    ("--friction-smoothing", "friction_smoothing", "RAD_S", "tanh's velocity scale v_ε [rad/s]"),
    ("--joint-stiffness", "joint_stiffness", "NM_RAD", "gear stiffness K [N·m/rad] (default: "
     "rigid joints)"),
    ("--spring-damping", "spring_damping", "NMS", "gear damping D [N·m·s/rad]"),
    ("--backlash", "backlash", "RAD", "backlash b [rad], the dead zone's width"),
    ("--backlash-corner", "backlash_corner", "FRACTION", "width of the dead zone's rounded "
     "corners, a fraction of b (0: sharp)"),
    ("--friction-presliding", "friction_presliding", "RAD", "LuGre's presliding displacement "
     "z_s [rad]: bristle stiffness σ0 = F_s/z_s"),
    ("--bristle-damping", "bristle_damping", "NMS", "LuGre's bristle damping σ1 [N·m·s/rad]"),
)


#: CLI options that take a LIST, and their Setup fields.
_LISTS = (("current_noise", "current_noise"), ("position_noise", "position_noise"),
          ("joint_noise", "joint_noise"), ("noise_seed", "noise_seed"))


def sweep_from_args(args: argparse.Namespace) -> tuple[dict, Sweep]:
    """Single values of the LIST options (Setup changes) and the sweep they and ``--sweep``
    make."""
    changes, sweep = {}, []
    for option, field in _LISTS:
        text = getattr(args, option)
        if text is None:
            continue
        values = parse_values(field, text, option="--" + option.replace("_", "-"))
        if len(values) == 1:
            changes[field] = values[0]
        else:
            sweep.append((field, values))
    given = parse_sweep(args.sweep) if args.sweep else ()
    return changes, merge(tuple(sweep), given)


def setup_from_args(args: argparse.Namespace, robot: Robot) -> Setup:
    """The study's base :class:`Setup` from parsed arguments and the robot they name.

    The SCARA keeps the paper's setup; any other arm gets
    :func:`~lcp_control.scenarios.arm_setup` (a circle about the tip's start from a ready
    pose, geared motors; a path in world coordinates starts where inverse kinematics from that
    pose puts the tip on it), with ``robot`` kept as given (a name or a URDF path).
    """
    if args.jobs < 1:
        raise ParameterError(f"--jobs {args.jobs}: expected at least 1 process")
    changes: dict = {"path": args.path, "basis": args.basis, "duration": args.duration,
                     "dt": args.dt,
                     "record_every": args.record_every,
                     "seed": args.seed, "gamma": args.gamma, "lam": args.lam,
                     "rate": args.rate, "delay": args.delay, "estimator": args.estimator,
                     "derivative_tau": args.tau, "encoder_counts": args.encoder_counts,
                     "adc_bits": args.adc_bits, "adc_range": args.adc_range,
                     "current_bandwidth": args.current_bandwidth,
                     "disturbance": args.disturbance, "disturbance_bound": args.disturbance_bound,
                     "bound_norm": args.bound_norm,
                     "payload": args.payload, "payload_time": args.payload_time,
                     **{field: getattr(args, field) for _, field, _, _ in _DRIVE_OPTIONS},
                     "friction_side": args.friction_side, "motor_encoder": args.motor_encoder,
                     "friction_model": args.friction_model,
                     "urdf_dynamics": not args.no_urdf_dynamics,
                     "law_parameters": parse_law_parameters(args.law_parameter),
                     **sweep_from_args(args)[0]}
    if args.robot == "scara":
        return _DEFAULT.replace(**changes)
    return arm_setup(robot, **changes).replace(robot=args.robot)


def parse_law_parameters(tokens: Sequence[str]) -> dict[str, object]:
    """``KEY=VALUE`` tokens of ``--law-parameter`` → ``Setup.law_parameters``: VALUE read as
    JSON (``2`` int, ``2.0`` float, ``true``, ``[1, 2]``), else kept as the string; a KEY given
    twice or not an identifier is refused."""
    parameters: dict[str, object] = {}
    for token in tokens:
        key, sep, text = str(token).partition("=")
        if not sep or not key.isidentifier():
            raise ParameterError(f"--law-parameter {token!r}: expected KEY=VALUE with KEY a "
                                 f"parameter name, e.g. rho=2.0")
        if key in parameters:
            raise ParameterError(f"--law-parameter {key}: given twice")
        try:
            parameters[key] = json.loads(text)
        except ValueError:
            parameters[key] = text
    return parameters


def _scenarios(words: Sequence[str], laws: Sequence[str] = ()) -> list[str]:
    """The scenarios of ``--scenarios`` (spaces or commas), then those ``--law`` adds: each law
    on the exact and on the uncertain model."""
    given = [w for word in words for w in word.replace(",", " ").split()]
    added = [scenario_name(model, law) for law in laws for model in ("exact", "uncertain")]
    return list(dict.fromkeys([*given, *added]))


def _plan(args: argparse.Namespace, setup: Setup, robot: Robot) -> StudyPlan:
    """The size study, or with ``--monte-carlo`` the Monte-Carlo study, of the arguments."""
    sizes = parse_sizes(args.sizes)
    scenarios = _scenarios(args.scenarios, args.law)
    sweep = sweep_from_args(args)[1]
    if args.monte_carlo is None:
        if args.vary is not None or args.vary_file is not None:
            raise ParameterError("--vary and --vary-file need --monte-carlo N")
        return plan_study(setup, sizes, scenarios, robot=robot, sweep=sweep)
    if sweep:
        raise ParameterError("--monte-carlo runs at one setup: give single values, not a "
                             "sweep")
    if (args.vary is None) == (args.vary_file is None):
        raise ParameterError("--monte-carlo needs the spreads: --vary NAME=SPREAD ... or "
                             "--vary-file FILE (one of them)")
    variation = (VariationSpec.parse(args.vary) if args.vary is not None
                 else VariationSpec.from_toml(args.vary_file))
    return plan_monte_carlo(setup.replace(terms=sizes[0]), scenarios, args.monte_carlo,
                            variation, seed=args.draw_seed, robot=robot)


# --- output ---------------------------------------------------------------------------------------
class Progress:
    """A :mod:`tqdm` bar of the study's runs on ``stream``; silent when ``stream`` is not a
    terminal. Called as :func:`~lcp_control.study.run_study`'s ``progress``."""

    def __init__(self, stream: TextIO | None = None) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.bar: tqdm | None = None

    def __call__(self, done: int, total: int, row: dict | None) -> None:
        if self.bar is None:
            # disable=None: off when the stream is not a TTY (a pipe, a file, CI)
            self.bar = tqdm(total=total, initial=done, desc=PROG, unit="run", file=self.stream,
                            disable=None, dynamic_ncols=True)
            if done:
                self.bar.set_postfix_str(f"{done} finished runs reused")
        if row is not None:
            self.bar.update(done - self.bar.n)
            self.bar.set_postfix_str(f"{row['key']}  C_f {row['C_f_mm']:.4f} mm")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _import_from_here(imports: bool) -> None:
    """When the arguments name something by import path (``imports``: ``--path
    MODULE:FUNCTION``, ``--law MODULE:ATTRIBUTE``), let it come from a module of the current
    folder, as ``python -m`` would (the ``lcp-bench`` script's own folder is first on
    ``sys.path`` instead); the folder goes last, so it shadows no installed module. Worker
    processes inherit ``sys.path``."""
    if imports and os.getcwd() not in sys.path and "" not in sys.path:
        sys.path.append(os.getcwd())


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``lcp-bench``; return the exit status (2 on bad arguments, as argparse does)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    progress = Progress(sys.stderr)
    try:
        _import_from_here(path_kind(args.path) == "function"
                          or any(":" in name for name in (*args.law, *args.scenarios)))
        robot = load_robot(args.robot, args.tip)
        setup = setup_from_args(args, robot)
        plan = _plan(args, setup, robot)
        command = [PROG, *(sys.argv[1:] if argv is None else argv)]
        result = run_study(plan, args.out, jobs=args.jobs, scheduler=args.scheduler,
                           force=args.force, progress=progress, command=command,
                           batch=args.batch, ensemble=args.ensemble)
        progress.close()
        if args.html:
            page = write_best_html(result, Path(args.out) / "best.html")
            print(f"{PROG}: wrote {page}" if page else f"{PROG}: no finite run, no best.html",
                  file=sys.stderr)
    except LcpError as exc:  # one line each: a LawFailedError has one per failed law
        progress.close()
        for line in str(exc).splitlines() or [""]:
            print(f"{PROG}: error: {line}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        progress.close()
        print(f"{PROG}: interrupted; finished runs are kept in {args.out}/runs and are "
              f"skipped when the same command runs again", file=sys.stderr)
        return 130
    if args.format == "table" and result.monte_carlo is not None:
        print(report.statistics_table(result.monte_carlo["statistics"]))
        print(f"{result.simulated} runs simulated, {result.reused} reused, "
              f"{result.wall_s:.1f} s; one row per run in {args.out}/results.csv")
    elif args.format == "table":
        print(report.study_table(result))
    elif args.format == "csv":
        sys.stdout.write(result.to_csv())
    else:
        sys.stdout.write(json_text(result.to_json(command)))
    return 0


if __name__ == "__main__":
    sys.exit(main())

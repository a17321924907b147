"""``lcp-bench``: studies of an experiment from the command line: the paper's basis-size
study, Monte-Carlo studies and sweeps.

Defaults reproduce the study on the shipped SCARA: sizes 11 13 15 17 19 × the six scenarios of
the grid {exact, uncertain model} × {Legendre, u_r = 0, conventional}, 10 s each. The scenarios
whose controller uses no basis (no-robust, conventional and their uncertain- twins) are
simulated once and their row repeated on every size, marked ``=`` in the table and
``"shared": true`` in the files (:mod:`lcp_control.study`).

Every field of the experiment (:mod:`lcp_control.experiment.definition`) has a dotted name, which
the three options share: ``--set FIELD=VALUE`` sets it, ``--sweep FIELD=VALUES`` runs the study at
each value (:mod:`lcp_control.study.sweeps`), and the experiment file holds it; ``lcp-bench keys``
lists them with their units, ``lcp-bench schema`` prints the file's JSON Schema.

Examples::

    lcp-bench                                 # the paper's table, into ./lcp-bench-results
    lcp-bench run experiment.toml             # the experiment of a file (or its [study])
    lcp-bench run results/experiment.toml     # a study again, from its folder
    lcp-bench --keep-series --out results     # with each run's time series and figure
    lcp-bench plot results                    # its figures again, without simulating
    lcp-bench --sizes 11:31:2 --scenarios nominal uncertain --jobs 2
    lcp-bench --robot ur5 --set law.basis=chebyshev --duration 5 --out ur5 --format csv
    lcp-bench --monte-carlo 1000 --vary mass=20% R=10% payload=0:1 --scenarios nominal --jobs 2
    lcp-bench --dt 2.5e-4 --set plant.drive.friction.coulomb=0.46 \
        --set plant.drive.friction.static=0.6 --set plant.drive.friction.side=motor \
        --set plant.drive.flexibility.stiffness=43 --monte-carlo 20 \
        --vary friction=30% stiffness=20%
    lcp-bench --sizes 11 --set sampling.rate=1000 --dt 5e-4 --set sensing.estimator=dirty \
              --sweep sensing.i.noise=0,0.01,0.03,0.1 --sweep sensing.seed=0:4:lin:5 --jobs 2
    lcp-bench --sizes 11 --sweep law.gamma=1e3:1e5:log:3 --sweep law.lam=1e-5:1e-3:log:3
    lcp-bench --sizes 11 --set path.shape='waypoints:0.55,0.15,0.37/0.5;0.4,0.3,0.3/0.5@v=0.2,a=1' \
              --duration 4 --sweep path.shape.v=0.1,0.2
    lcp-bench --sizes 11 --law mylaws:fixed_bound --set law.rho=2 --jobs 2
    lcp-bench --sizes 11 --law mylaws:fixed_bound --sweep law.rho=0.5,1,2

A law of your own (:mod:`lcp_control.control.registry`): ``--law NAME`` adds the scenarios NAME
(exact model) and uncertain-NAME to the study, where NAME is an import path
``package.module:Attribute`` or a name registered in the entry-point group ``lcp_control.laws``;
``--scenarios`` takes any ``<model>-NAME`` too. ``--set law.KEY=VALUE`` sets its parameter
``law.parameters.KEY`` (VALUE read as TOML, so ``2`` is an int, ``2.0`` a float, ``true`` a
bool, ``[1,2]`` a list, and anything else a string); each law receives the keys its factory
names, and a key no law of the study accepts exits 2. A run's file name carries the parameters
its law received, so changing one redoes that law's runs and reuses the others'.

Writes into ``--out``: ``experiment.toml`` (the experiment and the study's design),
``runs/<run>.json`` (each run as its batch finishes), ``results.csv``, ``results.json`` (every
parameter and the library versions) and ``results.png``; a Monte-Carlo study
(:mod:`lcp_control.study.montecarlo`) one row per drawn plant and ``statistics.csv``. Re-running
with the same ``--out`` skips the runs already finished there (``--force`` redoes them).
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
from typing import Any, TextIO

from tqdm import tqdm

from lcp_control.core import typed
from lcp_control.core.changes_text import parse_changes, parse_value  # noqa: F401 (re-exported)
from lcp_control.core.exceptions import LcpError, ParameterError
from lcp_control.core.files import json_text
from lcp_control.experiment.definition import Experiment, field_unit
from lcp_control.experiment.scenarios import SCENARIOS, arm_experiment, scenario_name
from lcp_control.model.loading import load_robot
from lcp_control.model.robot import Robot
from lcp_control.model.variations import VariationSpec
from lcp_control.paths import path_kind
from lcp_control.study import (
    DEFAULT_BATCH,
    parse_sizes,
    report,
    run_study,
    write_best_html,
)
from lcp_control.study.design import StudyDesign, file_schema, plan_of, read_design
from lcp_control.study.plan import DEFAULT_TERMS
from lcp_control.study.sweeps import check_varied_fields, parse_sweep

PROG = "lcp-bench"
#: The short options, each a dotted field of the experiment.
SHORT = {"duration": "sim.duration", "dt": "sim.dt"}


def keys_text() -> str:
    """Every dotted field of the experiment with its type and unit, one per line."""
    lines = []
    for name, info in typed.leaves(Experiment):
        unit = f" [{field_unit(name)}]" if info.unit else ""
        lines.append(f"  {name}{unit}: {typed.describe_type(info.type)}")
    lines.append("  law.NAME: a parameter of the law (law.parameters.NAME), e.g. law.gamma "
                 "[V²/m²], law.lam [m²/s], law.beta [1/s], law.terms, law.basis")
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    """The command line of ``lcp-bench``."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Studies of an experiment: the basis-size study of the Legendre robust "
        "voltage controller (C_f, IAE, RMS, voltage, feedback and speed per size and "
        "scenario), sweeps of any field, or with --monte-carlo its robustness over drawn true "
        "plants. 'lcp-bench run FILE' runs the experiment of a TOML file; 'lcp-bench keys' "
        "lists the fields, 'lcp-bench schema' prints the file's JSON Schema; 'lcp-bench score' and "
        "'lcp-bench leaderboard' score laws under a protocol (their --help).",
        epilog="Fields of the experiment (--set, --sweep, the file):\n" + keys_text(),
        formatter_class=_Formatter,
    )
    parser.add_argument("--sizes", nargs="+", default=None, metavar="M",
                        help="basis sizes (numbers of terms): whole numbers or inclusive "
                        "ranges start:stop[:step] (default 11:19:2)")
    parser.add_argument("--scenarios", nargs="+", default=None, metavar="NAME",
                        help=f"scenarios among {', '.join(SCENARIOS)}, or '<model>-<law>' "
                        "and '<law>' for a law of your own (see --law; default: the six)")
    parser.add_argument("--law", action="extend", nargs="+", default=[], metavar="NAME",
                        help="add the scenarios NAME and uncertain-NAME: a law by import path "
                        "package.module:Attribute, a factory(nominal, kp, **parameters) "
                        "returning a Law, or by a name registered in the entry-point "
                        "group lcp_control.laws (repeatable)")
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                        dest="changes",
                        help="set a field of the experiment by its dotted name, VALUE as TOML "
                        "(0.05, true, 'text' or text, [1, 2], none); repeatable")
    parser.add_argument("--robot", default=None,
                        help="robot.source: 'scara' (the paper's path), a URDF file or an "
                        "example-robot-data name (a circle about the tip's start)")
    parser.add_argument("--tip", default=None, metavar="FRAME",
                        help="robot.tip: task frame of --robot (default: its end effector)")
    parser.add_argument("--duration", type=float, default=None,
                        help="sim.duration: length of each run [s] (default 10)")
    parser.add_argument("--dt", type=float, default=None,
                        help="sim.dt: RK4 step [s] (default 0.002)")
    parser.add_argument("--sweep", action="extend", nargs="+", default=None,
                        metavar="FIELD=VALUES",
                        help="run the study at every combination of these fields' values: "
                        "FIELD=v1,v2 or FIELD=LO:HI:lin:N or LO:HI:log:N")
    parser.add_argument("--jobs", type=int, default=1, metavar="N",
                        help="simulate in N local processes")
    parser.add_argument("--scheduler", metavar="ADDRESS", default=None,
                        help="send the runs to this Dask distributed scheduler instead "
                        "(needs lcp-control[distributed])")
    parser.add_argument("--out", default="lcp-bench-results", metavar="DIR",
                        help="output folder (experiment.toml, runs/, results.csv/json/png)")
    parser.add_argument("--format", choices=("table", "csv", "json"), default="table",
                        help="what to print on stdout")
    parser.add_argument("--force", action="store_true",
                        help="redo finished runs; replace an output folder of other parameters")
    parser.add_argument("--html", action="store_true",
                        help="also write best.html, a meshcat page of the best run")
    parser.add_argument("--keep-series", action="store_true",
                        help="keep each run's time series (series/<run>.h5) and its overview "
                        "figure (figures/<run>.png) beside its row; lcp-bench plot FOLDER "
                        "redraws the figures from them")
    parser.add_argument("--ensemble", action="store_true", default=None,
                        help="also run every cell with its start moved by 1e-15 … 1e-12 m and "
                             "report a chaotic cell as its median and range")
    parser.add_argument("--batch", type=int, default=DEFAULT_BATCH, metavar="B",
                        help="runs per call of the compiled engine (results do not depend on "
                        "it)")
    mc = parser.add_argument_group(
        "Monte-Carlo robustness",
        "Run each scenario (basis size: the first of --sizes) on N true plants drawn around "
        "the nominal one; the controllers keep the nominal model. Spreads: mass, R, L, k_b, "
        "J_m, B_m, r, v_max, friction, stiffness, backlash as 20% (uniform factor in "
        "[0.8, 1.2]) or normal:20% (σ = 0.2, truncated at 3σ); payload [kg at the tip] as "
        "LO:HI or normal:MEAN:SD.")
    mc.add_argument("--monte-carlo", type=int, default=None, metavar="N",
                    help="number of drawn plants")
    mc.add_argument("--vary", nargs="+", default=None, metavar="NAME=SPREAD",
                    help="spreads, e.g. mass=20%% R=10%% k_b=5%% payload=0:1")
    mc.add_argument("--vary-file", default=None, metavar="TOML",
                    help="the spreads from the [vary] table of a TOML file instead")
    mc.add_argument("--draw-seed", type=int, default=None, metavar="S",
                    help="seed of the drawn plants (run i draws from the stream (S, i))")
    return parser


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Keeps the epilog's list of fields as written."""


def experiment_from_args(args: argparse.Namespace, robot: Robot,
                         base: Experiment | None = None) -> Experiment:
    """The study's base experiment: ``base`` (a file's) or the default one, with the short
    options and ``--set`` applied.

    Without a file, the SCARA keeps the paper's experiment; any other arm gets
    :func:`~lcp_control.experiment.scenarios.arm_experiment` (a circle about the tip's start from
    a ready pose, geared motors; a path in world coordinates starts where inverse kinematics from
    that
    pose puts the tip on it), with ``robot.source`` kept as given (a name or a URDF path).
    """
    if args.jobs < 1:
        raise ParameterError(f"--jobs {args.jobs}: expected at least 1 process")
    changes = {SHORT[k]: getattr(args, k) for k in SHORT if getattr(args, k) is not None}
    changes.update(parse_changes(args.changes))
    if base is not None:
        return base.replace(changes)
    source = args.robot or changes.get("robot.source", "scara")
    if source == "scara":
        return Experiment().replace(changes)
    placed = {k: v for k, v in changes.items() if not k.startswith("robot.")}
    experiment = arm_experiment(robot, changes=placed)
    return experiment.replace({"robot.source": source, "robot.tip": args.tip,
                               **{k: v for k, v in changes.items() if k.startswith("robot.")}})


def _scenarios(words: Sequence[str], laws: Sequence[str] = ()) -> list[str]:
    """The scenarios of ``--scenarios`` (spaces or commas), then those ``--law`` adds: each law
    on the exact and on the uncertain model."""
    given = [w for word in words for w in word.replace(",", " ").split()]
    added = [scenario_name(model, law) for law in laws for model in ("exact", "uncertain")]
    return list(dict.fromkeys([*given, *added]))


def _design(args: argparse.Namespace, design: StudyDesign | None) -> StudyDesign:
    """The study's design: the file's, or the defaults, with the options given applied."""
    design = design or StudyDesign()
    changes: dict[str, Any] = {}
    if args.sizes is not None:
        changes["sizes"] = parse_sizes(args.sizes)
    if args.scenarios is not None or args.law:
        words = args.scenarios if args.scenarios is not None else list(design.scenarios)
        changes["scenarios"] = tuple(_scenarios(words, args.law))
    if args.sweep:
        changes["sweep"] = {**design.sweep, **dict(parse_sweep(args.sweep))}
    if args.monte_carlo is not None:
        if isinstance(args.monte_carlo, bool) or args.monte_carlo < 1:
            raise ParameterError(f"--monte-carlo {args.monte_carlo!r}: expected a whole number "
                                 f"of runs N ≥ 1")
        changes["plants"] = args.monte_carlo
    if args.vary is not None or args.vary_file is not None:
        if (args.vary is None) == (args.vary_file is None):
            raise ParameterError("give the spreads once: --vary NAME=SPREAD ... or "
                                 "--vary-file FILE")
        spec = (VariationSpec.parse(args.vary) if args.vary is not None
                else VariationSpec.from_toml(args.vary_file))
        check_varied_fields(spec)
        changes["vary"] = spec.to_dict()
    if args.draw_seed is not None:
        changes["draw_seed"] = args.draw_seed
    if args.ensemble is not None:
        changes["ensemble"] = bool(args.ensemble)
    data = {**typed.to_data(design), **typed.to_data(changes)}
    return typed.build(StudyDesign, data, "study")


def _special(argv: Sequence[str]) -> int | None:
    """``lcp-bench keys`` and ``lcp-bench schema``: print and return 0; ``lcp-bench score`` and
    ``lcp-bench leaderboard``: the scorecard's (:mod:`lcp_control.scorecard`); None otherwise."""
    if list(argv[:1]) in (["score"], ["leaderboard"]):
        from lcp_control.cli.score import main as scorecard_main

        return scorecard_main(argv)
    if list(argv[:1]) == ["keys"]:
        print(keys_text())
        return 0
    if list(argv[:1]) == ["plot"]:
        if len(argv) != 2:
            print(f"{PROG}: error: plot needs a study folder: lcp-bench plot FOLDER",
                  file=sys.stderr)
            return 2
        from lcp_control.study.replot import replot

        try:
            written = replot(argv[1])
        except LcpError as exc:
            print(f"{PROG}: error: {exc}", file=sys.stderr)
            return 2
        print(f"{PROG}: redrew {len(written)} figures in {argv[1]} (nothing simulated)")
        return 0
    if list(argv[:1]) == ["schema"]:
        sys.stdout.write(json.dumps(file_schema(), indent=2, ensure_ascii=False) + "\n")
        return 0
    return None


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
    argv = list(sys.argv[1:] if argv is None else argv)
    special = _special(argv)
    if special is not None:
        return special
    source = None
    if argv[:1] == ["run"]:
        if len(argv) < 2 or argv[1].startswith("-"):
            print(f"{PROG}: error: run needs an experiment file: lcp-bench run FILE "
                  f"[options]", file=sys.stderr)
            return 2
        source, argv = argv[1], argv[2:]
    parser = build_parser()
    args = parser.parse_args(argv)
    progress = Progress(sys.stderr)
    try:
        base, design = read_design(source) if source is not None else (None, None)
        if base is not None and design is None:  # a file without [study]: its own run
            design = StudyDesign(scenarios=(base.scenario.name,),
                                 sizes=(int(base.law.parameters.get("terms", DEFAULT_TERMS)),))
        if args.robot is not None or args.tip is not None:
            if base is not None:
                base = base.replace({"robot.source": args.robot or base.robot.source,
                                     "robot.tip": args.tip})
        spec = base.robot if base is not None else None
        given = parse_changes(args.changes)
        name = args.robot or given.get("robot.source") or (spec.source if spec else "scara")
        tip = args.tip if args.tip is not None else given.get(
            "robot.tip", spec.tip if spec else None)
        design = _design(args, design)
        shape = (base.path.shape if base is not None else "circle")
        _import_from_here(path_kind(shape) == "function" or any(
            ":" in word for word in (*design.scenarios, *map(str, args.changes))))
        robot = load_robot(name, tip)
        experiment = experiment_from_args(args, robot, base)
        both = sorted(set(parse_changes(args.changes)) & set(design.sweep))
        if both:
            raise ParameterError(f"{', '.join(both)}: given by --set and swept too; give one")
        _import_from_here(path_kind(experiment.path.shape) == "function")
        plan = plan_of(design, experiment, robot)
        command = [PROG, *argv] if source is None else [PROG, "run", source, *argv]
        result = run_study(plan, args.out, jobs=args.jobs, scheduler=args.scheduler,
                           force=args.force, progress=progress, command=command,
                           batch=args.batch, ensemble=design.ensemble,
                           keep_series=args.keep_series)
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

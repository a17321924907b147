"""``lcp-bench score`` and ``lcp-bench leaderboard``: the scorecard from the command line.

Examples::

    lcp-bench score --law legendre --law no-robust --law 'fixed-bound(rho=2)' --jobs 2
    lcp-bench score --law fixed-bound --set law.rho=5 --law mypkg.laws:MyLaw --robot ur5
    lcp-bench score --law legendre --protocol my_protocol.toml --out scores
    lcp-bench leaderboard scores-machine-a scores-machine-b --out leaderboard

A law entry is ``NAME`` or ``NAME(KEY=VALUE, ...)``; a ``--set law.KEY=VALUE`` after a
``--law`` gives that entry a parameter (:mod:`.entries`), any other ``--set FIELD=VALUE``
changes the base experiment (the protocol's run length and ``base`` fields are applied over
it, so every law is scored under the protocol's conditions). Runs are kept in
``OUT/runs/<key>.json`` as their batch finishes, keyed by their content; a rerun simulates
only what is missing. Exit status: 0 done, 2 bad arguments or unusable folder, 130
interrupted.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from tqdm import tqdm

from lcp_control.core.changes_text import parse_changes
from lcp_control.core.exceptions import LcpError, ParameterError
from lcp_control.experiment.arms import arm_experiment
from lcp_control.experiment.definition import Experiment
from lcp_control.model.loading import load_robot
from lcp_control.model.robot import Robot
from lcp_control.scorecard.board import build_board, merge_boards, read_board
from lcp_control.scorecard.entries import LawEntry, parse_entry
from lcp_control.scorecard.execution import BATCH, execute
from lcp_control.scorecard.outputs import write_outputs
from lcp_control.scorecard.plan import ScorePlan, plan_scorecard
from lcp_control.scorecard.protocol import Protocol, read_protocol
from lcp_control.scorecard.report import breaking_markdown, leaderboard_markdown
from lcp_control.study.folder import StudyFolder

PROG = "lcp-bench"


class _Ordered(argparse.Action):
    """Keeps ``--law`` and ``--set`` in the order given, so a ``--set law.KEY`` belongs to the
    ``--law`` before it."""

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        items = list(getattr(namespace, self.dest) or [])
        items.append((self.const, values))
        setattr(namespace, self.dest, items)


def score_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=f"{PROG} score",
        description="Score laws under a protocol (default: the shipped protocol v1): every "
        "axis, level and perturbed plant, the fraction of successful runs per axis, the "
        "breaking levels and the leaderboard (Markdown, CSV, HTML, figures, a card per law).")
    parser.add_argument("--law", dest="items", action=_Ordered, const="law", metavar="ENTRY",
                        help="a law to score: NAME or NAME(KEY=VALUE, ...), e.g. legendre, "
                        "'fixed-bound(rho=2)', mypkg.laws:MyLaw (repeatable)")
    parser.add_argument("--set", dest="items", action=_Ordered, const="set",
                        metavar="FIELD=VALUE",
                        help="after a --law: law.KEY=VALUE, a parameter of that law; else a "
                        "field of the base experiment (repeatable)")
    parser.add_argument("--robot", default="scara", help="robot.source (default: scara)")
    parser.add_argument("--tip", default=None, help="robot.tip of --robot")
    parser.add_argument("--protocol", default=None, metavar="FILE",
                        help="a protocol TOML file (default: the shipped protocol v1)")
    parser.add_argument("--jobs", type=int, default=1, metavar="N",
                        help="simulate in N local processes")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="send the runs to this Dask distributed scheduler instead")
    parser.add_argument("--batch", type=int, default=BATCH, metavar="B",
                        help="runs per call of the compiled engine")
    parser.add_argument("--out", default="lcp-bench-score", metavar="DIR",
                        help="output folder (runs/, leaderboard.*, figures/, cards/)")
    parser.add_argument("--force", action="store_true", help="simulate every run again")
    return parser


def leaderboard_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=f"{PROG} leaderboard",
        description="Merge the leaderboards of folders scored (on any machine) under the same "
        "protocol into one; folders of different protocols are refused.")
    parser.add_argument("folders", nargs="+", metavar="DIR")
    parser.add_argument("--out", default="lcp-bench-leaderboard", metavar="DIR",
                        help="output folder of the merged leaderboard")
    return parser


def entries_from(items: Sequence[tuple[str, str]]) -> tuple[list[LawEntry], dict]:
    """(the law entries, the base experiment's changes) of the ordered ``--law``/``--set``."""
    laws: list[tuple[str, dict]] = []
    base: list[str] = []
    for kind, text in items:
        if kind == "law":
            laws.append((text, {}))
            continue
        name = text.partition("=")[0].strip()
        if name.startswith("law."):
            if not laws:
                raise ParameterError(f"--set {text}: a law's parameter goes after its --law")
            [value] = parse_changes([text]).values()
            laws[-1][1][name.removeprefix("law.")] = value
        else:
            base.append(text)
    return [parse_entry(text, extra) for text, extra in laws], parse_changes(base)


def base_experiment(robot: Robot, name: str, protocol: Protocol, changes: dict) -> Experiment:
    """The experiment every run starts from: the SCARA's paper experiment, or for another arm
    :func:`~lcp_control.experiment.arms.arm_experiment` placed for the protocol's run length."""
    run = {"sim.duration": protocol.run.duration, "sim.dt": protocol.run.dt, **changes}
    if name == "scara":
        return Experiment().replace(run)
    experiment = arm_experiment(robot, changes={k: v for k, v in run.items()
                                                if not k.startswith("robot.")})
    return experiment.replace({"robot.source": name, "robot.tip": robot.tip})


def missing_groups(plan: ScorePlan, finished: dict) -> list[list[tuple]]:
    """The runs not in ``finished``, grouped by law and axis (runs that share a controller
    and mostly a step), each run once."""
    groups: dict[tuple[str, str], list[tuple]] = {}
    seen = set(finished)
    for cell in plan.cells:
        if cell.key not in seen:
            seen.add(cell.key)
            groups.setdefault((cell.law, cell.axis), []).append((cell.key, plan.runs[cell.key]))
    return list(groups.values())


def score(plan: ScorePlan, out: Path, *, jobs: int = 1, scheduler: str | None = None,
          batch: int = BATCH, force: bool = False, progress: bool = True) -> dict:
    """Simulate the plan's missing runs into ``out/runs`` and write its leaderboard; return
    the board, with ``simulated`` and ``reused`` run counts and ``wall_s``."""
    if jobs < 1:
        raise ParameterError(f"--jobs {jobs}: expected at least 1 process")
    start = time.perf_counter()
    folder = StudyFolder(out)
    with folder.locked():
        if force:
            for old in folder.runs_dir.glob("*.json"):
                old.unlink()
        rows = folder.finished()
        missing = missing_groups(plan, rows)
        count = sum(len(group) for group in missing)
        bar = tqdm(total=len(plan.runs), initial=len(plan.runs) - count,
                   desc=f"{PROG} score", unit="run", file=sys.stderr,
                   disable=None if progress else True, dynamic_ncols=True)
        try:
            for row in execute(missing, plan.robot, jobs=jobs, scheduler=scheduler,
                               batch=batch):
                folder.save_run(row)
                rows[row["key"]] = row
                bar.update(1)
        finally:
            bar.close()
        board = build_board(plan, rows)
        write_outputs(board, out, protocol_text=plan.protocol.text,
                      experiment_text=plan.experiment.to_toml())
    wall = time.perf_counter() - start
    return {**board, "simulated": count, "reused": len(plan.runs) - count,
            "wall_s": wall}


def main_score(argv: Sequence[str]) -> int:
    args = score_parser().parse_args(argv)
    try:
        protocol = read_protocol(args.protocol)
        if any(":" in text for kind, text in args.items or [] if kind == "law") and \
                os.getcwd() not in sys.path and "" not in sys.path:
            sys.path.append(os.getcwd())  # a law by import path from here, as `python -m` would
        entries, changes = entries_from(args.items or [])
        if not entries:
            raise ParameterError("no laws given: --law NAME (repeatable)")
        robot = load_robot(args.robot, args.tip)
        base = base_experiment(robot, args.robot, protocol, changes)
        plan = plan_scorecard(protocol, base, tuple(entries), robot)
        board = score(plan, Path(args.out), jobs=args.jobs, scheduler=args.scheduler,
                      batch=args.batch, force=args.force)
    except LcpError as error:
        print(f"{PROG}: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted; finished runs are kept in {args.out}/runs and are not "
              f"simulated again", file=sys.stderr)
        return 130
    print(leaderboard_markdown(board))
    print(breaking_markdown(board))
    print(f"{board['simulated']} runs simulated, {board['reused']} reused, "
          f"{board['wall_s']:.1f} s; leaderboard in {args.out}/leaderboard.md, .csv, .html")
    return 0


def main_leaderboard(argv: Sequence[str]) -> int:
    args = leaderboard_parser().parse_args(argv)
    try:
        boards = [(folder, read_board(folder)) for folder in args.folders]
        board = merge_boards(boards)
        protocol = Path(args.folders[0]) / "protocol.toml"
        write_outputs(board, Path(args.out),
                      protocol_text=protocol.read_text(encoding="utf-8")
                      if protocol.is_file() else None)
    except LcpError as error:
        print(f"{PROG}: error: {error}", file=sys.stderr)
        return 2
    print(leaderboard_markdown(board))
    print(breaking_markdown(board))
    return 0


def main(argv: Sequence[str]) -> int:
    """``lcp-bench score ...`` or ``lcp-bench leaderboard ...`` (``argv`` with the word)."""
    word, rest = argv[0], list(argv[1:])
    return main_score(rest) if word == "score" else main_leaderboard(rest)

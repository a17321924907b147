"""The leaderboard as data: one entry per law, scored under one protocol, and the merging of
leaderboards scored elsewhere under the same protocol.

``scorecard.json`` holds it: the protocol's name and SHA-256, the robot and its arm class, the
axes (title, level labels) and per law its label, name, parameters, where it was found and
its module's SHA-256 (:meth:`lcp_control.control.registry.RegisteredLaw.describe`), its feedback,
its nominal C_f [mm], its score and, per axis, :func:`~.score.axis_score`. Figures and tables are
drawn from this alone, so a merged leaderboard needs no run files.
"""

from __future__ import annotations

import json
from pathlib import Path

from lcp_control.core.exceptions import ParameterError
from lcp_control.scorecard.plan import NOMINAL, ScorePlan
from lcp_control.scorecard.protocol import arm_class
from lcp_control.scorecard.score import COULD_NOT_RUN, axis_score, law_score, level_stats

#: The file of a leaderboard in its folder.
BOARD = "scorecard.json"
#: Feedback signals as tables print them.
SIGNALS = {"x": "X", "q": "q", "x_dot": "Ẋ", "q_dot": "q̇", "i": "I_a", "di": "İ_a"}


def feedback_text(feedback: list[str] | None) -> str:
    """``X, q`` for ("x", "q"); ``?`` when unknown (a law that could not run)."""
    return ", ".join(SIGNALS.get(s, s) for s in feedback) if feedback else "?"


def build_board(plan: ScorePlan, rows: dict[str, dict]) -> dict:
    """The leaderboard of ``plan`` from the rows of its runs by key."""
    protocol, robot = plan.protocol, plan.robot
    klass = arm_class(robot.nv)
    criterion = protocol.criterion(klass)
    entries = []
    for entry in plan.entries:
        mine = [c for c in plan.cells if c.law == entry.label]
        nominal = rows[next(c.key for c in mine if c.axis == NOMINAL)]
        axes = {}
        for name, axis in protocol.axes.items():
            levels = [level_stats([rows[c.key] for c in mine if c.axis == name and c.level == k],
                                  criterion) for k in range(len(axis.levels))]
            axes[name] = axis_score(axis, levels)
        ran = [rows[c.key] for c in mine if rows[c.key].get("status") == "ok"]
        feedback = nominal.get("feedback") or (ran[0].get("feedback") if ran else None)
        entries.append({
            "label": entry.label,
            "law": entry.law.describe(entry.parameters),
            "feedback": feedback,
            "nominal": {"status": nominal.get("status"), "C_f_mm": nominal.get("C_f_mm"),
                        "final_error_mm": nominal.get("final_error_mm"),
                        "error": nominal.get("error")},
            "score": law_score(axes),
            "axes": axes,
        })
    return {
        "tool": "lcp-bench score",
        "protocol": {"name": protocol.name, "sha256": protocol.sha256},
        "robot": robot.name,
        "arm_class": klass,
        "criterion": vars(criterion),
        "plants": protocol.plants.count,
        "axes": {name: {"title": axis.title or name,
                        "levels": [axis.label(k) for k in range(len(axis.levels))]}
                 for name, axis in protocol.axes.items()},
        "entries": entries,
    }


def read_board(folder: str | Path) -> dict:
    """The leaderboard of a folder ``lcp-bench score`` wrote.

    Raises:
        ParameterError: no readable ``scorecard.json`` there.
    """
    path = Path(folder) / BOARD
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ParameterError(f"{folder}: no {BOARD} (not a folder of lcp-bench score)") from None
    except (OSError, ValueError) as error:
        raise ParameterError(f"{path}: cannot be read ({error})") from None


def merge_boards(boards: list[tuple[str, dict]]) -> dict:
    """One leaderboard of the entries of ``boards`` (folder, board), which must share the
    protocol's hash and the robot; an entry of the same label and law source found twice is
    kept once (the first).

    Raises:
        ParameterError: two protocols (naming both hashes) or two robots.
    """
    if not boards:
        raise ParameterError("lcp-bench leaderboard needs at least one folder")
    first_folder, first = boards[0]
    merged = {**first, "entries": [], "merged_from": []}
    seen = set()
    for folder, board in boards:
        if board["protocol"]["sha256"] != first["protocol"]["sha256"]:
            raise ParameterError(
                f"refusing to mix protocols: {first_folder} was scored under "
                f"{first['protocol']['name']!r} {first['protocol']['sha256']}, {folder} under "
                f"{board['protocol']['name']!r} {board['protocol']['sha256']}")
        if board["robot"] != first["robot"]:
            raise ParameterError(f"refusing to mix robots: {first_folder} scored "
                                 f"{first['robot']!r}, {folder} {board['robot']!r}")
        merged["merged_from"].append(str(folder))
        for entry in board["entries"]:
            identity = (entry["label"], entry["law"].get("source_sha256"))
            if identity not in seen:
                seen.add(identity)
                merged["entries"].append(entry)
    return merged


def ranked(board: dict) -> list[dict]:
    """The entries, best score first (ties: lower nominal C_f first)."""
    def order(entry: dict) -> tuple:
        cost = entry["nominal"].get("C_f_mm")
        return (-entry["score"], cost if cost is not None else float("inf"))

    return sorted(board["entries"], key=order)


def could_not_run(entry: dict) -> list[str]:
    """``axis level`` of every level where some run of ``entry`` could not run."""
    return [f"{name} {k}" for name, axis in entry["axes"].items()
            for k, level in enumerate(axis["levels"]) if level["could_not_run"]] + (
        [COULD_NOT_RUN + " (nominal)"] if entry["nominal"]["status"] != "ok" else [])

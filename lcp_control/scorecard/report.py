"""The leaderboard's tables, as text: Markdown and CSV.

* :func:`leaderboard_markdown`: one row per law, best score first: the score (mean of the
  per-axis fractions of successful runs), the nominal C_f [mm], the feedback the law needs,
  and the fraction on each axis;
* :func:`breaking_markdown`: the breaking level of each law on each axis (``—``: no level
  breaks; ``*``: some run of the axis could not run);
* :func:`leaderboard_csv`: the first table's numbers, with the breaking levels.
"""

from __future__ import annotations

import csv
import io

from lcp_control.scorecard.board import could_not_run, feedback_text, ranked


def _cost(entry: dict) -> str:
    cost = entry["nominal"].get("C_f_mm")
    if entry["nominal"].get("status") != "ok":
        return "could not run"
    return f"{cost:.4f}" if cost is not None else "—"


def _header(board: dict) -> str:
    c = board["criterion"]
    return (f"{board['protocol']['name']} `{board['protocol']['sha256'][:12]}` on "
            f"{board['robot']} ({board['arm_class']}); {board['plants']} plants per level; a "
            f"run succeeds when it does not diverge, C_f ≤ {c['cost_mm']:g} mm, final error ≤ "
            f"{c['final_error_mm']:g} mm, the command exceeds the voltage limit on ≤ "
            f"{c['saturated_fraction']:g} of the samples and its variation ≤ "
            f"{c['variation_V_per_s']:g} V/s")


def leaderboard_markdown(board: dict) -> str:
    """The leaderboard: rank, law, score, nominal C_f [mm], feedback, fraction per axis."""
    axes = list(board["axes"])
    lines = [_header(board), "",
             "| # | law | score | nominal C_f [mm] | feedback | " + " | ".join(axes) + " |",
             "|---:|---|---:|---:|---|" + "---:|" * len(axes)]
    for k, entry in enumerate(ranked(board), start=1):
        cells = [f"{entry['axes'][a]['fraction']:.2f}" + ("*" if entry["axes"][a]
                 ["could_not_run"] else "") for a in axes]
        lines.append(f"| {k} | {entry['label']} | {entry['score']:.3f} | {_cost(entry)} | "
                     f"{feedback_text(entry['feedback'])} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("score: mean over the axes of the fraction of successful runs; *: some run of "
                 "the axis could not run (the law raised), counted as failed")
    return "\n".join(lines) + "\n"


def breaking_markdown(board: dict) -> str:
    """The breaking level of each law on each axis (the first level whose median run
    fails)."""
    axes = list(board["axes"])
    lines = ["| law | " + " | ".join(axes) + " |", "|---|" + "---|" * len(axes)]
    for entry in ranked(board):
        cells = []
        for a in axes:
            label = entry["axes"][a]["breaking_label"]
            cells.append((label or "—") + ("*" if entry["axes"][a]["could_not_run"] else ""))
        lines.append(f"| {entry['label']} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("breaking level: the first level at which fewer than half of the runs succeed "
                 "(—: none of the levels; \"(the first level)\": already without the factor)")
    notes = [f"{e['label']}: could not run at {', '.join(could_not_run(e))}"
             for e in ranked(board) if could_not_run(e)]
    if notes:
        lines += ["", *notes]
    return "\n".join(lines) + "\n"


def leaderboard_csv(board: dict) -> str:
    """One row per law: rank, label, score, nominal C_f [mm], feedback, the protocol's hash,
    then per axis its fraction and breaking level."""
    axes = list(board["axes"])
    columns = ["rank", "law", "score", "nominal_C_f_mm", "feedback", "robot", "protocol_sha256",
               *(f"{a}_fraction" for a in axes), *(f"{a}_breaking_level" for a in axes)]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for k, entry in enumerate(ranked(board), start=1):
        row = {"rank": k, "law": entry["label"], "score": f"{entry['score']:.6f}",
               "nominal_C_f_mm": entry["nominal"].get("C_f_mm"),
               "feedback": " ".join(entry["feedback"] or []), "robot": board["robot"],
               "protocol_sha256": board["protocol"]["sha256"]}
        for a in axes:
            row[f"{a}_fraction"] = f"{entry['axes'][a]['fraction']:.6f}"
            row[f"{a}_breaking_level"] = entry["axes"][a]["breaking_label"] or ""
        writer.writerow(row)
    return buffer.getvalue()

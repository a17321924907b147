"""What a scorecard writes into its folder, from the leaderboard's data (:mod:`.board`)::

    out/
      scorecard.json            the leaderboard's data (merged by ``lcp-bench leaderboard``)
      leaderboard.md / .csv     the tables (:mod:`.report`)
      leaderboard.html          one self-contained page: the tables, every figure (base64
                                PNG) and every card
      figures/curves.png        median C_f per level, every axis (:func:`.figures.plot_curves`)
      figures/axis-NAME.png     the same, one axis each
      figures/radar.png         the per-axis fractions of successful runs
      cards/LAW.md, LAW-*.png   a card per law: its parameters, where it was found, its
                                module's SHA-256, its feedback, its curves and radar
      protocol.toml             the protocol's canonical text (its SHA-256 is the board's)
      experiment.toml           the base experiment (``lcp-bench score``; not a merge)
"""

from __future__ import annotations

import base64
import html
import json
import re
from pathlib import Path

from lcp_control.core.files import write_atomic, write_figure, write_json
from lcp_control.scorecard.board import BOARD, feedback_text
from lcp_control.scorecard.figures import plot_axis, plot_curves, plot_radar
from lcp_control.scorecard.report import breaking_markdown, leaderboard_csv, leaderboard_markdown

#: Resolution of the written figures [dots per inch].
DPI = 110


def slugs(board: dict) -> dict[str, str]:
    """A file-name stem per law label, distinct: ``fixed-bound-rho=2``."""
    out: dict[str, str] = {}
    for entry in board["entries"]:
        stem = re.sub(r"[^A-Za-z0-9_.=-]+", "-", entry["label"]).strip("-") or "law"
        base, k = stem, 2
        while stem in out.values():
            stem, k = f"{base}-{k}", k + 1
        out[entry["label"]] = stem
    return out


def card_markdown(board: dict, entry: dict, stem: str) -> str:
    """A law's card: its parameters, origin, module SHA-256, feedback, score and figures."""
    law = entry["law"]
    cost = entry["nominal"].get("C_f_mm")
    lines = [f"# {entry['label']}", "",
             f"- law: `{law['name']}` ({law['origin']})",
             f"- parameters: `{json.dumps(law['parameters'])}`",
             f"- module SHA-256: `{law['source_sha256']}`",
             f"- feedback: {feedback_text(entry['feedback'])}",
             f"- nominal C_f: {'could not run' if cost is None else f'{cost:.4f} mm'}",
             f"- score: {entry['score']:.3f} ({board['protocol']['name']} "
             f"`{board['protocol']['sha256'][:12]}`, {board['robot']})", "",
             "| axis | fraction | breaking level |", "|---|---:|---|"]
    for name, axis in entry["axes"].items():
        lines.append(f"| {name} | {axis['fraction']:.2f} | {axis['breaking_label'] or '—'} |")
    lines += ["", f"![curves]({stem}-curves.png)", "", f"![radar]({stem}-radar.png)"]
    return "\n".join(lines) + "\n"


def _png(path: Path) -> str:
    return base64.b64encode(path.read_bytes()).decode("ascii")


def _html_table(markdown: str) -> str:
    """The pipe tables of ``markdown`` as HTML tables, its other lines as paragraphs."""
    out, rows = [], []

    def flush() -> None:
        if rows:
            head, body = rows[0], rows[2:]
            out.append("<table><tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in head)
                       + "</tr>" + "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>"
                                                            for c in row) + "</tr>"
                                           for row in body) + "</table>")
            rows.clear()

    for line in markdown.splitlines():
        if line.startswith("|"):
            rows.append([c.strip() for c in line.strip().strip("|").split("|")])
        else:
            flush()
            if line.strip():
                out.append(f"<p>{html.escape(line)}</p>")
    flush()
    return "\n".join(out)


def write_outputs(board: dict, out: str | Path, *, protocol_text: str | None = None,
                  experiment_text: str | None = None) -> dict[str, Path]:
    """Write the leaderboard's files into ``out`` (module docstring); return them by name."""
    out = Path(out)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    (out / "cards").mkdir(exist_ok=True)
    written = {"board": write_json(out / BOARD, board)}
    tables = leaderboard_markdown(board) + "\n" + breaking_markdown(board)
    written["markdown"] = write_atomic(out / "leaderboard.md", tables)
    written["csv"] = write_atomic(out / "leaderboard.csv", leaderboard_csv(board))
    if protocol_text is not None:
        written["protocol"] = write_atomic(out / "protocol.toml", protocol_text)
    if experiment_text is not None:
        written["experiment"] = write_atomic(out / "experiment.toml", experiment_text)
    figures = {"curves": write_figure(out / "figures" / "curves.png", plot_curves(board), DPI),
               "radar": write_figure(out / "figures" / "radar.png", plot_radar(board), DPI)}
    for name in board["axes"]:
        figures[f"axis-{name}"] = write_figure(out / "figures" / f"axis-{name}.png",
                                               plot_axis(board, name), DPI)
    cards = []
    for entry in board["entries"]:
        stem = slugs(board)[entry["label"]]
        curves = write_figure(out / "cards" / f"{stem}-curves.png", plot_curves(board, [entry]),
                              DPI)
        radar = write_figure(out / "cards" / f"{stem}-radar.png", plot_radar(board, [entry]), DPI)
        text = card_markdown(board, entry, stem)
        written[f"card {entry['label']}"] = write_atomic(out / "cards" / f"{stem}.md", text)
        cards.append((text, curves, radar))
    written.update(figures)
    page = ["<!DOCTYPE html><html><head><meta charset='utf-8'>",
            f"<title>lcp-bench score: {html.escape(board['robot'])}</title>",
            "<style>body{font-family:sans-serif;max-width:1400px;margin:auto}"
            "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #ccc;"
            "padding:2px 6px;text-align:right}img{max-width:100%}</style></head><body>",
            f"<h1>Scorecard: {html.escape(board['robot'])}</h1>", _html_table(tables)]
    for name in ("radar", "curves"):
        page.append(f"<img alt='{name}' src='data:image/png;base64,{_png(figures[name])}'>")
    page.append("<h2>Cards</h2>")
    for text, curves, radar in cards:
        body = "\n".join(line for line in text.splitlines() if not line.startswith("!["))
        title, _, rest = body.partition("\n")
        page.append(f"<h3>{html.escape(title.lstrip('# '))}</h3>" + _html_table(rest))
        page += [f"<img alt='curves' src='data:image/png;base64,{_png(curves)}'>",
                 f"<img alt='radar' width='600' src='data:image/png;base64,{_png(radar)}'>"]
    page.append("</body></html>")
    written["html"] = write_atomic(out / "leaderboard.html", "\n".join(page) + "\n")
    return written

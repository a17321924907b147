"""A scorecard for any law: one protocol, every law on equal terms, one leaderboard.

In the manner of the double-pendulum benchmark of the underactuated lab, a versioned protocol
(:mod:`.protocol`, ``protocol v1`` shipped) varies one factor at a time over levels from none
to past where the laws break, on several perturbed true plants per level (the same plants for
every law), and scores each law by the fraction of its runs that succeed, axis by axis.

Modules, each importing only those listed before it:

* :mod:`.protocol`  the protocol file: axes, levels, plants, run length, success thresholds;
* :mod:`.entries`   the laws to score (``fixed-bound(rho=2)``);
* :mod:`.plan`      the runs: law × axis × level × plant, keyed by content;
* :mod:`.execution` simulating them here, in a process pool or on Dask; a law that raises
  "could not run" and stops nothing else;
* :mod:`.score`     the success criterion and the per-axis scores;
* :mod:`.board`     the leaderboard's data, and merging leaderboards of one protocol;
* :mod:`.report`, :mod:`.figures`, :mod:`.outputs`  its tables, figures, page and cards;
* :mod:`.cli`       ``lcp-bench score`` and ``lcp-bench leaderboard``.
"""

from __future__ import annotations

from lcp_control.scorecard.board import build_board, merge_boards, read_board
from lcp_control.scorecard.entries import LawEntry, parse_entry
from lcp_control.scorecard.plan import ScorePlan, ScoreRun, plan_scorecard
from lcp_control.scorecard.protocol import Axis, Protocol, Success, read_protocol
from lcp_control.scorecard.score import axis_score, law_score, level_stats, verdict

__all__ = [
    "Axis",
    "LawEntry",
    "Protocol",
    "ScorePlan",
    "ScoreRun",
    "Success",
    "axis_score",
    "build_board",
    "law_score",
    "level_stats",
    "merge_boards",
    "parse_entry",
    "plan_scorecard",
    "read_board",
    "read_protocol",
    "verdict",
]

"""The parsers of ``lcp-bench`` as docs/cli.md shows them (sphinx-argparse reads these).

Each function returns the program's own parser (``lcp_control.cli.bench.build_parser``, and
``score_parser`` and ``leaderboard_parser`` of ``lcp_control.cli.score``) with the help
texts escaped for reST the way the API's docstrings are (``docstring_text.escape_line``: a
signature's ``**parameters`` is not bold text): the words are the program's, unchanged.
"""

from __future__ import annotations

import argparse

from docstring_text import escape_line


def _escaped(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    for action in parser._actions:
        if action.help and action.help is not argparse.SUPPRESS:
            action.help = "\n".join(escape_line(line) for line in action.help.splitlines())
    if parser.description:
        parser.description = escape_line(parser.description)
    return parser


def bench() -> argparse.ArgumentParser:
    from lcp_control.cli.bench import build_parser

    return _escaped(build_parser())


def score() -> argparse.ArgumentParser:
    from lcp_control.cli.score import score_parser

    return _escaped(score_parser())


def leaderboard() -> argparse.ArgumentParser:
    from lcp_control.cli.score import leaderboard_parser

    return _escaped(leaderboard_parser())

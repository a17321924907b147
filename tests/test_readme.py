"""The README holds what stays true of it: its two opening commands (the same in the getting
started page), its short example (run here), and its C_f table, each number against the run it
names (the paper's 10 s SCARA runs) and against the results page that holds the full table."""

from __future__ import annotations

import re

import pytest
from docs_text import ROOT, page, printed

import lcp_control as lc

README = ROOT / "README.md"
COMMANDS = ('python3 -m venv .venv && .venv/bin/pip install -e ".[test]" && '
            ".venv/bin/python examples/scara_tracking.py\n"
            ".venv/bin/python -m pytest\n")
#: The rows of the README's C_f table → the scenario they name.
ROWS = {"nominal": "nominal", "uncertain model (Ĵ = 0.5 J, K̂_r = 0.25 K_r)": "uncertain",
        "u_r = 0": "no-robust"}
#: The same runs' rows in the results table of ``docs/reproduction/index.md``.
RESULTS_ROWS = {"nominal": "nominal, 11 terms",
                "uncertain": "uncertain (Ĵ = 0.5 J, K̂_r = 0.25 K_r)", "no-robust": "u_r = 0"}


def readme() -> str:
    return README.read_text(encoding="utf-8")


def fenced(text: str, language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```$", text, flags=re.MULTILINE | re.DOTALL)


def test_the_opening_commands_are_the_first_block_and_the_getting_started_ones():
    assert fenced(readme(), "bash")[0] == COMMANDS
    assert readme().index("```bash") < readme().index("```python")
    assert COMMANDS in fenced(page("getting-started.md"), "bash")


def test_the_readme_stays_short():
    assert len(readme().splitlines()) <= 200


def test_the_short_example_runs(tmp_path, monkeypatch, capsys):
    (example,) = fenced(readme(), "python")
    monkeypatch.chdir(tmp_path)
    exec(compile(example, "README.md, the short example", "exec"), {"__name__": "__readme__"})
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == ["nominal", "uncertain", "no-robust"]
    assert lc.Experiment.load(tmp_path / "mine.toml").sim.duration == 2.0


def cf_table() -> dict[str, list[str]]:
    """The README's C_f table: scenario → its cells after the first."""
    body = readme()
    start = body.index("| run | the paper's C_f (no unit given) |")
    rows = {}
    for line in body[start:].splitlines()[2:]:
        if not line.startswith("| "):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[ROWS[cells[0]]] = cells[1:]
    assert sorted(rows) == sorted(ROWS.values())
    return rows


@pytest.fixture(scope="module")
def paper_cf() -> dict[str, float]:
    """C_f [mm] of the paper's three runs (10 s, 11 terms), each from its own simulation."""
    experiment = lc.Experiment()
    return {scenario: lc.simulate(experiment.with_scenario(scenario)).metrics()["C_f_mm"]
            for scenario in ROWS.values()}


def test_the_cf_table_is_the_runs(paper_cf):
    table = cf_table()
    for scenario, cells in table.items():
        number = printed(cells[1])
        assert not number.is_range  # none of the three runs chatters
        assert abs(paper_cf[scenario] - number.low) <= number.half_digit * (1 + 1e-9), scenario
    paper = {s: float(cells[0]) for s, cells in table.items()}
    for scenario, cells in table.items():
        ratio_paper, ratio_here = (float(v) for v in cells[2].split(" / "))
        assert ratio_paper == pytest.approx(paper[scenario] / paper["nominal"], abs=5e-3)
        assert ratio_here == pytest.approx(paper_cf[scenario] / paper_cf["nominal"], abs=5e-3)


def test_the_cf_table_is_the_results_page():
    results = page("reproduction/index.md")
    for scenario, cells in cf_table().items():
        row = next(line for line in results.splitlines()
                   if line.startswith(f"| {RESULTS_ROWS[scenario]} |"))
        assert row.split("|")[3].strip() == cells[1], scenario

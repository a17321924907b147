"""The README's "Results as data" section runs as written: its Python blocks, in order, in one
namespace, in an empty folder, so the documented calls cannot drift from the code."""

from __future__ import annotations

import re
from pathlib import Path

import lcp_control as lc

README = Path(__file__).parent.parent / "README.md"
HEADING = "## Results as data"


def section_blocks(text: str, heading: str) -> list[str]:
    """The fenced ```python blocks between ``heading`` and the next heading of its level."""
    start = text.index(heading + "\n")
    rest = text[start + len(heading) + 1:]
    end = re.search(r"^## ", rest, flags=re.MULTILINE)
    body = rest[:end.start()] if end else rest
    return re.findall(r"^```python\n(.*?)^```$", body, flags=re.MULTILINE | re.DOTALL)


def test_the_block_finder_keeps_to_its_section():
    text = ("## A\n```python\nx = 1\n```\n### sub\n```python\ny = 2\n```\n"
            "## B\n```python\nz = 3\n```\n")
    assert section_blocks(text, "## A") == ["x = 1\n", "y = 2\n"]


def test_the_results_as_data_blocks_run(tmp_path, monkeypatch, capsys):
    blocks = section_blocks(README.read_text(encoding="utf-8"), HEADING)
    assert len(blocks) == 4  # save and load, the DataFrame, the figures, Monte-Carlo and sweep
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__readme__"}
    for k, block in enumerate(blocks):
        exec(compile(block, f"README.md, {HEADING!r}, block {k + 1}", "exec"), namespace)
    out = capsys.readouterr().out
    for name in ("nominal.h5", "nominal.csv", "overview.png", "compare.png"):
        assert (tmp_path / name).stat().st_size > 0, name
    assert out.startswith("SimulationResult(robot='scara', law='legendre', 1 s, 501 samples")
    assert "['q[shoulder] [rad]', 'q[elbow] [rad]', 'q[quill] [m]']" in out
    assert "['shoulder', 'elbow', 'quill']" in out
    loaded = namespace["loaded"]
    study, swept = namespace["study"], namespace["swept"]
    assert len(study.rows) == 10 and study.simulated == 10
    assert "StudyResult(scara, 1 scenarios, Monte-Carlo over 10 plants" in out
    assert sorted(row["law.gamma"] for row in swept.rows) == [1e3, 3e4]
    assert loaded.provenance["note"] == "the nominal SCARA run of the README"
    assert lc.Experiment.from_toml(loaded.provenance["experiment"]) == namespace["experiment"]

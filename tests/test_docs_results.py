"""The "Results as data" and "Monte-Carlo and sweeps from Python" sections of
``docs/tutorials/studies.md`` run as written: their code cells, in order, in one namespace, so
the documented calls cannot drift from the code (the documentation build runs them too)."""

from __future__ import annotations

import re

from docs_text import page, section

import lcp_control as lc

PAGE = "tutorials/studies.md"
HEADINGS = ("Results as data", "Monte-Carlo and sweeps from Python")
CELL = re.compile(r"^```\{code-cell\} python\n(.*?)^```$", flags=re.MULTILINE | re.DOTALL)


def code_cells(text: str) -> list[str]:
    """The MyST ``{code-cell} python`` blocks of ``text``, in order."""
    return CELL.findall(text)


def test_the_cell_finder_keeps_to_its_section():
    text = ("# P\n## A\n```{code-cell} python\nx = 1\n```\n```python\nnot = run\n```\n"
            "### sub\n```{code-cell} python\ny = 2\n```\n## B\n```{code-cell} python\nz = 3\n```\n")
    assert code_cells(section("A", text)) == ["x = 1\n", "y = 2\n"]


def test_the_results_as_data_cells_run(tmp_path, monkeypatch, capsys):
    cells = [(heading, cell) for heading in HEADINGS
             for cell in code_cells(section(heading, page(PAGE)))]
    # save and load, the DataFrame, the figures; Monte-Carlo and sweep, a planned study
    assert [heading for heading, _ in cells] == [HEADINGS[0]] * 3 + [HEADINGS[1]] * 2
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__docs__"}
    for k, (heading, cell) in enumerate(cells):
        exec(compile(cell, f"docs/{PAGE}, {heading!r}, cell {k + 1}", "exec"), namespace)
    out = capsys.readouterr().out
    folder = namespace["folder"]
    for name in ("nominal.h5", "nominal.csv", "overview.png", "compare.png"):
        assert (folder / name).stat().st_size > 0, name
    assert out.startswith("SimulationResult(robot='scara', law='legendre', 1 s, 501 samples")
    assert "['q[shoulder] [rad]', 'q[elbow] [rad]', 'q[quill] [m]']" in out
    assert "['shoulder', 'elbow', 'quill']" in out
    loaded = namespace["loaded"]
    study, swept = namespace["study"], namespace["swept"]
    assert len(study.rows) == 10 and study.simulated == 10
    assert "StudyResult(scara, 1 scenarios, Monte-Carlo over 10 plants" in out
    assert sorted(row["law.gamma"] for row in swept.rows) == [1e3, 3e4]
    planned = namespace["result"]  # 2 basis sizes × 2 scenarios, in its folder
    assert sorted((row["scenario"], row["terms"]) for row in planned.rows) == [
        ("nominal", 11), ("nominal", 15), ("uncertain", 11), ("uncertain", 15)]
    assert (folder / "my-study" / "experiment.toml").is_file()
    assert loaded.provenance["note"] == "the nominal SCARA run"
    assert lc.Experiment.from_toml(loaded.provenance["experiment"]) == namespace["experiment"]

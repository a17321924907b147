"""The study's table and results.png say what they measure: a law without a basis shows no
number of terms, each law's cost per run-step comes from a batch of its own runs, and the
best size's ★ leaves the point it marks in sight."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.colors import to_rgba

from lcp_control.experiment.definition import Experiment
from lcp_control.study import execution, plan_study, report, run_study
from lcp_control.study.figures import plot_study

SCENARIOS = ("nominal", "conventional", "no-robust")


@pytest.fixture(scope="module")
def studies(short_experiment, tmp_path_factory):
    """A two-size and a one-size study of three laws, 0.2 s runs."""
    out = {}
    for sizes in ((5, 7), (11,)):
        plan = plan_study(short_experiment, sizes, SCENARIOS)
        out[len(sizes)] = run_study(plan, tmp_path_factory.mktemp(f"sizes{len(sizes)}"))
    return out


def test_laws_without_a_basis_show_no_terms_and_each_row_its_cost_per_step(studies):
    result = studies[2]
    lines = report.study_table(result).splitlines()
    header = lines[0]
    assert "step [µs]" in header and "wall [s]" not in header
    for row in result.rows:
        line = next(line for line in lines if f" {row['scenario']} " in line
                    and line.lstrip().startswith("—" if not row["uses_basis"]
                                                 else str(row["terms"])))
        assert line.split()[0] == (str(row["terms"]) if row["uses_basis"] else "—")
        steps = round(0.2 / 2e-3)
        assert row["step_cost_us"] == pytest.approx(1e6 * row["wall_s"] / steps, rel=1e-12)
        assert f"{row['step_cost_us']:.2f}" in line
    assert any(line.startswith("step [µs]: ") for line in lines)


def test_a_study_batches_each_laws_runs_apart(monkeypatch):
    """So a row's share of its batch is its own law's cost: every engine batch holds the runs
    of one law, and every run is simulated once."""
    calls = []
    original = execution.simulate_loops

    def spy(loops, *args, **kwargs):
        calls.append([loop.controller.label for loop in loops])
        return original(loops, *args, **kwargs)

    monkeypatch.setattr(execution, "simulate_loops", spy)
    plan = plan_study(Experiment().replace({"sim.duration": 0.05}), (5, 7),
                      ("nominal", "uncertain", "conventional"))
    robot = plan.robot
    rows = execution.simulate_specs(plan.runs, robot, plan)
    assert len(rows) == len(plan.runs) == 5
    # Legendre at 5 and at 7 terms (nominal and uncertain model each); conventional
    assert sorted(len(set(labels)) for labels in calls) == [1, 1, 1]
    assert sorted(len(labels) for labels in calls) == [1, 2, 2]


def test_the_best_star_is_hollow_and_above_its_point(studies):
    fig = plot_study(studies[2])
    ax = fig.axes[0]
    stars = [line for line in ax.get_lines() if line.get_marker() == "*"]
    assert stars
    for star in stars:
        assert star.get_markerfacecolor() == "none"
        assert to_rgba(star.get_markeredgecolor()) == to_rgba("k")
        (x,), (y,) = star.get_xdata(), star.get_ydata()
        under = [line for line in ax.get_lines() if line.get_marker() == "o"
                 and any(xi == x and yi == y for xi, yi in line.get_xydata())]
        assert len(under) == 1 and star.get_zorder() > under[0].get_zorder()


def test_a_single_size_study_draws_one_labelled_bar_per_law(studies):
    result = studies[1]
    fig = plot_study(result)
    ax_cost, ax_step = fig.axes
    rows = {r["scenario"]: r for r in result.rows}
    for ax, key in ((ax_cost, "C_f_mm"), (ax_step, "step_cost_us")):
        assert [t.get_text() for t in ax.get_yticklabels()] == list(SCENARIOS)
        widths = [patch.get_width() for patch in ax.patches]
        np.testing.assert_array_equal(widths, [rows[s][key] for s in SCENARIOS])
    assert ax_step.get_xlabel() == "cost per run-step [µs]"

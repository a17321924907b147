"""Figures that show their data: no legend over the data area, and a chattering voltage gets a
zoomed window where its switching can be seen."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

import lcp_control as lc
from lcp_control.present import plots as plotting
from lcp_control.study import montecarlo

SHORT = lc.Experiment().replace({"sim.duration": 1.0})


@pytest.fixture(scope="module")
def runs():
    return {name: lc.simulate(SHORT.with_scenario(name))
            for name in ("nominal", "uncertain-conventional")}


def _legends_clear_of_data(fig) -> None:
    """Every legend's box, drawn, overlaps no axes' data area (axes box) and no title."""
    FigureCanvasAgg(fig).draw()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend()] + list(fig.legends)
    assert legends, "the figure has no legend"
    renderer = fig.canvas.get_renderer()
    titles = [ax.title for ax in fig.axes] + ([fig._suptitle] if fig._suptitle else [])
    for legend in legends:
        box = legend.get_window_extent()
        for area in [ax.get_window_extent() for ax in fig.axes] + [
                t.get_window_extent(renderer) for t in titles if t.get_text()]:
            overlap = (min(box.x1, area.x1) - max(box.x0, area.x0) > 0.5
                       and min(box.y1, area.y1) - max(box.y0, area.y0) > 0.5)
            assert not overlap, f"legend {legend.get_texts()[0].get_text()!r} covers data"


def test_no_legend_covers_data(runs):
    nominal = runs["nominal"]
    for fig in (plotting.plot_plane(nominal), plotting.plot_error(nominal),
                plotting.plot_voltage(nominal), plotting.plot_coefficients(nominal),
                plotting.plot_bounds({"η̂": nominal}),
                plotting.plot_voltage(runs["uncertain-conventional"])):
        _legends_clear_of_data(fig)
    spatial = lc.simulate(SHORT.replace(
        {"path.shape": "waypoints:0.55,0.15,0.42;0.4,0.35,0.37@v=0.2,a=1"}))
    assert plotting.path_plane(spatial.xd) is None
    _legends_clear_of_data(plotting.plot_plane(spatial))  # 3-D axes
    rows = [{"scenario": s, "C_f_mm": c} for s in ("a", "b") for c in np.linspace(1, 2, 9)]
    _legends_clear_of_data(montecarlo.plot(rows, ["a", "b"]))
    fig, axes = plotting.subplots(1, 2, layout="constrained")
    for ax in axes:
        ax.plot([0, 1], [0, 1], label="line")
    fig.suptitle("two panels\nand a second line")
    plotting.legend_outside(fig)  # a legend shared by panels
    _legends_clear_of_data(fig)


def test_a_chattering_voltage_gets_a_zoom_on_its_most_switching_window(runs):
    smooth, chattering = runs["nominal"], runs["uncertain-conventional"]
    assert plotting.chattering_window(smooth) is None
    assert len(plotting.plot_voltage(smooth).axes) == 1
    start, stop = plotting.chattering_window(chattering)
    t, v = chattering.t, chattering.voltage
    assert t[stop - 1] - t[start] == pytest.approx(plotting.ZOOM_S - SHORT.sim.dt, abs=1e-12)
    # the window is the one of largest total variation, by brute force over every start
    n = stop - start
    variation = [np.abs(np.diff(v[k:k + n], axis=0)).sum() for k in range(len(t) - n + 1)]
    assert np.abs(np.diff(v[start:stop], axis=0)).sum() == pytest.approx(max(variation))
    fig = plotting.plot_voltage(chattering)
    assert len(fig.axes) == 2
    zoom = fig.axes[1]
    lines = [line for line in zoom.get_lines() if line.get_marker() == "."]
    assert len(lines) == v.shape[1]  # every motor, sample by sample
    for j, line in enumerate(lines):
        np.testing.assert_array_equal(line.get_xdata(), t[start:stop])
        np.testing.assert_array_equal(line.get_ydata(), v[start:stop, j])


def test_the_zoom_needs_a_run_longer_than_its_window():
    short = SHORT.replace({"sim.duration": 0.04}).with_scenario("uncertain-conventional")
    assert plotting.chattering_window(lc.simulate(short)) is None


def _voltage_lines(ax, result):
    """The lines of ``ax`` that draw a motor's whole-run voltage."""
    return [line for line in ax.get_lines() if len(line.get_xdata()) == len(result.t)
            and line.get_marker() in ("None", None, "")]


def test_voltage_traces_carry_the_joint_names_and_the_axis_fits_a_small_signal(runs):
    smooth = runs["nominal"]
    assert smooth.dof_names == ("shoulder", "elbow", "quill")
    fig = plotting.plot_voltage(smooth)
    ax = fig.axes[0]
    lines = _voltage_lines(ax, smooth)
    assert [line.get_label() for line in lines] == list(smooth.dof_names)
    assert [t.get_text() for t in ax.get_legend().get_texts()] == list(smooth.dof_names)
    for j, line in enumerate(lines):
        np.testing.assert_array_equal(line.get_ydata(), smooth.voltage[:, j])
    v = smooth.voltage
    peak = np.max(np.abs(v))
    assert peak < plotting.LIMIT_SHOWN_FRACTION * 40.0  # a small signal against ±40 V
    lo, hi = ax.get_ylim()
    # the axis spans the signal and at most (1 + 2 pad) times its range: no ±40 V squash
    assert lo <= v.min() and hi >= v.max()
    assert hi - lo <= (1 + 2 * plotting.VOLTAGE_PAD) * np.ptp(v) * (1 + 1e-12)
    assert not any(abs(line.get_ydata()[0]) == 40.0 for line in ax.get_lines())
    assert any("limit ±40 V (off scale)" in t.get_text() for t in ax.texts)
    # names given override the run's own
    names = ["a", "b", "c"]
    labels = [line.get_label() for line in _voltage_lines(
        plotting.plot_voltage(smooth, names=names).axes[0], smooth)]
    assert labels == names


def test_a_voltage_at_its_limit_shows_the_limit_lines(runs):
    chattering = runs["uncertain-conventional"]
    ax = plotting.plot_voltage(chattering).axes[0]
    limits = [line for line in ax.get_lines() if np.all(np.abs(line.get_ydata()) == 40.0)]
    assert {float(line.get_ydata()[0]) for line in limits} == {40.0, -40.0}
    lo, hi = ax.get_ylim()
    assert lo < -40.0 and hi > 40.0
    assert hi - lo <= (1 + 2 * plotting.VOLTAGE_PAD) * 80.0 * (1 + 1e-12)


def test_the_overview_draws_error_voltage_current_and_bound_of_one_run(runs):
    result = runs["nominal"]
    fig = plotting.plot_overview(result)
    error, voltage, current, robust = fig.axes
    np.testing.assert_array_equal(error.get_lines()[-1].get_ydata(), 1e3 * result.error)
    assert [line.get_label() for line in _voltage_lines(voltage, result)] == \
        list(result.dof_names)
    for j, line in enumerate(current.get_lines()):
        assert line.get_label() == result.dof_names[j]
        np.testing.assert_array_equal(line.get_ydata(), result.current[:, j])
    np.testing.assert_array_equal(robust.get_lines()[0].get_ydata(), result.bound)
    np.testing.assert_array_equal(robust.get_lines()[1].get_ydata(), result.robust_voltage)
    assert "scara, legendre" in fig._suptitle.get_text()
    _legends_clear_of_data(fig)
    without = plotting.plot_overview(lc.simulate(SHORT.with_scenario("no-robust")))
    assert [t.get_text() for t in without.axes[3].texts] == ["no robust term"]


def test_the_comparison_draws_each_runs_error_and_largest_voltage(runs):
    fig = plotting.plot_compare(runs)
    error, voltage = fig.axes
    for line, (name, result) in zip(error.get_lines(), runs.items(), strict=True):
        assert line.get_label().startswith(name)
        np.testing.assert_array_equal(line.get_ydata(), 1e3 * result.error)
    for line, result in zip(voltage.get_lines(), runs.values(), strict=True):
        np.testing.assert_array_equal(line.get_ydata(), np.max(np.abs(result.voltage), axis=1))
    labels = [line.get_label() for line in plotting.plot_compare(list(runs.values()))
              .axes[0].get_lines()]
    assert labels[0].startswith("1: scara, legendre") and labels[1].startswith("2: scara, "
                                                                                "conventional")
    _legends_clear_of_data(fig)

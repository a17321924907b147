"""Figures that show their data: no legend over the data area, and a chattering voltage gets a
zoomed window where its switching can be seen."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

import lcp_control as lc
from lcp_control import montecarlo, plotting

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

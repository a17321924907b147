"""A notebook's way through the public API alone: load an arm, simulate, save and load, make
a DataFrame, run a 10-plant Monte-Carlo and a sweep, plot. Each step is checked against the
one before it, not only run."""

from __future__ import annotations

import numpy as np
import pytest

import lcp_control as lc

pd = pytest.importorskip("pandas")


def test_a_notebook_goes_from_an_arm_to_a_monte_carlo_and_a_plot(tmp_path):
    # 1. load an arm (the shipped SCARA, by name)
    robot = lc.load_robot("scara")
    assert robot.nv == 3 and len(repr(robot)) < 500
    # 2. simulate an experiment
    experiment = lc.Experiment().replace({"sim.duration": 0.5})
    result = lc.simulate(experiment, robot=robot)
    assert len(repr(result)) < 500 and "scara" in repr(result)
    # 3. save and load: bit for bit, the experiment with it
    loaded = lc.load_result(result.save(tmp_path / "run.h5"))
    assert np.array_equal(loaded.x, result.x) and np.array_equal(loaded.voltage, result.voltage)
    assert lc.Experiment.from_toml(loaded.provenance["experiment"]) == experiment
    # 4. a DataFrame of the loaded run: its columns say their units
    frame = loaded.to_dataframe()
    assert frame.index.name == "t [s]" and len(frame) == result.t.size
    np.testing.assert_array_equal(frame["x[x] [m]"].to_numpy(), result.x[:, 0])
    # 5. a 10-plant Monte-Carlo from Python: one row per plant, statistics per scenario
    study = lc.monte_carlo(experiment.replace({"sim.duration": 0.2}), plants=10,
                           vary={"mass": "20%", "R": "10%"}, out=tmp_path / "mc",
                           progress=False)
    rows = study.to_dataframe()
    assert len(rows) == 10 and rows["C_f_mm"].nunique() == 10  # ten different plants
    stats = study.statistics_dataframe()
    assert stats["runs"].tolist() == [10]
    assert stats["C_f_median_mm"].iloc[0] == pytest.approx(np.median(rows["C_f_mm"]))
    assert len(repr(study)) < 500 and "<table>" in study._repr_html_()
    # a second call on the same folder simulates nothing
    again = lc.monte_carlo(experiment.replace({"sim.duration": 0.2}), plants=10,
                           vary={"mass": "20%", "R": "10%"}, out=tmp_path / "mc",
                           progress=False)
    assert again.simulated == 0 and again.reused == 10
    # a sweep from Python: γ reaches the law
    swept = lc.sweep(experiment.replace({"sim.duration": 0.2}), {"law.gamma": [1e3, 1e5]},
                     out=tmp_path / "sweep", progress=False)
    costs = {row["law.gamma"]: row["C_f_mm"] for row in swept.rows}
    assert set(costs) == {1e3, 1e5} and costs[1e3] != costs[1e5]
    # 6. plot the loaded run and a comparison
    figure = lc.present.plots.plot_overview(loaded)
    assert len(figure.axes) == 4
    compare = lc.present.plots.plot_compare({"saved": loaded, "again": result})
    labels = [line.get_label() for line in compare.axes[0].get_lines()]
    assert labels[0].startswith("saved") and labels[1].startswith("again")

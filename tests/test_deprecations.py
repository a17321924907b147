"""The paths and names of lcp-control 0.1 still work for one release, each with a
DeprecationWarning that names its new place, and give the very objects of the new place."""

from __future__ import annotations

import importlib
import sys
import warnings

import numpy as np
import pytest

import lcp_control as lc
from lcp_control import _moved


@pytest.mark.parametrize(("old", "new"), sorted(_moved.MOVED.items()))
def test_an_old_module_path_warns_and_is_the_new_module(old, new, monkeypatch):
    monkeypatch.delitem(sys.modules, old, raising=False)
    with pytest.warns(DeprecationWarning, match=rf"^{old} is now {new};") as record:
        module = importlib.import_module(old)
    assert module is importlib.import_module(new)
    assert module.__spec__.name == new  # the new module keeps its own spec
    assert record[0].filename == __file__ or "importlib" in record[0].filename


def test_the_warning_points_at_the_importing_line(monkeypatch):
    monkeypatch.delitem(sys.modules, "lcp_control.scenarios", raising=False)
    with pytest.warns(DeprecationWarning) as record:
        from lcp_control.scenarios import Setup  # noqa: F401
    assert record[0].filename == __file__


def test_an_old_module_read_as_an_attribute_warns(monkeypatch):
    # an import of the old path (an earlier test) binds it on the package: unbind it
    monkeypatch.delattr(lc, "viewer", raising=False)
    with pytest.warns(DeprecationWarning, match=r"lcp_control.viewer is now "
                                                r"lcp_control.present.viewer"):
        viewer = lc.viewer
    assert viewer is importlib.import_module("lcp_control.present.viewer")


@pytest.mark.parametrize(("old", "target"), sorted(lc.RENAMED_NAMES.items()))
def test_an_old_name_warns_and_is_the_new_object(old, target):
    module, _, name = target.partition(":")
    with pytest.warns(DeprecationWarning, match=rf"lcp_control.{old} is now {module}.{name}"):
        value = getattr(lc, old)
    assert value is getattr(importlib.import_module(module), name)


@pytest.mark.parametrize(("where", "old", "new"), [
    ("lcp_control.controllers", "LegendreRobustController", "LegendreRobustLaw"),
    ("lcp_control.controllers.legendre", "LegendreRobustController", "LegendreRobustLaw"),
    ("lcp_control.controllers.controller", "Controller", "Law"),
    ("lcp_control.law_registry", "Law", "RegisteredLaw"),
    ("lcp_control.trajectories", "Trajectory", "TaskPath"),
    ("lcp_control.study", "RunSpec", "PlannedRun"),
    ("lcp_control.sim.engine", "simulate_batch", "simulate_loops"),
    ("lcp_control.engine", "simulate_batch", "simulate_loops"),
])
def test_an_old_name_in_an_old_module_still_imports(where, old, new):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        module = importlib.import_module(where)
    with pytest.warns(DeprecationWarning, match=rf"\.{old} is now .*\.{new};"):
        value = getattr(module, old)
    assert value.__name__ == new


def test_a_name_that_never_existed_is_an_attribute_error():
    with pytest.raises(AttributeError, match=r"module 'lcp_control' has no attribute 'Controler'"):
        lc.Controler  # noqa: B018
    with pytest.raises(ImportError):
        importlib.import_module("lcp_control.trajectorys")


def test_a_law_written_with_voltages_warns_and_runs_as_batch_voltage(scara):
    with pytest.warns(DeprecationWarning, match=r"^Old.voltages is now Old.batch_voltage") as seen:
        class Old(lc.PythonLaw):
            feedback = ("q",)

            def voltages(self, t, inputs, state):
                return -2.0 * inputs.q

    assert seen[0].filename == __file__  # the warning points at the class statement
    law = Old()
    assert Old.batch_voltage is Old.__dict__["voltages"]
    experiment = lc.Experiment().replace({"sim.duration": 0.05})
    result = lc.simulate(experiment, law=law)
    # the open-loop check: the recorded command is the law's −2 q at the recorded samples
    np.testing.assert_allclose(result.voltage_command, -2.0 * result.q, atol=1e-12)


def test_simulator_run_is_simulate(scara_plant):
    circle = lc.Circle(center=(0.45, 0.15, 0.37), radius=0.05, period=4.0)
    law = lc.TaskSpaceLaw(lc.NominalModel(scara_plant.robot, scara_plant.motors), kp=20.0)
    simulator = lc.Simulator(scara_plant, law, circle)
    q0 = np.array([0.1, 1.0, 0.1])
    with pytest.warns(DeprecationWarning, match=r"^Simulator.run is now Simulator.simulate"):
        old = simulator.run(0.02, 1e-3, q0)
    new = simulator.simulate(0.02, 1e-3, q0)
    np.testing.assert_array_equal(old.q, new.q)

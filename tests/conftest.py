"""Shared fixtures: the arms (the shipped SCARA, example-robot-data arms, the small URDFs of
``tests/robots``), the SCARA's plant, the short experiment, the paper study's result and a
local Dask cluster.

The arms, the experiment and the study are loaded or run once per session and shared: no test
changes them (a :class:`~lcp_control.Robot`'s methods write only into its own Pinocchio data,
an :class:`~lcp_control.Experiment` is frozen, and the study's rows are handed out as copies).
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

import lcp_control as lc
from lcp_control import study
from lcp_control.experiment import scenarios

ROBOTS = Path(__file__).parent / "robots"


@pytest.fixture(scope="session")
def scara() -> lc.Robot:
    return lc.load_robot("scara")


@pytest.fixture(scope="session")
def ur5() -> lc.Robot:
    """example-robot-data's UR5 (6 joints, tip tool0), by name."""
    return lc.load_robot("ur5")


@pytest.fixture(scope="session")
def panda() -> lc.Robot:
    """example-robot-data's Panda by name: 7 arm joints (its finger mimic group frozen)."""
    return lc.load_robot("panda")


@pytest.fixture(scope="session")
def z1() -> lc.Robot:
    """example-robot-data's Z1, whose URDF states damping and friction on every joint."""
    return lc.load_robot("z1")


@pytest.fixture(scope="session")
def planar2() -> lc.Robot:
    """``tests/robots/planar2.urdf``: two revolute joints in a plane, loaded with axes 'xyz'."""
    return lc.load_robot(ROBOTS / "planar2.urdf")


@pytest.fixture(scope="session")
def continuous3() -> lc.Robot:
    """``tests/robots/continuous3.urdf``: a continuous joint and two others (nq = 4, nv = 3)."""
    return lc.load_robot(ROBOTS / "continuous3.urdf")


@pytest.fixture(scope="session")
def scara_motors(scara) -> lc.MotorSet:
    return lc.MotorSet.for_robot(scara)


@pytest.fixture()
def scara_plant(scara, scara_motors) -> lc.ElectricPlant:
    return lc.ElectricPlant(scara, scara_motors)


@pytest.fixture(scope="session")
def short_experiment() -> lc.Experiment:
    """The paper's experiment cut to 0.2 s (the SCARA, the Legendre law, m = 11); tests
    derive theirs with ``.replace`` and ``.with_scenario``."""
    return lc.Experiment().replace({"sim.duration": 0.2})


@pytest.fixture(scope="session")
def _paper_study(tmp_path_factory) -> study.StudyResult:
    plan = study.plan_runs(lc.Experiment(), scenarios.paper_study())
    return study.run_study(plan, tmp_path_factory.mktemp("paper-study"), ensemble=True)


@pytest.fixture()
def paper_study_rows(_paper_study) -> dict[str, dict]:
    """The rows of the paper's study (the default 10 s experiment, every cell with its start
    ensemble, ``lcp_control.study.ensemble``) by run name, run once per session; each test
    gets its own copy."""
    return {row["name"]: copy.deepcopy(row) for row in _paper_study.rows}


@pytest.fixture()
def rng() -> np.random.Generator:
    return np.random.default_rng(1234)


def random_configuration(robot: lc.Robot, rng: np.random.Generator) -> np.ndarray:
    """A configuration inside the limits (finite ones), uniformly drawn."""
    lo, hi = robot.lower_limits, robot.upper_limits
    lo = np.where(np.isfinite(lo), lo, -np.pi)
    hi = np.where(np.isfinite(hi), hi, np.pi)
    return rng.uniform(lo, hi)


@pytest.fixture()
def dask_scheduler() -> str:
    """Address of a two-worker Dask cluster on the loopback address, ports chosen by the
    system (port 0), so no fixed port can collide; skips without the ``distributed`` extra."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", scheduler_port=0,
                                  dashboard_address=None) as cluster:
        yield cluster.scheduler_address

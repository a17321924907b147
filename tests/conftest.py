"""Shared fixtures: the shipped SCARA and its plant, a local Dask cluster."""

from __future__ import annotations

import numpy as np
import pytest

import lcp_control as lc


@pytest.fixture(scope="session")
def scara() -> lc.Robot:
    return lc.load_robot("scara")


@pytest.fixture(scope="session")
def scara_motors(scara) -> lc.MotorSet:
    return lc.MotorSet.for_robot(scara)


@pytest.fixture()
def scara_plant(scara, scara_motors) -> lc.ElectricPlant:
    return lc.ElectricPlant(scara, scara_motors)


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

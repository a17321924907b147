"""Shared fixtures: the shipped SCARA and its plant."""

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

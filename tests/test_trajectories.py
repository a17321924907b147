"""Desired paths: velocity is the derivative of position, and the start is smooth."""

from __future__ import annotations

import numpy as np
import pytest

import lcp_control as lc


@pytest.mark.parametrize(
    "traj",
    [
        lc.Circle((0.4, 0.1, 0.3), 0.1, 5.0, ramp=0.5),
        lc.Circle((0.4, 0.1, 0.3), 0.05, 4.0, plane="xz", ramp=1.0, grow=True),
        lc.FigureEight((0.0, 0.3, 0.5), 0.05, 6.0, plane="yz"),
    ],
)
def test_velocity_is_derivative_and_start_is_smooth(traj):
    t = np.linspace(0.0, 8.0, 8001)
    x, v = traj.sample(t)
    fd = np.gradient(x, t, axis=0)
    np.testing.assert_allclose(v[1:-1], fd[1:-1], atol=2e-6)
    np.testing.assert_allclose(v[0], 0.0, atol=1e-12)  # no step in Ẋ_d at t = 0


def test_grown_circle_starts_at_its_centre():
    traj = lc.Circle((0.4, 0.1, 0.3), 0.05, 4.0, grow=True)
    x, _ = traj.sample(np.array([0.0, 10.0]))
    np.testing.assert_allclose(x[0], [0.4, 0.1, 0.3])
    assert np.linalg.norm(x[1] - x[0]) == pytest.approx(0.05)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"radius": -0.1}, "radius=-0.1: expected a finite value > 0"),
        ({"period": 0.0}, "period=0.0: expected a finite value > 0"),
        ({"plane": "xx"}, "plane='xx': expected one of"),
        ({"center": (0.0, 0.0)}, "center=.*expected 3 finite coordinates"),
    ],
)
def test_bad_trajectory_parameters(kwargs, message):
    args = {"center": (0.0, 0.0, 0.0), "radius": 0.1, "period": 1.0} | kwargs
    with pytest.raises(lc.ParameterError, match=message):
        lc.Circle(**args)

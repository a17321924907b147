"""Desired task-space trajectories X_d(t), Ẋ_d(t) in the world frame [m, m/s].

A trajectory only needs ``sample(times) -> (X_d, Ẋ_d)`` with arrays of shape (len(times), 3);
the simulator samples it once on its time grid before the run.

Both shapes here start smoothly: the phase rate rises from 0 to its final value with a quintic
smoothstep over ``ramp`` seconds (continuous acceleration), so there is no step in Ẋ_d at t = 0.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from .exceptions import ParameterError

_PLANES = {"xy": (0, 1), "yz": (1, 2), "xz": (0, 2), "yx": (1, 0), "zy": (2, 1), "zx": (2, 0)}


@runtime_checkable
class Trajectory(Protocol):
    """Anything that gives the desired tip position and velocity at given times."""

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(X_d, Ẋ_d), each of shape (len(times), 3), in metres and metres per second."""
        ...


def smooth_ramp(t: np.ndarray, duration: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quintic smoothstep s(t) rising from 0 to 1 over ``duration``, its integral and slope.

    s(u) = 10u³ − 15u⁴ + 6u⁵ with u = t/duration; returns (s, ∫₀ᵗ s dt, ds/dt).
    ``duration == 0`` gives a step (s = 1 everywhere).
    """
    t = np.asarray(t, dtype=float)
    if duration <= 0.0:
        return np.ones_like(t), t.copy(), np.zeros_like(t)
    u = np.clip(t / duration, 0.0, 1.0)
    s = u**3 * (10.0 - 15.0 * u + 6.0 * u**2)
    integral_u = u**4 * (2.5 - 3.0 * u + u**2)  # ∫₀ᵘ s du
    integral = duration * integral_u + np.maximum(t - duration, 0.0)
    slope = 30.0 * u**2 * (1.0 - u) ** 2 / duration
    return s, integral, slope


class _PlanarCurve(ABC):
    """A closed curve c + ρ(t) (f₁(θ) e₁ + f₂(θ) e₂) traced at angular rate 2π/period."""

    def __init__(
        self,
        center: ArrayLike,
        radius: float,
        period: float,
        plane: str,
        ramp: float,
        phase: float,
        grow: bool,
    ) -> None:
        center = np.asarray(center, dtype=float)
        if center.shape != (3,) or not np.all(np.isfinite(center)):
            raise ParameterError(f"center={center!r}: expected 3 finite coordinates [m]")
        for name, value, low in (("radius", radius, 0.0), ("period", period, 0.0)):
            if not (np.isfinite(value) and value > low):
                raise ParameterError(f"{name}={value!r}: expected a finite value > 0")
        if not (np.isfinite(ramp) and ramp >= 0.0):
            raise ParameterError(f"ramp={ramp!r}: expected a finite duration ≥ 0 [s]")
        if plane not in _PLANES:
            raise ParameterError(f"plane={plane!r}: expected one of {sorted(_PLANES)}")
        self.center = center
        self.radius = float(radius)
        self.period = float(period)
        self.plane = plane
        self.ramp = float(ramp)
        self.phase = float(phase)
        self.grow = bool(grow)

    @abstractmethod
    def _shape(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(f₁, f₂, df₁/dθ, df₂/dθ)."""

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = np.asarray(times, dtype=float)
        omega = 2.0 * np.pi / self.period
        s, s_int, s_dot = smooth_ramp(t, self.ramp)
        theta = self.phase + omega * s_int
        theta_dot = omega * s
        if self.grow:  # the radius grows with the same smoothstep: X_d(0) = center
            rho, rho_dot = self.radius * s, self.radius * s_dot
        else:
            rho, rho_dot = np.full_like(t, self.radius), np.zeros_like(t)
        f1, f2, g1, g2 = self._shape(theta)
        i, j = _PLANES[self.plane]
        xd = np.tile(self.center, (t.size, 1))
        vd = np.zeros((t.size, 3))
        xd[:, i] += rho * f1
        xd[:, j] += rho * f2
        vd[:, i] = rho_dot * f1 + rho * theta_dot * g1
        vd[:, j] = rho_dot * f2 + rho * theta_dot * g2
        return xd, vd


class Circle(_PlanarCurve):
    """Circle of ``radius`` [m] about ``center`` in ``plane``, one turn per ``period`` [s].

    With ``grow=False`` (default) the path starts on the circle at angle ``phase`` and only
    the speed ramps up. With ``grow=True`` the radius ramps up too, so the path starts at
    ``center`` itself: use it to circle around the tip's initial position without a jump.
    """

    def __init__(
        self,
        center: ArrayLike,
        radius: float,
        period: float,
        plane: str = "xy",
        ramp: float = 0.5,
        phase: float = 0.0,
        grow: bool = False,
    ) -> None:
        super().__init__(center, radius, period, plane, ramp, phase, grow)

    def _shape(self, theta):
        c, s = np.cos(theta), np.sin(theta)
        return c, s, -s, c

    def __repr__(self) -> str:
        return (
            f"Circle(center={self.center.tolist()}, radius={self.radius}, period={self.period}, "
            f"plane={self.plane!r}, ramp={self.ramp}, grow={self.grow})"
        )


class FigureEight(_PlanarCurve):
    """Lemniscate of Gerono about ``center``: ρ (sin θ, sin θ cos θ); it passes through center.

    Starts at ``center`` (θ = 0), so it needs no radius ramp to start without a jump.
    """

    def __init__(
        self, center: ArrayLike, radius: float, period: float, plane: str = "xy",
        ramp: float = 0.5,
    ) -> None:
        super().__init__(center, radius, period, plane, ramp, 0.0, False)

    def _shape(self, theta):
        s, c = np.sin(theta), np.cos(theta)
        return s, s * c, c, c * c - s * s

    def __repr__(self) -> str:
        return (
            f"FigureEight(center={self.center.tolist()}, radius={self.radius}, "
            f"period={self.period}, plane={self.plane!r}, ramp={self.ramp})"
        )

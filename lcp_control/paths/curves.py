"""Desired task-space trajectories X_d(t), Ẋ_d(t) in the world frame [m, m/s].

A trajectory only needs ``sample(times) -> (X_d, Ẋ_d)`` with arrays of shape (len(times), 3);
the simulator samples it once on its time grid before the run. The toolkit's own paths are
:class:`TaskPath` objects: they also ``describe()`` themselves (a JSON-ready dict for result
rows) and ``check_span(duration)`` (refuse a run longer than the path is defined).

All shapes here start smoothly, from the quintic smoothstep s(u) = 10u³ − 15u⁴ + 6u⁵
(:func:`smoothstep`; s, ds/du and d²s/du² vanish at u = 0 and u = 1 but s = 1 there):

* :class:`Circle`, :class:`FigureEight`: the phase rate rises from 0 to its final value with
  s over ``ramp`` seconds (continuous acceleration), so there is no step in Ẋ_d at t = 0;
* :class:`Waypoints`: straight segments, each traced with s from rest to rest.

Paths from text, CSV files and user functions are in :mod:`lcp_control.paths`.
"""

from __future__ import annotations

import inspect
import math
from abc import ABC, abstractmethod

import numpy as np
from numpy.typing import ArrayLike

from lcp_control.core.deprecation import renamed_attributes
from lcp_control.core.exceptions import ParameterError
from lcp_control.model.robot import PLANES

#: max of ds/du = 30u²(1 − u)² on [0, 1], at u = 1/2.
SMOOTHSTEP_SLOPE_MAX = 15.0 / 8.0
#: max of |d²s/du²| = 60u(1 − u)|1 − 2u| on [0, 1], at u = 1/2 ± √3/6.
SMOOTHSTEP_CURVATURE_MAX = 10.0 / math.sqrt(3.0)


def smoothstep(u: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The quintic smoothstep s(u) = 10u³ − 15u⁴ + 6u⁵ and its first two derivatives in u.

    ``u`` is clipped to [0, 1] (s = 0 before, 1 after, derivatives 0 outside); returns
    (s, ds/du, d²s/du²). Bounds: 0 ≤ ds/du ≤ :data:`SMOOTHSTEP_SLOPE_MAX`,
    |d²s/du²| ≤ :data:`SMOOTHSTEP_CURVATURE_MAX`.
    """
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    s = u**3 * (10.0 - 15.0 * u + 6.0 * u**2)
    slope = 30.0 * u**2 * (1.0 - u) ** 2
    curvature = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)
    return s, slope, curvature


def smooth_ramp(t: np.ndarray, duration: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quintic smoothstep s(t) rising from 0 to 1 over ``duration``, its integral and slope.

    s(u) = 10u³ − 15u⁴ + 6u⁵ with u = t/duration; returns (s, ∫₀ᵗ s dt, ds/dt).
    ``duration == 0`` gives a step (s = 1 everywhere).
    """
    t = np.asarray(t, dtype=float)
    if duration <= 0.0:
        return np.ones_like(t), t.copy(), np.zeros_like(t)
    u = np.clip(t / duration, 0.0, 1.0)
    s, slope_u, _ = smoothstep(u)
    integral_u = u**4 * (2.5 - 3.0 * u + u**2)  # ∫₀ᵘ s du
    integral = duration * integral_u + np.maximum(t - duration, 0.0)
    return s, integral, slope_u / duration


def sample_times(times: ArrayLike) -> np.ndarray:
    """``times`` [s] as a 1-D float array (a single time becomes an array of one)."""
    t = np.atleast_1d(np.asarray(times, dtype=float))
    if t.ndim != 1:
        raise ParameterError(f"times of shape {t.shape}: expected a 1-D array of times [s]")
    return t


def _plain(value: object) -> object:
    """``value`` as JSON-ready Python data (arrays become lists, NumPy scalars floats)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


class TaskPath(ABC):
    """A desired path X_d(t) [m], Ẋ_d(t) [m/s] in the world frame that states what it is.

    Subclasses give :meth:`_sample` (on a 1-D float array of times) and :meth:`describe`;
    :meth:`check_span` refuses a run the path does not cover (by default, none: the path is
    defined for every t).
    """

    #: The path's kind, as ``describe()["kind"]`` and the text form of
    #: :func:`lcp_control.paths.parse_path` name it.
    kind: str

    def sample(self, times: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(X_d [m], Ẋ_d [m/s]) at ``times`` [s], each of shape (len(times), 3), world frame."""
        return self._sample(sample_times(times))

    @abstractmethod
    def _sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(X_d, Ẋ_d) on the 1-D float array ``t``."""

    @abstractmethod
    def describe(self) -> dict:
        """``kind`` and the parameters that rebuild the path, as JSON-ready data (SI units)."""

    def knot_times(self) -> np.ndarray:
        """Times [s] at which the path passes through the points that define it (a waypoint's
        arrival and departure), which a check of the path samples besides its even grid; none
        by default."""
        return np.empty(0)

    def repeats_after(self) -> float:
        """A time [s] after which X_d only repeats what it did before (a closed curve one turn
        after its ramp, waypoints once at rest at the last point): a check of the path need
        not look further. ``inf`` by default (nothing known)."""
        return math.inf

    def check_span(self, duration: float, start: float = 0.0) -> None:
        """Raise :class:`ParameterError` when the path is not defined on [start, start +
        duration] [s]."""
        if not (math.isfinite(duration) and duration >= 0.0 and math.isfinite(start)):
            raise ParameterError(
                f"run from t = {start!r} s for {duration!r} s: expected a finite start and a "
                f"finite duration ≥ 0"
            )


class _PlanarCurve(TaskPath):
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
        if not isinstance(plane, str) or plane not in PLANES:
            raise ParameterError(f"plane={plane!r}: expected one of {sorted(PLANES)}")
        self.center = center
        self.radius = float(radius)
        self.period = float(period)
        self.plane = plane
        self.ramp = float(ramp)
        self.phase = float(phase)
        self.grow = bool(grow)

    def repeats_after(self) -> float:
        """``ramp + period`` [s]: after the ramp θ advances at the constant rate 2π/period, so
        X_d and Ẋ_d repeat with the period."""
        return self.ramp + self.period

    @abstractmethod
    def _shape(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(f₁, f₂, df₁/dθ, df₂/dθ)."""

    def describe(self) -> dict:
        """``kind`` and the constructor's arguments: center [m], radius [m], period [s],
        plane, ramp [s] (and for a circle phase [rad], grow)."""
        names = [name for name in inspect.signature(type(self)).parameters]
        return {"kind": self.kind} | {name: _plain(getattr(self, name)) for name in names}

    def _sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        omega = 2.0 * np.pi / self.period
        s, s_int, s_dot = smooth_ramp(t, self.ramp)
        theta = self.phase + omega * s_int
        theta_dot = omega * s
        if self.grow:  # the radius grows with the same smoothstep: X_d(0) = center
            rho, rho_dot = self.radius * s, self.radius * s_dot
        else:
            rho, rho_dot = np.full_like(t, self.radius), np.zeros_like(t)
        f1, f2, g1, g2 = self._shape(theta)
        i, j = PLANES[self.plane]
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

    kind = "circle"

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

    kind = "figure-eight"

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


class Waypoints(TaskPath):
    """Straight segments through ``points`` [m] (k × 3, world frame), at rest at every point.

    Segment i, from P_i to P_{i+1} (length L_i = ‖P_{i+1} − P_i‖), leaves P_i at its departure
    time d_i and takes T_i seconds, with the quintic time scaling of :func:`smoothstep`:

        X_d(t) = P_i + (P_{i+1} − P_i) s(u),  u = (t − d_i)/T_i ∈ [0, 1],
        ‖Ẋ_d‖ = (L_i/T_i) s'(u) ≤ (15/8) L_i/T_i,   ‖Ẍ_d‖ = (L_i/T_i²) |s''(u)| ≤ (10/√3) L_i/T_i².

    s' and s'' vanish at u = 0 and 1, so the path starts and ends every segment at rest and
    Ẋ_d and Ẍ_d are continuous everywhere (at the joins both are zero). It stops at every point;
    a path that must not stop is a :class:`~lcp_control.paths.CsvPath` or a function.

    Timing, one of:

    * ``durations`` (k − 1 values > 0 [s]): T_i as given;
    * ``v_max`` [m/s] and ``a_max`` [m/s²]: the shortest T_i of this profile within both limits,
      T_i = max((15/8) L_i / v_max, √((10/√3) L_i / a_max)); by the bounds above the speed and
      acceleration never exceed the limits, and the binding one is reached mid-segment.

    ``dwell`` (one value ≥ 0 per point [s], or one for all, default 0) holds each point still
    for that long after arriving: arrival a_0 = 0, d_i = a_i + dwell_i, a_{i+1} = d_i + T_i.
    After the last point (and its dwell) the path holds there for ever.
    """

    kind = "waypoints"

    def __init__(
        self,
        points: ArrayLike,
        *,
        durations: ArrayLike | None = None,
        v_max: float | None = None,
        a_max: float | None = None,
        dwell: ArrayLike | float = 0.0,
    ) -> None:
        points = np.asarray(points, dtype=float)
        if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < 2:
            raise ParameterError(f"points of shape {points.shape}: expected k ≥ 2 rows of 3 "
                                 f"coordinates x, y, z [m]")
        if not np.all(np.isfinite(points)):
            raise ParameterError(f"points={points.tolist()}: expected finite coordinates [m]")
        delta = np.diff(points, axis=0)
        lengths = np.linalg.norm(delta, axis=1)
        if np.any(lengths == 0.0):
            i = int(np.flatnonzero(lengths == 0.0)[0])
            raise ParameterError(f"points[{i}] and points[{i + 1}] coincide at "
                                 f"{points[i].tolist()}: give one point with a dwell to hold it "
                                 f"still")
        count = len(points)
        timed, limited = durations is not None, (v_max is not None or a_max is not None)
        if timed == limited:
            raise ParameterError("Waypoints timing: give either durations (one per segment [s]) "
                                 "or both v_max [m/s] and a_max [m/s²]")
        if timed:
            durations = np.asarray(durations, dtype=float).reshape(-1)
            if durations.shape != (count - 1,) or not np.all(np.isfinite(durations) &
                                                                 (durations > 0.0)):
                raise ParameterError(f"durations={durations.tolist()}: expected {count - 1} "
                                     f"finite times > 0 [s], one per segment")
        else:
            for name, value in (("v_max", v_max), ("a_max", a_max)):
                if value is None or not (math.isfinite(value) and value > 0.0):
                    raise ParameterError(f"{name}={value!r}: expected a finite limit > 0")
            durations = np.maximum(SMOOTHSTEP_SLOPE_MAX * lengths / v_max,
                                   np.sqrt(SMOOTHSTEP_CURVATURE_MAX * lengths / a_max))
        dwell = np.asarray(dwell, dtype=float)
        if dwell.ndim == 0:
            dwell = np.full(count, float(dwell))
        if dwell.shape != (count,) or not np.all(np.isfinite(dwell) & (dwell >= 0.0)):
            raise ParameterError(f"dwell={np.asarray(dwell).tolist()}: expected one finite time "
                                 f"≥ 0 [s] per point ({count}) or one for all")
        self.points = points
        self.durations = durations
        self.dwell = dwell
        self.v_max = None if v_max is None else float(v_max)
        self.a_max = None if a_max is None else float(a_max)
        #: Time of arrival at each point and of departure from it [s].
        self.arrival_times = np.concatenate([[0.0], np.cumsum(dwell[:-1] + durations)])
        self.departure_times = self.arrival_times + dwell
        #: When the path comes to rest for good at the last point [s].
        self.end_time = float(self.departure_times[-1])
        self._delta = delta

    def knot_times(self) -> np.ndarray:
        """The arrival at and departure from every point [s] (ascending, each once)."""
        return np.unique(np.concatenate([self.arrival_times, self.departure_times]))

    def repeats_after(self) -> float:
        """:attr:`end_time` [s]: at rest at the last point from then on."""
        return self.end_time

    def _sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # the segment of each time: the last one that has left its start point (the first before)
        i = np.clip(np.searchsorted(self.departure_times[:-1], t, side="right") - 1,
                    0, len(self.durations) - 1)
        duration = self.durations[i]
        s, slope, _ = smoothstep((t - self.departure_times[i]) / duration)
        xd = self.points[i] + self._delta[i] * s[:, None]
        vd = self._delta[i] * (slope / duration)[:, None]
        return xd, vd

    def describe(self) -> dict:
        """``kind``, points [m], dwell [s], durations [s] (given or chosen), v_max [m/s] and
        a_max [m/s²] (None when the durations were given), arrival times [s]."""
        return {
            "kind": self.kind, "points": self.points.tolist(), "dwell": self.dwell.tolist(),
            "durations": self.durations.tolist(), "v_max": self.v_max, "a_max": self.a_max,
            "arrival_times": self.arrival_times.tolist(),
        }

    def __repr__(self) -> str:
        timing = (f"durations={self.durations.tolist()}" if self.v_max is None
                  else f"v_max={self.v_max}, a_max={self.a_max}")
        return f"Waypoints({self.points.tolist()}, {timing}, dwell={self.dwell.tolist()})"


#: Names of lcp-control 0.1 (DeprecationWarning).
__getattr__ = renamed_attributes(__name__, {
    "Trajectory": "lcp_control.paths.curves:TaskPath",
})

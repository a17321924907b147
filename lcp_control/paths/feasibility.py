"""Can the motors follow a path at all? The voltage that perfect tracking would need.

Along the desired path the joint motion is found by closed-loop inverse kinematics
(q̇ = J⁺ (Ẋ_d + k (X_d − X)), integrated on the configuration manifold). Inverse dynamics of the
electrically driven arm then gives, per joint,

    τ = (D(q) + J_m r⁻²) q̈ + C(q, q̇) q̇ + G(q) + (B_m r⁻² + d) q̇,  I_a = τ / (K_b r⁻¹)   (eq. 2)
    v = R I_a + L İ_a + K_b r⁻¹ q̇                                                  (eq. 4)

with q̈ and İ_a by central differences. A path is feasible when |v| ≤ v_max throughout and every
point is reachable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from lcp_control.core.exceptions import TrajectoryError
from lcp_control.core.linalg import damped_solve
from lcp_control.model.plant import ElectricPlant
from lcp_control.model.robot import Robot
from lcp_control.paths.curves import TaskPath


@dataclass(frozen=True)
class Feasibility:
    """Voltages perfect tracking needs.

    Attributes:
        t: Times [s] (N,).
        q: Joint path (N, nq).
        voltage: Needed voltage per joint [V] (N, nv).
        margin: v_max − max |v| per joint [V]; negative where a joint would saturate.
        path_error: Largest distance [m] between X_d and the inverse-kinematics tip (reachability).
        v_max: Voltage limit per joint [V] (nv,).
    """

    t: np.ndarray
    q: np.ndarray
    voltage: np.ndarray
    margin: np.ndarray
    path_error: float
    v_max: np.ndarray

    @property
    def feasible(self) -> bool:
        return bool(np.all(self.margin >= 0.0))

    def first_excess(self) -> tuple[int, int] | None:
        """(sample, joint) of the earliest needed voltage beyond its limit; None when none is."""
        over = np.argwhere(np.abs(self.voltage) > self.v_max)
        if not over.size:
            return None
        k, j = over[np.argmin(over[:, 0])]
        return int(k), int(j)


def required_voltage(
    plant: ElectricPlant,
    trajectory: TaskPath,
    q0: np.ndarray,
    duration: float,
    dt: float = 1e-3,
    ik_gain: float = 200.0,
) -> Feasibility:
    """Voltages that tracking ``trajectory`` exactly from ``q0`` would need (module docstring)."""
    robot, model = plant.robot, plant.model
    data = model.createData()
    rows = robot.task_axes
    times = np.arange(int(round(duration / dt)) + 1) * dt
    xd, xd_dot = trajectory.sample(times)
    q = np.asarray(q0, dtype=float).copy()
    qs, qdots = np.empty((times.size, model.nq)), np.empty((times.size, model.nv))
    worst = 0.0
    for k in range(times.size):
        x, jac = robot.kinematics(q)
        err = xd[k, rows] - x[rows]
        worst = max(worst, float(np.sqrt(err @ err)))
        j = jac[rows]
        qdot, _ = damped_solve(j, xd_dot[k, rows] + ik_gain * err, 1e-4)  # δ² = 1e-8
        qs[k], qdots[k] = q, qdot
        q = pin.integrate(model, q, qdot * dt)
    qddots = np.gradient(qdots, dt, axis=0)
    m = plant.motors
    current = np.empty_like(qdots)
    rnea = pin.rnea
    for k in range(times.size):
        # τ = D(q) q̈ + C q̇ + G by RNEA, with the armature J_m/r² (Pinocchio adds it)
        tau = rnea(model, data, qs[k], qdots[k], qddots[k])
        current[k] = (tau + plant.damping * qdots[k]) / m.k_r
    di = np.gradient(current, dt, axis=0)
    volts = m.resistance * current + m.inductance * di + m.k_r * qdots
    margin = m.v_max - np.max(np.abs(volts), axis=0)
    return Feasibility(times, qs, volts, margin, worst, m.v_max.copy())


def reach(
    robot: Robot, trajectory: TaskPath, q0: np.ndarray, duration: float, samples: int = 200,
    stop_above: float | None = None, extra_times: np.ndarray | None = None,
    iterations: int = 50, damping: float = 1e-6,
) -> tuple[float, float]:
    """(largest distance [m] from the path to the arm's reach, time [s] where it occurs).

    Inverse kinematics within the joint limits (at most ``iterations`` of them, damping δ² =
    ``damping`` [m²]) from each of ``samples`` path points to the next, starting at ``q0``; the
    distance is on the robot's task axes (an upper bound: the closest point found).
    ``extra_times`` [s] (e.g. a waypoint path's arrivals) are sampled too, in time order with
    the others. With
    ``stop_above``, the scan ends at the first point farther than that from the reach, and
    returns that point's distance and time (a search needs only to know that a path fails, and
    where it starts to).
    """
    times = np.linspace(0.0, duration, samples)
    if extra_times is not None and len(extra_times):
        extra = np.asarray(extra_times, dtype=float)
        times = np.union1d(times, extra[(extra >= 0.0) & (extra <= duration)])
    xd, _ = trajectory.sample(times)
    q, worst, when = np.asarray(q0, dtype=float), 0.0, 0.0
    for t, target in zip(times, xd, strict=True):
        q, residual = robot.inverse_kinematics(target, q, iterations=iterations,
                                               damping=damping)
        if residual > worst:
            worst, when = residual, float(t)
        if stop_above is not None and worst > stop_above:
            break
    return worst, when


#: Inverse-kinematics iterations per sample and their δ² [m²] (δ = 1 cm) when a path fails
#: and is scanned again for the refusal's time and distance (the first scan: 50, 1e-6).
REFUSAL_ITERATIONS = 200
REFUSAL_DAMPING = 1e-4


def point_text(point: np.ndarray) -> str:
    """A path point [m] as a message shows it: ``(0.71, 0.02, 0.37)``, to 0.1 mm."""
    texts = [f"{c:.4f}".rstrip("0").rstrip(".") for c in np.asarray(point, dtype=float)]
    return "(" + ", ".join("0" if text in ("", "-0") else text for text in texts) + ")"


def check_reachable(
    robot: Robot, trajectory: TaskPath, q0: np.ndarray, duration: float, samples: int = 200,
    tolerance: float = 1e-4, extra_times: np.ndarray | None = None,
) -> float:
    """Largest distance [m] from the path to the arm's reach; raises when above ``tolerance``.

    See :func:`reach` (``extra_times`` are sampled too): a path that leaves the workspace is
    reported before any simulation with the time of the worst sample, the path point there and
    its distance from the reach, e.g. "at t = 3.42 s the path point (0.71, 0.02, 0.37) m is
    12.0 mm outside it".
    """
    worst, when = reach(robot, trajectory, q0, duration, samples, extra_times=extra_times)
    if worst > tolerance:
        # the scan's few, lightly damped iterations stall near the stretched-out singularity,
        # about 1 mm short of the closest point and off by a sample or so: the refusal scans
        # again with more damping and iterations, for the worst point's own time and distance
        worst, when = reach(robot, trajectory, q0, duration, samples, extra_times=extra_times,
                            iterations=REFUSAL_ITERATIONS, damping=REFUSAL_DAMPING)
    if worst > tolerance:
        hint = ""
        if robot.nv < robot.task_dim:
            hint = (
                f"; the arm has {robot.nv} degrees of freedom for {robot.task_dim} task axes: "
                f"control only the axes it moves in (axes=...) and put the path in that plane"
            )
        point = trajectory.sample(np.array([when]))[0][0]
        raise TrajectoryError(
            f"the desired path leaves the workspace of {robot.name!r}: at t = {when:.2f} s the "
            f"path point {point_text(point)} m is {worst * 1e3:.1f} mm outside it (the "
            f"closest reachable tip position){hint}"
        )
    return worst


def check_feasible(
    plant: ElectricPlant,
    trajectory: TaskPath,
    q0: np.ndarray,
    duration: float,
    dt: float = 1e-3,
    tolerance: float = 1e-3,
) -> Feasibility:
    """:func:`required_voltage`, raising :class:`TrajectoryError` when the path cannot be run.

    The message names the first joint that would need more than its voltage limit, when, and
    how much; or the largest distance from the path to what the arm can reach.
    """
    report = required_voltage(plant, trajectory, q0, duration, dt)
    if report.path_error > tolerance:
        raise TrajectoryError(
            f"the desired path leaves the workspace of {plant.robot.name!r}: the closest "
            f"reachable tip position is {report.path_error * 1e3:.1f} mm from it"
        )
    excess = report.first_excess()
    if excess is not None:
        k, j = excess
        point = trajectory.sample(report.t[k:k + 1])[0][0]
        raise TrajectoryError(
            f"joint {plant.robot.dof_names[j]!r} would need {report.voltage[k, j]:.1f} V at "
            f"t = {report.t[k]:.3f} s to follow the path, at the path point {point_text(point)} "
            f"m; its limit is ±{plant.v_max[j]:g} V (slow the path down or pick a stronger "
            f"motor or gear)"
        )
    return report

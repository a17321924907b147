"""Fixed-step closed-loop simulation: plant + controller + desired trajectory.

Integrator: classical 4th-order Runge–Kutta with a fixed step ``dt`` on the joint state
(q, q̇, I_a) together with the controller's own state (P̂ for the Legendre law). The
controller is a continuous-time law, so it is evaluated at every RK4 stage, at times
t, t + dt/2 (twice) and t + dt; its inputs there are the stage states' measurements.
Configurations are advanced with ``pinocchio.integrate`` (exact on the joint manifold, so
continuous joints with nq ≠ nv are handled). The current derivative İ_a, when a controller
declares it, is the plant's İ_a at the previous stage (an ideal differentiator cannot see the
voltage it is about to produce: the algebraic loop is broken by one stage).

The step must resolve the electrical time constant L/R (3 ms for the paper's motors);
:func:`check_step` refuses steps that make RK4 unstable on it (dt > 2.785 L/R) and warns
above L/R, where RK4 still is stable but its damping of the current loses accuracy.
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np
import pinocchio as pin

from .controllers.controller import Controller, Inputs
from .exceptions import ParameterError, SimulationDivergedError
from .plant import ElectricPlant
from .result import SimulationResult
from .trajectories import Trajectory

#: RK4's stability limit on the real axis is |λ dt| ≤ 2.785.
_RK4_STABILITY = 2.785
_DIVERGENCE_CHECK_EVERY = 64


def check_step(plant: ElectricPlant, dt: float, duration: float) -> None:
    """Validate dt and duration against the run and the motors' electrical time constant."""
    if isinstance(dt, bool) or not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise ParameterError(f"dt={dt!r}: expected a finite time step > 0 [s]")
    if not (math.isfinite(duration) and duration > 0):
        raise ParameterError(f"duration={duration!r}: expected a finite duration > 0 [s]")
    if dt > duration:
        raise ParameterError(f"dt={dt} s is longer than the run (duration={duration} s)")
    steps = duration / dt
    if abs(steps - round(steps)) > 1e-6 * max(steps, 1.0):
        raise ParameterError(
            f"duration={duration} s is not a whole number of steps dt={dt} s ({steps:.2f}); "
            f"use dt = {duration / max(round(steps), 1):.6g} s"
        )
    tau_e = float(np.min(plant.motors.inductance / plant.motors.resistance))
    if dt > _RK4_STABILITY * tau_e:
        raise ParameterError(
            f"dt={dt} s is too large for the motors: the electrical time constant L/R is "
            f"{tau_e * 1e3:.3g} ms and RK4 is unstable above {_RK4_STABILITY * tau_e:.3g} s; "
            f"use dt ≤ {tau_e:.3g} s"
        )
    if dt > tau_e:
        warnings.warn(
            f"dt={dt} s is coarse against the electrical time constant L/R = {tau_e:.3g} s; "
            f"results may not be converged (check with dt/4)",
            stacklevel=3,
        )


class Simulator:
    """Closed loop of an :class:`ElectricPlant` and a :class:`Controller`.

    Args:
        plant: The true robot + motors.
        controller: Any controller; it receives only the feedback it declares.
        trajectory: Desired task trajectory (sampled once on the stage-time grid).
    """

    def __init__(
        self, plant: ElectricPlant, controller: Controller, trajectory: Trajectory
    ) -> None:
        self.plant = plant
        self.controller = controller
        self.trajectory = trajectory
        robot = plant.robot
        self._axes = robot.task_index
        self._tip = robot.tip_id
        feedback = tuple(controller.feedback)
        self._feedback = feedback
        self._need_x = "x" in feedback
        self._need_jac = "x_dot" in feedback
        self._need_q_dot = "q_dot" in feedback
        self._need_i = "i" in feedback
        self._need_di = "di" in feedback
        self._need_q = "q" in feedback

    # --- the closed-loop vector field ---------------------------------------------------------
    def _rates(self, tick: int, t: float, q, y, dy) -> np.ndarray:
        """Write d/dt of y = (q̇, I_a, controller state) into dy; return the commanded voltage.

        This is the hot path: Pinocchio calls write into the plant's data, the controller
        reads the shared Inputs object, and no array is created besides the small results
        Pinocchio and the controller return.
        """
        nv = self._nv
        inputs = self._inputs
        inputs.t, inputs.tick = t, tick
        inputs.xd = self._xd[tick]
        inputs.xd_dot = self._xd_dot[tick]
        if self._need_x or self._need_jac:  # sensors: the true tip position and velocity
            model, data = self.plant.model, self.plant.data
            if self._need_jac:
                pin.computeJointJacobians(model, data, q)
                jac = pin.getFrameJacobian(model, data, self._tip, pin.LOCAL_WORLD_ALIGNED)
                inputs.x_dot = jac[self._axes] @ y[:nv]
            else:
                pin.forwardKinematics(model, data, q)
            if self._need_x:
                placement = pin.updateFramePlacement(model, data, self._tip)
                inputs.x = placement.translation[self._axes]
        if self._need_q:
            inputs.q = q
        if self._need_q_dot:
            inputs.q_dot = y[:nv]
        if self._need_i:
            inputs.i = y[nv : 2 * nv]
        if self._need_di:
            inputs.di = self._di
        volts = self.controller.voltage(inputs, y[2 * nv :], dy[2 * nv :])
        self.plant.rates(q, y[: 2 * nv], volts, t, dy[: 2 * nv])
        if self._need_di:
            self._di = dy[nv : 2 * nv].copy()
        return volts

    # --- the run --------------------------------------------------------------------------------
    def run(
        self,
        duration: float,
        dt: float,
        q0: np.ndarray,
        qdot0: np.ndarray | None = None,
        current0: np.ndarray | None = None,
        *,
        t0: float = 0.0,
        limit_margin: float = 1.0,
    ) -> SimulationResult:
        """Simulate ``duration`` seconds from rest (or the given state) with step ``dt``.

        Args:
            duration: Length of the run [s].
            dt: RK4 step [s].
            q0: Initial configuration (size nq).
            qdot0, current0: Initial velocity and currents (zeros by default).
            t0: Initial time [s].
            limit_margin: The run counts as diverged when a joint leaves its limits by more
                than this many times its range (or 10 rad / 10 m without limits).

        Raises:
            SimulationDivergedError: With ``.result`` holding the samples before the failure.
        """
        plant, controller = self.plant, self.controller
        check_step(plant, dt, duration)
        nq, nv = plant.nq, plant.nv
        q0 = _vector("q0", q0, nq)
        qdot0 = np.zeros(nv) if qdot0 is None else _vector("qdot0", qdot0, nv)
        current0 = np.zeros(nv) if current0 is None else _vector("current0", current0, nv)
        _check_within_limits(plant.robot, q0)
        steps = int(round(duration / dt))
        times = t0 + dt * np.arange(steps + 1)
        stage_times = t0 + 0.5 * dt * np.arange(2 * steps + 1)  # tick = 2k, 2k+1, 2k+2
        xd, xd_dot = self.trajectory.sample(stage_times)
        self._xd = np.ascontiguousarray(xd[:, self._axes])
        self._xd_dot = np.ascontiguousarray(xd_dot[:, self._axes])
        controller.prepare(stage_times)
        self._inputs = Inputs(self._feedback)
        self._nv = nv
        self._di = np.zeros(nv)

        c0 = np.asarray(controller.initial_state(), dtype=float)
        y = np.concatenate([qdot0, current0, c0])
        q = q0.copy()
        rec = SimulationResult.allocate(
            times, nq, nv, plant.robot.task_dim, c0.size, controller, plant, self.trajectory,
            dt=dt, xd=xd[::2], xd_dot=xd_dot[::2],
        )
        lo, hi = _divergence_box(plant.robot, limit_margin)
        k1, k2, k3, k4 = (np.empty_like(y) for _ in range(4))
        ys = np.empty_like(y)
        model = plant.model
        integrate = pin.integrate
        record = rec.record
        half = 0.5 * dt
        sixth = dt / 6.0
        start = time.perf_counter()
        failure = None
        k = 0
        for k in range(steps + 1):
            t = times[k]
            tick = 2 * k
            volts = self._rates(tick, t, q, y, k1)
            record(k, q, y, volts, controller)
            if k == steps:
                break
            # RK4: stage configurations are q ⊕ (c dt k_q), on the manifold; k_q of a stage
            # is that stage's velocity.
            np.multiply(k1, half, out=ys)
            ys += y
            qs = integrate(model, q, y[:nv] * half)
            self._rates(tick + 1, t + half, qs, ys, k2)
            qdot2 = ys[:nv].copy()
            np.multiply(k2, half, out=ys)
            ys += y
            qs = integrate(model, q, qdot2 * half)
            self._rates(tick + 1, t + half, qs, ys, k3)
            qdot3 = ys[:nv].copy()
            np.multiply(k3, dt, out=ys)
            ys += y
            qs = integrate(model, q, qdot3 * dt)
            self._rates(tick + 2, t + dt, qs, ys, k4)
            q = integrate(model, q, (y[:nv] + 2.0 * (qdot2 + qdot3) + ys[:nv]) * sixth)
            k2 += k3
            k2 *= 2.0
            k2 += k1
            k2 += k4
            k2 *= sixth
            y += k2
            if k % _DIVERGENCE_CHECK_EVERY == 0 or k == steps - 1:
                failure = _divergence(q, y, lo, hi, nv, times[k + 1])
                if failure:
                    break
        rec.finish(k + 1, time.perf_counter() - start)
        if failure is not None:
            rec.diverged = failure
            raise SimulationDivergedError(failure + _HINT, rec)
        return rec


_HINT = (
    ". Likely causes: dt too large for the motors' L/R, gains (K_p, γ) too high, or a voltage "
    "limit too low for the trajectory. The samples before the failure are in .result."
)


def _vector(name: str, value, size: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (size,) or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name}: expected {size} finite numbers, got {np.asarray(value)!r}")
    return arr.copy()


def _check_within_limits(robot, q0: np.ndarray, tolerance: float = 1e-9) -> None:
    if not pin.isNormalized(robot.model, q0, 1e-9):
        raise ParameterError(
            f"initial configuration q0 = {np.round(q0, 6).tolist()} is not a configuration of "
            f"{robot.name!r}: a continuous joint's (cos θ, sin θ) must have unit norm (build it "
            f"with pinocchio.integrate(model, pinocchio.neutral(model), v))"
        )
    lo, hi = robot.lower_limits, robot.upper_limits
    outside = np.flatnonzero((q0 < lo - tolerance) | (q0 > hi + tolerance))
    if outside.size:
        i = int(outside[0])
        raise ParameterError(
            f"initial configuration q0[{i}] = {q0[i]:.6g} is outside the joint limits "
            f"[{lo[i]:.6g}, {hi[i]:.6g}] of {robot.name!r}"
        )


def _divergence_box(robot, margin: float) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = robot.lower_limits, robot.upper_limits
    span = np.where(np.isfinite(hi - lo), hi - lo, 10.0)
    lo = np.where(np.isfinite(lo), lo - margin * span, -np.inf)
    hi = np.where(np.isfinite(hi), hi + margin * span, np.inf)
    return lo, hi


def _divergence(q, y, lo, hi, nv, t) -> str | None:
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(y))):
        bad = [name for name, part in (("q", q), ("q_dot", y[:nv]), ("current", y[nv : 2 * nv]),
                                       ("controller state", y[2 * nv :]))
               if not np.all(np.isfinite(part))]
        return f"simulation diverged at t = {t:.6g} s: non-finite {', '.join(bad)}"
    out = np.flatnonzero((q < lo) | (q > hi))
    if out.size:
        i = int(out[0])
        return (
            f"simulation diverged at t = {t:.6g} s: configuration q[{i}] = {q[i]:.6g} is far "
            f"outside its limits"
        )
    return None


def simulate(
    plant: ElectricPlant,
    controller: Controller,
    trajectory: Trajectory,
    *,
    duration: float,
    dt: float,
    q0: np.ndarray,
    qdot0: np.ndarray | None = None,
    current0: np.ndarray | None = None,
) -> SimulationResult:
    """Run ``controller`` on ``plant`` along ``trajectory`` (see :class:`Simulator`)."""
    return Simulator(plant, controller, trajectory).run(
        duration, dt, q0, qdot0, current0
    )

"""The closed-loop engine: B runs of plant + controller advanced by one compiled RK4 loop.

Every run of a batch is a :class:`ClosedLoop` (its own true plant, controller, path and initial
state), so runs may differ in every per-run quantity: link masses and inertias, motors, the
nominal model, gains, basis kind and size, seeds and initial states. A single run is a batch of
one; :class:`~lcp_control.simulator.Simulator` is that case.

Integrator: classical 4th-order Runge–Kutta with a fixed step ``dt`` on the joint state
(q, q̇, I_a) together with the controller's own state (P̂ for the Legendre law). By default the
controller is a continuous-time law, evaluated at every RK4 stage, at t, t + dt/2 (twice) and
t + dt, on the exact signals of the stage's state; configurations advance with
``pinocchio::integrate`` (exact on the joint manifold, so joints with nq ≠ nv are handled). İ_a,
for a controller that declares ``di``, is the plant's İ_a at the previous stage (an ideal
differentiator cannot see the voltage it is about to produce: the algebraic loop is broken by
one stage).

A run's :class:`~lcp_control.sensing.Sensing` puts measurement chains (noise, bias,
quantisation, sensor bandwidth) and rate estimators between the plant and the law, and its
:class:`~lcp_control.sensing.Sampling` makes the controller digital (sample rate, zero-order
hold, computation delay); see :mod:`lcp_control.sensing`. The signals the law saw are then
recorded at its samples (``SimulationResult.measured``).

The step must resolve the electrical time constant L/R (3 ms for the paper's motors):
:func:`check_step` refuses steps that make RK4 unstable on it (dt > 2.785 L/R) and warns
above L/R, where RK4 still is stable but its damping of the current loses accuracy.

The loop itself is C++ (``lcp_control/csrc/``): Pinocchio's ABA and frame Jacobian on a
model rebuilt from the Python one by :func:`~lcp_control.model_spec.model_spec`, the
built-in laws of :mod:`lcp_control.controllers`, and the recording of every sample (X
included). A controller of one's own, written for one run in Python, is called back at every
stage through :meth:`~lcp_control.controllers.Controller.law`'s adapter: slower, same integrator.
Runs are independent, so ``threads`` workers share a batch and results do not depend on them:
runs whose law is written in Python (they hold the GIL while they evaluate) run one after
another on the first worker, every other run on whichever worker is free. Plants and laws may be
shared between runs; each run has its own workspaces.
"""

from __future__ import annotations

import math
import sys
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from . import _engine
from . import sensing as sensing_model
from .controllers.controller import Controller
from .exceptions import ParameterError, SimulationDivergedError
from .plant import ElectricPlant
from .result import SimulationResult
from .trajectories import Trajectory

#: The memory [GiB] a batch's recorded samples and tabulated inputs may take by default.
MEMORY_BUDGET_GIB = 4.0
#: How often (in steps) runs are checked for divergence.
DIVERGENCE_CHECK_EVERY = 64
_HINT = (
    ". Likely causes: dt too large for the motors' L/R, gains (K_p, γ) too high, or a voltage "
    "limit too low for the trajectory. The samples before the failure are in .result."
)


#: RK4's stability limit on the real axis is |λ dt| ≤ 2.785.
_RK4_STABILITY = 2.785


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
            stacklevel=_outside_package(),
        )


def _outside_package() -> int:
    """The stacklevel of the first caller outside lcp_control, for a warning raised by the
    function that calls this one: the user's line, however deep the toolkit's own calls are."""
    package = str(Path(__file__).parent)
    frame, level = sys._getframe(2), 2
    while frame is not None and frame.f_code.co_filename.startswith(package):
        frame, level = frame.f_back, level + 1
    return level


@dataclass
class ClosedLoop:
    """One run of a batch: a true plant, a controller, a desired path and the initial state.

    Attributes:
        plant: :class:`~lcp_control.plant.ElectricPlant` (the truth).
        controller: Any :class:`~lcp_control.controllers.Controller`.
        trajectory: Desired task path, sampled once on the stage-time grid.
        q0: Initial configuration (size nq); ``qdot0``, ``current0`` default to zeros (nv).
        name: Label of the run (for messages).
        sensing: Measurement chains and rate estimator (None: exact signals, plant rates).
        sampling: Digital control (None: the continuous-time law at every RK4 stage).
    """

    plant: ElectricPlant
    controller: Controller
    trajectory: Trajectory
    q0: np.ndarray
    qdot0: np.ndarray | None = None
    current0: np.ndarray | None = None
    name: str = ""
    sensing: sensing_model.Sensing | None = None
    sampling: sensing_model.Sampling | None = None


def simulate_batch(
    loops: Sequence[ClosedLoop],
    duration: float,
    dt: float,
    *,
    t0: float = 0.0,
    limit_margin: float = 1.0,
    threads: int = 1,
    memory_budget_gib: float = MEMORY_BUDGET_GIB,
) -> list[SimulationResult]:
    """Simulate every closed loop of ``loops`` for ``duration`` seconds with RK4 step ``dt``.

    Args:
        loops: The runs; each may have its own plant, controller, path and initial state.
        duration: Length of every run [s] (a whole number of steps).
        dt: RK4 step [s].
        t0: Initial time [s].
        limit_margin: A run counts as diverged when a joint leaves its limits by more than this
            many times its range (or 10 rad / 10 m without limits).
        threads: Worker threads (runs are independent; results do not depend on it). Runs with
            a law written in Python share the first worker.
        memory_budget_gib: The most memory [GiB] the batch's samples and tables may take; a
            longer batch is refused before anything is allocated (:func:`memory_estimate`).

    Returns:
        One :class:`SimulationResult` per loop, in order. A run that diverged keeps the samples
        before its failure and the message in ``diverged``; the other runs go on.
    """
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ParameterError(f"threads={threads!r}: expected a whole number ≥ 1")
    if not loops:
        return []
    for loop in loops:
        check_step(loop.plant, dt, duration)
    steps = int(round(duration / dt))
    _check_memory(loops, steps, memory_budget_gib)
    times = t0 + dt * np.arange(steps + 1)
    ticks = t0 + 0.5 * dt * np.arange(2 * steps + 1)  # tick = 2k, 2k+1, 2k+2 of step k
    # the times the stages of step k see: t_k, t_k + dt/2 (twice), t_k + dt
    stage_t = np.empty(2 * steps + 1)
    stage_t[0::2] = times
    stage_t[1::2] = times[:-1] + 0.5 * dt
    plants, laws, runs, meta = [], [], [], []
    for loop in loops:
        plant, controller = loop.plant, loop.controller
        robot = plant.robot
        nq, nv = plant.nq, plant.nv
        q0 = _vector("q0", loop.q0, nq)
        qdot0 = np.zeros(nv) if loop.qdot0 is None else _vector("qdot0", loop.qdot0, nv)
        current0 = np.zeros(nv) if loop.current0 is None else _vector("current0", loop.current0, nv)
        _check_within_limits(robot, q0)
        xd, xd_dot = loop.trajectory.sample(ticks)
        axes = robot.task_index
        controller.prepare(ticks)
        c0 = np.asarray(controller.initial_state(), dtype=float).reshape(-1)
        m = c0.size
        lo, hi = _divergence_box(robot, limit_margin)
        n = steps + 1
        sensing = sensing_model.engine_spec(loop.sensing, loop.sampling, robot,
                                            tuple(controller.feedback), dt, steps)
        run = {
            "xd": np.ascontiguousarray(xd[:, axes]),
            "xd_dot": np.ascontiguousarray(xd_dot[:, axes]),
            "phi": _disturbance_table(plant, stage_t),
            "lo": lo, "hi": hi, "q0": q0, "y0": np.concatenate([qdot0, current0, c0]),
            "q": np.empty((n, nq)), "q_dot": np.empty((n, nv)), "current": np.empty((n, nv)),
            "coefficients": np.empty((n, m)), "voltage_command": np.empty((n, nv)),
            "x": np.empty((n, 3)), "bound": np.empty(n), "robust_voltage": np.empty(n),
            "near_singular": np.zeros(n, dtype=bool), "sensing": sensing,
        }
        plants.append(plant.compiled)
        laws.append(controller.law(plant))
        runs.append(run)
        meta.append((xd[::2], xd_dot[::2]))
    start = time.perf_counter()
    outcome = _engine.run_batch(plants, laws, runs, float(t0), float(dt), steps, threads,
                                DIVERGENCE_CHECK_EVERY)
    wall = (time.perf_counter() - start) / len(loops)
    results = []
    _raise_failures(loops, [error for *_, error in outcome])
    for loop, run, (xd, xd_dot), (samples, kind, index, t_fail, value, _) in zip(
        loops, runs, meta, outcome, strict=True
    ):
        cut = slice(0, samples)
        measured, t_sample = _measurements(run["sensing"], times, samples)
        results.append(SimulationResult(
            t=times[cut].copy(), q=run["q"][cut], q_dot=run["q_dot"][cut],
            current=run["current"][cut], voltage_command=run["voltage_command"][cut],
            coefficients=run["coefficients"][cut], bound=run["bound"][cut],
            robust_voltage=run["robust_voltage"][cut], near_singular=run["near_singular"][cut],
            x=run["x"][cut], xd=xd[cut].copy(), xd_dot=xd_dot[cut].copy(), dt=float(dt),
            v_max=loop.plant.v_max.copy(), feedback=tuple(loop.controller.feedback),
            controller=loop.controller.describe(), task_axes=loop.plant.robot.task_axes.copy(),
            wall_time=wall, diverged=_failure(kind, index, t_fail, value),
            measured=measured, t_sample=t_sample, sensing=_sensing_parameters(loop),
        ))
    return results


def memory_estimate(loop: ClosedLoop, steps: int) -> float:
    """Bytes a run of ``steps`` RK4 steps takes in recorded samples and tabulated inputs.

    Per sample (steps + 1): q, q̇, I_a, the commanded voltage, the law's state, X, the bound,
    ‖u_r‖, the near-singular flag and the sample times; per stage tick (2 steps + 1): X_d and
    Ẋ_d (3-D and task rows), their times, φ(t) and a tabulated basis ξ(t) (a law's state size
    stands for its terms); for a run with sensing, the six recorded signals and their noise.
    """
    robot, nv = loop.plant.robot, loop.plant.nv
    m = loop.controller.state_size
    per_sample = loop.plant.nq + 3 * nv + m + 3 + 3 + 0.125
    per_tick = 6 + 2 * robot.task_dim + 2 + nv + m
    if loop.sensing is not None or loop.sampling is not None:
        per_sample += 2 * (2 * robot.task_dim + loop.plant.nq + 3 * nv)
    return 8.0 * ((steps + 1) * per_sample + (2 * steps + 1) * per_tick)


def _check_memory(loops: Sequence[ClosedLoop], steps: int, budget_gib: float) -> None:
    total = sum(memory_estimate(loop, steps) for loop in loops) / 2**30
    if total > budget_gib:
        raise ParameterError(
            f"{len(loops)} run{'s' if len(loops) > 1 else ''} of {steps} steps would take about "
            f"{total:.3g} GiB of samples and tables, more than the budget of {budget_gib:g} GiB "
            f"(memory_budget_gib): shorten the run, take a larger dt, or split the batch"
        )


def simulate_one(loop: ClosedLoop, duration: float, dt: float, **options) -> SimulationResult:
    """One run; raises :class:`SimulationDivergedError` (with ``.result``) when it diverges."""
    [result] = simulate_batch([loop], duration, dt, **options)
    if result.diverged is not None:
        raise SimulationDivergedError(result.diverged + _HINT, result)
    return result


def _measurements(spec: dict | None, times: np.ndarray, samples: int
                  ) -> tuple[dict[str, np.ndarray] | None, np.ndarray | None]:
    """The signals the law saw at its samples (declared ones; NaN rows past a divergence cut)
    and the sample times [s]; (None, None) for exact continuous-time feedback."""
    if spec is None:
        return None, None
    every = spec["sample_every"] or 1
    t_sample = times[:samples:every].copy()
    rows = t_sample.size
    measured = {name: spec[f"measured_{name}"][:rows] for name in sensing_model.RECORDED}
    return {k: v for k, v in measured.items() if not np.all(np.isnan(v))}, t_sample


def _sensing_parameters(loop: ClosedLoop) -> dict:
    """Sensor, estimator and sampling parameters of a run, for its result."""
    sensing = loop.sensing or sensing_model.Sensing()
    sampling = loop.sampling
    return {**sensing.describe(), "rate": None if sampling is None else sampling.rate,
            "delay": 0 if sampling is None else sampling.delay}


def disturbance_table(disturbance, times: np.ndarray, nv: int) -> np.ndarray:
    """φ(t) [V] of ``disturbance`` at ``times`` (len(times) × nv), checked."""
    if hasattr(disturbance, "table"):
        table = np.asarray(disturbance.table(times), dtype=float)
    else:
        table = np.array([np.asarray(disturbance(float(t)), dtype=float) for t in times])
    if table.shape[1:] != (nv,) or table.shape[0] != len(times):
        raise ParameterError(f"disturbance φ(t) returned shape {table.shape[1:]}: expected "
                             f"({nv},), one voltage [V] per motor")
    if not np.all(np.isfinite(table)):
        t = times[np.flatnonzero(~np.all(np.isfinite(table), axis=1))[0]]
        raise ParameterError(f"disturbance φ(t) is not finite at t = {t:.6g} s")
    return np.ascontiguousarray(table)


def _disturbance_table(plant, stage_t: np.ndarray) -> np.ndarray | None:
    """φ(t) [V] at every stage time (ticks × nv), or None without a disturbance."""
    if plant.disturbance is None:
        return None
    return disturbance_table(plant.disturbance, stage_t, plant.nv)


def _raise_failures(loops: Sequence[ClosedLoop], errors: Sequence[BaseException | None]) -> None:
    """Raise the first run's exception (a law that raised, a malformed input), with a note
    naming its run and one for every other run that failed; the others ran to the end."""
    failed = [(k, error) for k, error in enumerate(errors) if error is not None]
    if not failed:
        return
    def label(k: int) -> str:
        return f"run {k}" + (f" ({loops[k].name!r})" if loops[k].name else "")
    first, error = failed[0]
    error.add_note(f"in {label(first)} of a batch of {len(loops)}")
    for k, other in failed[1:]:
        error.add_note(f"{label(k)} failed too: {type(other).__name__}: {other}")
    raise error


def _failure(kind: int, index: int, t: float, value: float) -> str | None:
    if kind == 0:
        return None
    if kind == _engine.FAILURE_NON_FINITE:
        parts = [name for name, bit in _engine.NON_FINITE.items() if index & bit]
        return f"simulation diverged at t = {t:.6g} s: non-finite {', '.join(parts)}"
    return (f"simulation diverged at t = {t:.6g} s: configuration q[{index}] = {value:.6g} is "
            f"far outside its limits")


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
    return np.ascontiguousarray(lo, dtype=float), np.ascontiguousarray(hi, dtype=float)

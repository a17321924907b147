"""The closed-loop engine: B runs of plant + controller advanced by one compiled RK4 loop.

Every run of a batch is a :class:`ClosedLoop` (its own true plant, controller, path and initial
state), so runs may differ in every per-run quantity: link masses and inertias, motors, the
nominal model, gains, basis kind and size, seeds and initial states. A single run is a batch of
one; :class:`~lcp_control.sim.simulator.Simulator` is that case.

Integrator: classical 4th-order Runge–Kutta with a fixed step ``dt`` on the joint state
(q, q̇, I_a) together with the controller's own state (P̂ for the Legendre law) and the drive's
states (θ, θ̇ of a flexible gear, LuGre's bristles z, the energy terms;
:mod:`lcp_control.model.drive`,
``SimulationResult.drive_state``). By default the controller is a continuous-time law,
evaluated at every RK4 stage, at t, t + dt/2 (twice) and t + dt, on the exact signals of the
stage's state; configurations advance with
``pinocchio::integrate`` (exact on the joint manifold, so joints with nq ≠ nv are handled). İ_a,
for a controller that declares ``di``, is the plant's İ_a at the previous stage (an ideal
differentiator cannot see the voltage it is about to produce: the algebraic loop is broken by
one stage).

A run's :class:`~lcp_control.sim.sensing.Sensing` puts measurement chains (noise, bias,
quantisation, sensor bandwidth) and rate estimators between the plant and the law, and its
:class:`~lcp_control.sim.sensing.Sampling` makes the controller digital (sample rate, zero-order
hold, computation delay); see :mod:`lcp_control.sim.sensing`. The signals the law saw are then
recorded at its samples (``SimulationResult.measured``).

The step must resolve the electrical time constant L/R (3 ms for the paper's motors):
:func:`check_step` refuses steps that make RK4 unstable on it (dt > 2.785 L/R) and warns
above L/R, where RK4 still is stable but its damping of the current loses accuracy. Every run
that enters :func:`simulate_loops` (so every :class:`~lcp_control.sim.simulator.Simulator` run and
every study) is checked by :func:`check_loop`: dt against L/R, and the drive's friction, LuGre
bristle and gear spring against RK4's stability at dt, each named by its field with the dt
that would do.

A law that raises in its step, or returns a wrong shape, stops its own runs; the other runs of
the batch go to their end, and :class:`~lcp_control.core.exceptions.RunsFailedError` carries their
results with the failures.

The loop itself is C++ (``lcp_control/csrc/``): Pinocchio's ABA and frame Jacobian on a
model rebuilt from the Python one by :func:`~lcp_control.model.model_spec.model_spec`, the
built-in laws of :mod:`lcp_control.control`, and the recording of every sample (X
included). A law written in Python (:mod:`lcp_control.control.python_law`) is called back with
arrays over the runs that share it: the engine advances those runs in lock-step and calls the
law once per stage for all of them, with the inputs it declared (feedback, and Ĵ, X̃, μ,
Ĵ⁻¹(Ẋ_d + K_p X̃) computed in C++). Runs are independent, so ``threads`` workers share a batch
and results do not depend on them: each lock-step group is split into one part per worker
(their Python calls take turns on the GIL, their C++ runs at once), and every other run goes
to whichever worker is free. Plants and laws may be shared between runs; each run has its own
workspaces.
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

from lcp_control import _engine
from lcp_control.control.law import Law
from lcp_control.core.deprecation import renamed_attributes
from lcp_control.core.exceptions import ParameterError, RunsFailedError, SimulationDivergedError
from lcp_control.core.imports import source_sha256
from lcp_control.core.time_grid import stage_times, tick_times
from lcp_control.model.plant import ElectricPlant
from lcp_control.paths.curves import TaskPath
from lcp_control.sim import metrics
from lcp_control.sim import sensing as sensing_model
from lcp_control.sim.result import SimulationResult, check_state_name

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


def check_loop(loop: ClosedLoop, duration: float, dt: float) -> None:
    """Refuse a run the engine cannot integrate: ``dt`` and ``duration`` against the run and
    the motors' L/R (:func:`check_step`), and the drive's friction, LuGre bristle and gear
    spring against RK4's stability at ``dt`` with the link inertia at the run's q0
    (:meth:`~lcp_control.model.plant.ElectricPlant.check_step`; the message names the
    :class:`~lcp_control.model.drive.Friction` or :class:`~lcp_control.model.drive.Flexibility`
    field and the dt that would do). Every way into the engine (a :class:`ClosedLoop` batch,
    :class:`~lcp_control.sim.simulator.Simulator`, a study) passes here."""
    check_step(loop.plant, dt, duration)
    q0 = _vector("q0", loop.q0, loop.plant.nq)
    loop.plant.check_step(dt, q0)


def _outside_package() -> int:
    """The stacklevel of the first caller outside lcp_control, for a warning raised by the
    function that calls this one: the user's line, however deep the toolkit's own calls are."""
    package = str(Path(__file__).parents[1])  # lcp_control/
    frame, level = sys._getframe(2), 2
    while frame is not None and frame.f_code.co_filename.startswith(package):
        frame, level = frame.f_back, level + 1
    return level


@dataclass
class ClosedLoop:
    """One run of a batch: a true plant, a controller, a desired path and the initial state.

    Attributes:
        plant: :class:`~lcp_control.model.plant.ElectricPlant` (the truth).
        controller: Any :class:`~lcp_control.control.Law`.
        trajectory: Desired task path, sampled once on the stage-time grid.
        q0: Initial configuration (size nq); ``qdot0``, ``current0`` default to zeros (nv).
        name: Label of the run (for messages).
        sensing: Measurement chains and rate estimator (None: exact signals, plant rates).
        sampling: Digital control (None: the continuous-time law at every RK4 stage).
        law_state0: The law's state at t₀ (None: its ``initial_state()``).
        drive_state0: The drive's states at t₀, as ``drive_state`` records them (None: the
            plant's ``initial_drive_state``, the spring and bristles relaxed).
        settled: The initial state is one a loop reached itself (a settled start,
            :func:`lcp_control.experiment.run.settled_start`): q0 is not refused for lying outside
            the joint limits, where the arm may have sagged to.
    """

    plant: ElectricPlant
    controller: Law
    trajectory: TaskPath
    q0: np.ndarray
    qdot0: np.ndarray | None = None
    current0: np.ndarray | None = None
    name: str = ""
    sensing: sensing_model.Sensing | None = None
    sampling: sensing_model.Sampling | None = None
    law_state0: np.ndarray | None = None
    drive_state0: np.ndarray | None = None
    settled: bool = False


def simulate_loops(
    loops: Sequence[ClosedLoop],
    duration: float,
    dt: float,
    *,
    t0: float = 0.0,
    limit_margin: float = 1.0,
    threads: int = 1,
    memory_budget_gib: float = MEMORY_BUDGET_GIB,
    record_every: int = 1,
    chunk_steps: int | None = None,
) -> list[SimulationResult]:
    """Simulate every closed loop of ``loops`` for ``duration`` seconds with RK4 step ``dt``.

    Args:
        loops: The runs; each may have its own plant, controller, path and initial state.
        duration: Length of every run [s] (a whole number of steps).
        dt: RK4 step [s].
        t0: Initial time [s].
        limit_margin: A run counts as diverged when a joint leaves its limits by more than this
            many times its range (or 10 rad / 10 m without limits).
        threads: Worker threads (runs are independent; results do not depend on it). The runs
            sharing a Python law advance in lock-step, one part per worker.
        memory_budget_gib: The most memory [GiB] the batch's recorded samples and one chunk's
            tables may take; a longer batch is refused before anything is allocated
            (:func:`memory_estimate`).
        record_every: Keep every ``record_every``-th step's sample (from t₀) in the result;
            the metrics are computed on every step all the same, chunk by chunk.
        chunk_steps: Steps per call of the compiled engine (default :data:`CHUNK_STEPS`, or
            the whole run if shorter). Each chunk's tables (X_d, φ, the law's ξ, noise) are
            built for it alone, so memory does not grow with the run; the results do not
            depend on it (a whole number of controller samples under digital control).

    Returns:
        One :class:`SimulationResult` per loop, in order. A run that diverged keeps the samples
        before its failure and the message in ``diverged``; the other runs go on.

    Raises:
        ParameterError: a run the engine cannot integrate (:func:`check_loop`, naming the run
            of a batch), before anything runs.
        RunsFailedError: a law raised in its step, or returned a wrong shape
            (:class:`~lcp_control.core.exceptions.LawOutputError`): that law's runs stopped and
            every other run went to its end; ``.results`` holds theirs (None for the failed
            runs), ``.errors`` each failed run's exception by index (:func:`simulate_one`
            raises the law's own exception instead).
    """
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ParameterError(f"threads={threads!r}: expected a whole number ≥ 1")
    for name, value in (("record_every", record_every), ("chunk_steps", chunk_steps)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int)
                                  or value < 1):
            raise ParameterError(f"{name}={value!r}: expected a whole number ≥ 1")
    if not loops:
        return []
    for k, loop in enumerate(loops):
        try:
            check_loop(loop, duration, dt)
        except ParameterError as exc:
            if len(loops) == 1:
                raise
            raise ParameterError(f"{_label(loops, k)}: {exc}") from None
    steps = int(round(duration / dt))
    chunk = _chunk_length(loops, steps, dt, chunk_steps)
    _check_memory(loops, steps, memory_budget_gib, record_every, chunk)
    runs = [_RunRecord(loop, steps, t0, dt, record_every, limit_margin) for loop in loops]
    batch = _engine.Batch([loop.plant.compiled for loop in loops], float(t0), float(dt), steps,
                          threads, DIVERGENCE_CHECK_EVERY)
    wall = 0.0
    for begin in range(0, steps, chunk):
        end = min(begin + chunk, steps)
        if not any(run.running for run in runs):
            break
        # a run that has stopped takes no tables and no law (the engine skips it)
        specs = [run.chunk_spec(begin, end) if run.running else {} for run in runs]
        laws = [run.loop.controller.compiled(run.loop.plant) if run.running else None
                for run in runs]
        start = time.perf_counter()
        outcome = batch.advance(laws, specs, end)
        wall += time.perf_counter() - start
        for run, (rows, kind, index, t_fail, value, error) in zip(runs, outcome, strict=True):
            if error is not None and run.error is None:
                run.stop(error)  # its law raised: this run is over, the others go on
            elif run.running:
                run.take(begin, rows, end, kind, index, t_fail, value)
    results = [None if run.error is not None else run.result(wall / len(loops))
               for run in runs]
    _raise_failures(loops, [run.error for run in runs], results)
    return results


#: Steps per call of the compiled engine in a long run (its tables are built per chunk).
CHUNK_STEPS = 2**15


def _chunk_length(loops: Sequence[ClosedLoop], steps: int, dt: float,
                  chunk_steps: int | None) -> int:
    """Steps per chunk: a whole number of every loop's controller samples."""
    chunk = min(steps, CHUNK_STEPS if chunk_steps is None else chunk_steps)
    every = math.lcm(*(loop.sampling.every(dt) if loop.sampling is not None else 1
                       for loop in loops))
    if chunk < steps and chunk % every:
        if chunk_steps is not None:
            raise ParameterError(f"chunk_steps={chunk_steps}: expected a multiple of the "
                                 f"controller's sample period, {every} steps")
        chunk = max(every, chunk - chunk % every)
    return chunk


class _RunRecord:
    """One run of a batch across its chunks: its tables per chunk, its decimated recording,
    its streamed metrics and how it ended."""

    def __init__(self, loop: ClosedLoop, steps: int, t0: float, dt: float, record_every: int,
                 limit_margin: float) -> None:
        plant, controller = loop.plant, loop.controller
        robot = plant.robot
        nq, nv = plant.nq, plant.nv
        self.loop, self.steps, self.t0, self.dt, self.every = loop, steps, t0, dt, record_every
        self.q0 = _vector("q0", loop.q0, nq)
        qdot0 = np.zeros(nv) if loop.qdot0 is None else _vector("qdot0", loop.qdot0, nv)
        current0 = np.zeros(nv) if loop.current0 is None else _vector("current0", loop.current0, nv)
        if not loop.settled:
            _check_within_limits(robot, self.q0)
        check_state_name(controller.state)
        c0 = np.asarray(controller.initial_state(), dtype=float).reshape(-1)
        if loop.law_state0 is not None:
            c0 = _vector("law_state0", loop.law_state0, c0.size)
        self.m = m = c0.size
        drive0 = plant.initial_drive_state(self.q0, qdot0)  # θ, θ̇, z, energies (drive.py)
        if loop.drive_state0 is not None:
            drive0 = _vector("drive_state0", loop.drive_state0, drive0.size)
        self.y0 = np.concatenate([qdot0, current0, c0, drive0])
        ne = drive0.size
        self.lo, self.hi = _divergence_box(robot, limit_margin)
        rows = steps // record_every + 1
        self.kept = {
            "t": np.empty(rows), "q": np.empty((rows, nq)), "q_dot": np.empty((rows, nv)),
            "current": np.empty((rows, nv)), "law_state": np.empty((rows, m)),
            "voltage_command": np.empty((rows, nv)), "x": np.empty((rows, 3)),
            "xd": np.empty((rows, 3)), "xd_dot": np.empty((rows, 3)), "bound": np.empty(rows),
            "robust_voltage": np.empty(rows), "near_singular": np.zeros(rows, dtype=bool),
            "drive_state": np.empty((rows, ne)),
        }
        self.n_kept = 0
        times = t0 + dt * np.array([0.0, steps])
        settled = times[0] + (1.0 - metrics.SETTLED_FRACTION) * (times[-1] - times[0])
        self.metrics = metrics.RunMetrics(settled, plant.v_max,
                                          state_key=controller.state.max_key)
        self.noise = sensing_model.NoiseStreams(loop.sensing)
        self.measured: dict[str, list[np.ndarray]] = {}
        self.t_sample: list[np.ndarray] = []
        self.running, self.failure = True, None
        #: The exception that stopped the run (its law raised or returned a wrong shape).
        self.error: BaseException | None = None

    def stop(self, error: BaseException) -> None:
        """End the run on ``error`` (raised by its law); its samples are dropped."""
        self.running, self.error = False, error

    def chunk_spec(self, begin: int, end: int) -> dict:
        """The engine's run dict of steps begin..end: tables on the chunk's stage ticks,
        buffers for its samples (the controller prepared on its ticks)."""
        loop, plant, dt = self.loop, self.loop.plant, self.dt
        robot = plant.robot
        ticks = tick_times(self.t0, dt, begin, end)
        xd, xd_dot = loop.trajectory.sample(ticks)
        self.xd, self.xd_dot = xd[::2], xd_dot[::2]
        loop.controller.prepare(ticks)
        n, nq, nv, m = end - begin + 1, plant.nq, plant.nv, self.m
        axes = robot.task_index
        self.buffers = {  # the engine's names (csrc/spec.cpp): the law's state is "coefficients"
            "q": np.empty((n, nq)), "q_dot": np.empty((n, nv)), "current": np.empty((n, nv)),
            "coefficients": np.empty((n, m)), "voltage_command": np.empty((n, nv)),
            "x": np.empty((n, 3)), "bound": np.empty(n), "robust_voltage": np.empty(n),
            "near_singular": np.zeros(n, dtype=bool),
            "drive_state": np.empty((n, plant.drive_state_size)),
        }
        self.sensing = sensing_model.engine_spec(
            loop.sensing, loop.sampling, robot, tuple(loop.controller.feedback), dt,
            end - begin, self.noise, final=end == self.steps)
        return {
            "xd": np.ascontiguousarray(xd[:, axes]),
            "xd_dot": np.ascontiguousarray(xd_dot[:, axes]),
            "phi": _disturbance_table(plant, stage_times(self.t0, dt, begin, end)),
            "lo": self.lo, "hi": self.hi, "q0": self.q0, "y0": self.y0,
            **self.buffers, "sensing": self.sensing,
        }

    def take(self, begin: int, rows: int, end: int, kind: int, index: int, t_fail: float,
             value: float) -> None:
        """Keep a finished chunk: stream its samples into the metrics, keep every
        ``record_every``-th, and note how the run ended."""
        b = self.buffers
        cut = slice(0, rows)
        k = begin + np.arange(rows)
        t = self.t0 + self.dt * k
        axes = self.loop.plant.robot.task_axes
        xd, xd_dot = self.xd[cut], self.xd_dot[cut]
        error = metrics.error_norm(xd[:, axes], b["x"][cut][:, axes])
        self.metrics.update(t, error, b["voltage_command"][cut],
                            near_singular=b["near_singular"][cut],
                            law_state=b["coefficients"][cut], bound=b["bound"][cut],
                            robust_voltage=b["robust_voltage"][cut])
        keep = np.flatnonzero(k % self.every == 0)
        dest = slice(self.n_kept, self.n_kept + keep.size)
        self.kept["t"][dest] = t[keep]
        self.kept["xd"][dest], self.kept["xd_dot"][dest] = xd[keep], xd_dot[keep]
        for name, buffer in b.items():
            self.kept["law_state" if name == "coefficients" else name][dest] = buffer[keep]
        self.n_kept += keep.size
        self._take_measured(begin, rows)
        if kind != 0 or end == self.steps:
            self.running = False
            self.failure = _failure(kind, index, t_fail, value, self.loop.controller.label)

    def _take_measured(self, begin: int, rows: int) -> None:
        """The signals the law saw at the chunk's samples whose step is recorded."""
        spec = self.sensing
        if spec is None:
            return
        every = spec["sample_every"] or 1
        steps = begin + every * np.arange(-(-rows // every))  # the samples of the run's steps
        keep = np.flatnonzero(steps % self.every == 0)
        self.t_sample.append(self.t0 + self.dt * steps[keep])
        for name in sensing_model.RECORDED:
            self.measured.setdefault(name, []).append(spec[f"measured_{name}"][keep])

    def result(self, wall: float) -> SimulationResult:
        loop, robot = self.loop, self.loop.plant.robot
        kept = {name: array[:self.n_kept] for name, array in self.kept.items()}
        measured = t_sample = None
        if self.t_sample:
            t_sample = np.concatenate(self.t_sample)
            measured = {name: np.concatenate(parts) for name, parts in self.measured.items()}
            measured = {k: v for k, v in measured.items() if not np.all(np.isnan(v))}
        return SimulationResult(
            **kept, dt=float(self.dt), v_max=loop.plant.v_max.copy(),
            feedback=tuple(loop.controller.feedback), controller=loop.controller.describe(),
            task_axes=robot.task_axes.copy(), wall_time=wall, diverged=self.failure,
            measured=measured, t_sample=t_sample, sensing=_sensing_parameters(loop),
            record_every=self.every, law_state_kind=loop.controller.state, robot=robot.name,
            dof_names=tuple(robot.dof_names), prismatic=robot.prismatic.copy(),
            law_sha256=source_sha256(type(loop.controller)),
            drive_state_columns=tuple(loop.plant.drive_state_columns()),
            totals={"metrics": self.metrics.summary(),
                    "span_s": self.metrics.t_last - self.metrics.t_first
                    if self.metrics.samples else 0.0},
        )


def memory_estimate(loop: ClosedLoop, steps: int, record_every: int = 1,
                    chunk: int | None = None) -> float:
    """Bytes a run of ``steps`` RK4 steps takes in kept samples and one chunk's tables.

    Per kept sample (steps // record_every + 1): q, q̇, I_a, the commanded voltage, the law's
    state, the drive's states, X, X_d, Ẋ_d, the bound, ‖u_r‖, the near-singular flag and the
    time. Per sample of a
    chunk (``chunk`` steps, default the whole run) the same again as the engine's buffers, and
    per stage tick of the chunk (2 chunk + 1): X_d and Ẋ_d (3-D and task rows), their times,
    φ(t) and a tabulated basis ξ(t) (a law's state size stands for its terms); for a run with
    sensing, the six recorded signals and their noise per sample.
    """
    robot, nv = loop.plant.robot, loop.plant.nv
    chunk = steps if chunk is None else min(chunk, steps)
    m = loop.controller.state_size
    per_sample = loop.plant.nq + 3 * nv + m + 3 + 3 + 0.125 + loop.plant.drive_state_size
    per_kept = per_sample + 6 + 1
    per_tick = 6 + 2 * robot.task_dim + 2 + nv + m
    if loop.sensing is not None or loop.sampling is not None:
        per_sample += 2 * (2 * robot.task_dim + loop.plant.nq + 3 * nv)
    kept = steps // record_every + 1
    return 8.0 * (kept * per_kept + (chunk + 1) * per_sample + (2 * chunk + 1) * per_tick)


def _check_memory(loops: Sequence[ClosedLoop], steps: int, budget_gib: float,
                  record_every: int, chunk: int) -> None:
    total = sum(memory_estimate(loop, steps, record_every, chunk) for loop in loops) / 2**30
    if total > budget_gib:
        raise ParameterError(
            f"{len(loops)} run{'s' if len(loops) > 1 else ''} of {steps} steps would take about "
            f"{total:.3g} GiB of samples and tables, more than the budget of {budget_gib:g} GiB "
            f"(memory_budget_gib): keep every n-th sample (record_every, "
            f"sim.record_every, lcp-bench --set sim.record_every=N), or split the batch"
        )


def simulate_one(loop: ClosedLoop, duration: float, dt: float, **options) -> SimulationResult:
    """One run; raises :class:`SimulationDivergedError` (with ``.result``) when it diverges,
    and the law's own exception (with a note naming the run) when the law fails."""
    try:
        [result] = simulate_loops([loop], duration, dt, **options)
    except RunsFailedError as exc:
        raise exc.errors[0] from None
    if result.diverged is not None:
        raise SimulationDivergedError(result.diverged + _HINT, result)
    return result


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


def _label(loops: Sequence[ClosedLoop], k: int) -> str:
    return f"run {k}" + (f" ({loops[k].name!r})" if loops[k].name else "")


def _raise_failures(loops: Sequence[ClosedLoop], errors: Sequence[BaseException | None],
                    results: list[SimulationResult | None]) -> None:
    """After every other run has finished: :class:`~lcp_control.core.exceptions.RunsFailedError`
    holding the finished runs' results and each failed run's exception (the first, with a
    note naming its run, as its cause)."""
    failed = {k: error for k, error in enumerate(errors) if error is not None}
    if not failed:
        return
    first = next(iter(failed))
    failed[first].add_note(f"in {_label(loops, first)} of a batch of {len(loops)}")
    lines = [f"{_label(loops, k)}: {type(error).__name__}: {error}"
             for k, error in list(failed.items())[:_NAMED_FAILURES]]
    if len(failed) > _NAMED_FAILURES:
        lines.append(f"and {len(failed) - _NAMED_FAILURES} more")
    raise RunsFailedError(
        f"{len(failed)} of {len(loops)} runs failed (every other run finished): "
        + "; ".join(lines), results, failed) from failed[first]


#: The failed runs a RunsFailedError's message names (``.errors`` holds every one).
_NAMED_FAILURES = 3


def _failure(kind: int, index: int, t: float, value: float, law: str) -> str | None:
    if kind == 0:
        return None
    if kind == _engine.FAILURE_NON_FINITE:
        parts = [name if name != "voltage of the law" else f"voltage of the law {law!r}"
                 for name, bit in _engine.NON_FINITE.items() if index & bit]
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


# simulate_loops was simulate_batch before 0.2.0, a name lcp_control.simulate_batch (a batch of
# experiments) now holds alone
__getattr__ = renamed_attributes(__name__, {
    "simulate_batch": "lcp_control.sim.engine:simulate_loops",
})

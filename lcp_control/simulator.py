"""Fixed-step closed-loop simulation of one run: plant + controller + desired trajectory.

A single run is a batch of one of :mod:`lcp_control.engine` (classical RK4 on (q, q̇, I_a) and
the controller's state, the law evaluated at every stage; see there). This module holds the
single-run API and the step checks.

The step must resolve the electrical time constant L/R (3 ms for the paper's motors):
:func:`check_step` refuses steps that make RK4 unstable on it (dt > 2.785 L/R) and warns
above L/R, where RK4 still is stable but its damping of the current loses accuracy.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from .controllers.controller import Controller
from .engine import ClosedLoop, simulate_one
from .exceptions import ParameterError
from .plant import ElectricPlant
from .result import SimulationResult
from .sensing import Sampling, Sensing
from .trajectories import Trajectory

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
            stacklevel=3,
        )


class Simulator:
    """Closed loop of an :class:`ElectricPlant` and a :class:`Controller`.

    Args:
        plant: The true robot + motors.
        controller: Any controller; it receives only the feedback it declares.
        trajectory: Desired task trajectory (sampled once on the stage-time grid).
        sensing: Measurement chains and rate estimator (:mod:`lcp_control.sensing`); None:
            the exact signals and the plant's own rates.
        sampling: Digital control (sample rate, delay); None: the continuous-time law.
    """

    def __init__(
        self, plant: ElectricPlant, controller: Controller, trajectory: Trajectory, *,
        sensing: Sensing | None = None, sampling: Sampling | None = None,
    ) -> None:
        self.plant = plant
        self.controller = controller
        self.trajectory = trajectory
        self.sensing = sensing
        self.sampling = sampling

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
        loop = ClosedLoop(self.plant, self.controller, self.trajectory, q0, qdot0, current0,
                          sensing=self.sensing, sampling=self.sampling)
        return simulate_one(loop, duration, dt, t0=t0, limit_margin=limit_margin)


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
    return Simulator(plant, controller, trajectory).run(duration, dt, q0, qdot0, current0)

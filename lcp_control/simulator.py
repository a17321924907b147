"""A closed loop put together by hand: :class:`Simulator`.

An experiment runs with :func:`lcp_control.simulate` (:mod:`lcp_control.stages`);
:class:`Simulator` is the engine's own layer for a plant, law and path built by hand, with no
experiment: it only joins them into a :class:`~lcp_control.engine.ClosedLoop` and runs it.
"""

from __future__ import annotations

import numpy as np

from .controllers.controller import Controller
from .engine import ClosedLoop, simulate_one
from .plant import ElectricPlant
from .result import SimulationResult
from .sensing import Sampling, Sensing
from .trajectories import Trajectory


class Simulator:
    """Closed loop of an :class:`ElectricPlant` and a :class:`Controller` put together by
    hand, without an experiment (the engine's :class:`~lcp_control.engine.ClosedLoop`).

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
        record_every: int = 1,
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
            record_every: Keep every n-th step's sample (the metrics use every step).
        """
        loop = ClosedLoop(self.plant, self.controller, self.trajectory, q0, qdot0, current0,
                          sensing=self.sensing, sampling=self.sampling)
        return simulate_one(loop, duration, dt, t0=t0, limit_margin=limit_margin,
                            record_every=record_every)

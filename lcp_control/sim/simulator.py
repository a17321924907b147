"""A closed loop put together by hand: :class:`Simulator`.

An experiment runs with :func:`lcp_control.simulate` (:mod:`lcp_control.experiment.stages`);
:class:`Simulator` is the engine's own layer for a plant, law and path built by hand, with no
experiment: it only joins them into a :class:`~lcp_control.sim.engine.ClosedLoop` and runs it.
"""

from __future__ import annotations

import numpy as np

from lcp_control.control.law import Law
from lcp_control.core.deprecation import warn_moved
from lcp_control.model.plant import ElectricPlant
from lcp_control.paths.curves import TaskPath
from lcp_control.sim.engine import ClosedLoop, simulate_one
from lcp_control.sim.result import SimulationResult
from lcp_control.sim.sensing import Sampling, Sensing


class Simulator:
    """Closed loop of an :class:`ElectricPlant` and a :class:`Law` put together by
    hand, without an experiment (the engine's :class:`~lcp_control.sim.engine.ClosedLoop`).

    Args:
        plant: The true robot + motors.
        controller: Any controller; it receives only the feedback it declares.
        trajectory: Desired task trajectory (sampled once on the stage-time grid).
        sensing: Measurement chains and rate estimator (:mod:`lcp_control.sim.sensing`); None:
            the exact signals and the plant's own rates.
        sampling: Digital control (sample rate, delay); None: the continuous-time law.
    """

    def __init__(
        self, plant: ElectricPlant, controller: Law, trajectory: TaskPath, *,
        sensing: Sensing | None = None, sampling: Sampling | None = None,
    ) -> None:
        self.plant = plant
        self.controller = controller
        self.trajectory = trajectory
        self.sensing = sensing
        self.sampling = sampling

    def simulate(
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

    def run(self, *args: object, **kwargs: object) -> SimulationResult:
        """The name of :meth:`simulate` in lcp-control 0.1 (DeprecationWarning)."""
        warn_moved("Simulator.run", "Simulator.simulate")
        return self.simulate(*args, **kwargs)

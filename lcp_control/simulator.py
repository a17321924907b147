"""The one way to run an experiment: :func:`simulate` for one, :func:`simulate_batch` for many.

Both build each run through the stages of :mod:`lcp_control.stages` (every field of the
experiment honoured: sensing, sampling, drive, start, recording) and run it on the batched
compiled engine (:mod:`lcp_control.engine`). A law object of one's own may be passed in
place of the law the experiment names.

:class:`Simulator` is the engine's own layer for a plant, law and path put together by hand
(no experiment): it only joins them into a :class:`~lcp_control.engine.ClosedLoop`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from .controllers.controller import Controller
from .engine import ClosedLoop, simulate_one
from .engine import simulate_batch as engine_batch
from .experiment import Experiment
from .plant import ElectricPlant
from .result import SimulationResult
from .robot import Robot
from .sensing import Sampling, Sensing
from .trajectories import Trajectory

#: A law given in place of the experiment's: a Controller, or a factory
#: ``factory(nominal, kp, **law.parameters)``.
LawLike = Controller | Callable[..., Controller]


def simulate(experiment: Experiment, *, law: LawLike | None = None,
             robot: Robot | None = None) -> SimulationResult:
    """Run ``experiment`` once and return its result.

    Args:
        experiment: What to run (:class:`~lcp_control.experiment.Experiment`).
        law: A law in place of ``experiment.law.name``: a Controller used as it is, or a
            factory called with the experiment's nominal model, ``law.kp`` and
            ``law.parameters``.
        robot: The arm ``robot.source`` names, already loaded (else it is loaded).

    Raises:
        ParameterError, TrajectoryError, LawError: the experiment does not suit the arm,
            naming the field.
    """
    return simulate_batch([experiment], laws=None if law is None else [law], robot=robot)[0]


def simulate_batch(experiments: Sequence[Experiment], *,
                   laws: Sequence[LawLike | None] | None = None, robot: Robot | None = None,
                   threads: int = 1) -> list[SimulationResult]:
    """Run every experiment as one batch of the compiled engine; results in order.

    Runs that share their duration, step and recording advance together (a Python law's
    runs in lock-step); ``threads`` workers share the batch (results do not depend on it).
    ``laws``, when given, has one entry per experiment (None: the experiment's own law).
    ``robot`` is the arm they all name, if already loaded; else each arm is loaded once.
    A run that diverges keeps its samples up to the failure and says so in ``diverged``;
    the other runs go on.
    """
    from .loading import load_robot
    from .stages import build_run

    laws = list(laws) if laws is not None else [None] * len(experiments)
    if len(laws) != len(experiments):
        from .exceptions import ParameterError

        raise ParameterError(f"laws: {len(laws)} given for {len(experiments)} experiments; "
                             f"expected one per experiment (None: its own law)")
    robots: dict[tuple, Robot] = {}
    loops, groups = [], {}
    for k, (experiment, law) in enumerate(zip(experiments, laws, strict=True)):
        spec = experiment.robot
        key = (spec.source, spec.tip)
        if key not in robots:
            robots[key] = robot if robot is not None else load_robot(spec.source, spec.tip)
        run = build_run(experiment, robot=robots[key], law=law)
        loops.append(run.loop())
        sim = experiment.sim
        groups.setdefault((sim.duration, sim.dt, sim.record_every), []).append(k)
    results: list[SimulationResult | None] = [None] * len(experiments)
    for (duration, dt, every), members in groups.items():
        done = engine_batch([loops[k] for k in members], duration, dt, record_every=every,
                            threads=threads)
        for k, result in zip(members, done, strict=True):
            results[k] = result
    return results  # type: ignore[return-value]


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

"""An experiment for any arm: a circle it can follow, its start pose and its motors.

The paper's experiment (the :class:`~lcp_control.experiment.definition.Experiment` defaults) is the
SCARA's; :func:`arm_experiment` makes one for any other arm, by
:func:`lcp_control.paths.placement.fit_circle`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from lcp_control.experiment.definition import Experiment, PathSpec, RobotSpec, StartSpec
from lcp_control.experiment.stages import placed_about_start
from lcp_control.model.motors import MotorParameters, MotorSet
from lcp_control.model.plant import ElectricPlant
from lcp_control.model.robot import Robot
from lcp_control.paths.placement import Placement, fit_circle
from lcp_control.sim.engine import check_step

#: Gear of the arms' motors: the paper's motor behind a 1:100 reduction (harmonic drives of
#: 6- and 7-axis arms are 1:100–1:160). The paper's r = 0.02 leaves too little torque to hold a
#: UR5 against gravity without a large steady current.
ARM_GEAR = 0.01
#: Fields that :func:`arm_placement` chooses when they are not given.
_PLACED = ("robot.axes", "path.plane", "path.radius")


def arm_placement(robot: Robot, q0: np.ndarray | None = None,
                  changes: Mapping[str, Any] | None = None) -> tuple[Experiment, Placement]:
    """An :class:`~lcp_control.experiment.definition.Experiment` for any arm, and how its circle was
    placed.

    The circle grows from zero radius about the tip's start position (no jump in X_d): a
    5 cm circle of period 5 s with a 1 s ramp. Start pose, controlled axes, plane and radius
    are ``q0`` and ``changes["robot.axes" | "path.plane" | "path.radius"]`` where given
    (honoured and checked), else the first candidate of
    :func:`lcp_control.paths.placement.fit_circle` whose path the arm reaches and its motors can
    drive (5 cm in the xy plane from the arm's ready or best-conditioned pose comes first).
    Motors: the paper's, with gear :data:`ARM_GEAR` on revolute joints. Every other dotted
    field of ``changes`` replaces the default (:meth:`Experiment.replace`). A path in world
    coordinates (not a centerless circle or figure-eight,
    :func:`~lcp_control.experiment.stages.placed_about_start`) keeps the placement's axes and
    plane; its start pose is solved from the placement's (``start.guess``), unless ``q0`` is given.

    Raises:
        ParameterError: a given value is malformed or does not suit the robot.
        TrajectoryError: no candidate fits (the message lists each and why it failed).
    """
    changes = dict(changes or {})
    gear = MotorParameters(gear=ARM_GEAR)
    revolute = [n for n, p in zip(robot.dof_names, robot.prismatic, strict=True) if not p]
    # the robot as it was loaded (a path or a name), so a study planned from the experiment
    # loads the same arm again
    base = Experiment(robot=RobotSpec(source=robot.source or robot.name, tip=robot.tip),
                      path=PathSpec(center=None, radius=0.05, period=5.0, ramp=1.0),
                      start=StartSpec(guess=None))
    base = base.replace({"plant.motors": dict.fromkeys(revolute, gear)})
    explicit = {name.rpartition(".")[2]: changes.pop(name) for name in _PLACED
                if name in changes}
    base = base.replace(changes)
    motors = MotorSet.for_robot(robot, overrides=base.plant.motors)
    path, sim = base.path, base.sim
    check_step(ElectricPlant(robot, motors), sim.dt, sim.duration)
    placement = fit_circle(robot, motors, period=path.period, ramp=path.ramp,
                           duration=sim.duration, dt=sim.dt, q0=q0, **explicit)
    pose = tuple(float(v) for v in placement.q0)
    experiment = base.replace({"robot.axes": placement.axes, "path.plane": placement.plane,
                               "path.radius": placement.radius, "start.q0": pose})
    if not placed_about_start(experiment) and q0 is None:
        # a path in world coordinates: the arm starts where inverse kinematics from the
        # placement's pose puts the tip at the path's start
        experiment = experiment.replace({"start.q0": None, "start.guess": pose})
    return experiment, placement


def arm_experiment(robot: Robot, q0: np.ndarray | None = None,
                   changes: Mapping[str, Any] | None = None) -> Experiment:
    """The :class:`~lcp_control.experiment.definition.Experiment` of :func:`arm_placement` (a circle
    that fits the arm)."""
    return arm_placement(robot, q0, changes)[0]

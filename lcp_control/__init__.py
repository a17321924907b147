"""lcp-control: robust task-space voltage control of electrically driven manipulators.

The public face: everything a user needs is a name of this package. The subpackages are the
layers, lowest first: :mod:`~lcp_control.core`, :mod:`~lcp_control.model`,
:mod:`~lcp_control.paths`, :mod:`~lcp_control.control`, :mod:`~lcp_control.sim`,
:mod:`~lcp_control.present`, :mod:`~lcp_control.experiment`, :mod:`~lcp_control.study`,
:mod:`~lcp_control.scorecard` and :mod:`~lcp_control.cli`.

A *law* maps the feedback a run measures to motor voltages [V]; every law is a :class:`Law`.
A run's ``controller`` attribute is the law object that closes its loop.
"""

from __future__ import annotations

__version__ = "0.2.0"  # before the imports: lcp_control.study reads it

from lcp_control import _moved
from lcp_control.control import (
    BatchInputs,
    BatchOutput,
    ConventionalRobustLaw,
    Inputs,
    Law,
    LawOutput,
    LawState,
    LegendreRobustLaw,
    NominalModel,
    OneRunLaw,
    PythonLaw,
    TaskSpaceLaw,
)
from lcp_control.control.bases import ChebyshevBasis, FourierBasis, LegendreBasis, make_basis
from lcp_control.control.registry import RegisteredLaw, registered_names, resolve_law
from lcp_control.control.scenario import Scenario
from lcp_control.core.deprecation import renamed_attributes
from lcp_control.core.exceptions import (
    FeedbackError,
    FrameNotFoundError,
    LawFailedError,
    LawOutputError,
    LcpError,
    OptionalDependencyError,
    ParameterError,
    ResultFileError,
    RobotDescriptionError,
    RobotNotFoundError,
    RunsFailedError,
    SimulationDivergedError,
    TrajectoryError,
    UnsupportedRobotError,
)
from lcp_control.experiment import (
    Experiment,
    LawSpec,
    NominalSpec,
    PathSpec,
    PlantSpec,
    RobotSpec,
    SimSpec,
    StartSpec,
    json_schema,
)
from lcp_control.experiment.stages import build_run, simulate, simulate_batch
from lcp_control.model.disturbances import BandLimitedNoise, Sinusoid, Step, parse_disturbance
from lcp_control.model.drive import Drive, Flexibility, Friction
from lcp_control.model.loading import load_robot
from lcp_control.model.motors import PAPER_MOTOR, PAPER_PRISMATIC_MOTOR, MotorParameters, MotorSet
from lcp_control.model.plant import ElectricPlant, Payload
from lcp_control.model.robot import Robot
from lcp_control.paths import (
    Circle,
    CsvPath,
    FigureEight,
    FunctionPath,
    PathFileError,
    TaskPath,
    Waypoints,
    format_path,
    parse_path,
)
from lcp_control.sim.result import SimulationResult, load_result
from lcp_control.sim.sensing import Sampling, Sensing, SensorModel
from lcp_control.sim.simulator import Simulator
from lcp_control.study import monte_carlo, run_study, sweep  # the study composes everything above

_moved.install()

__all__ = [
    # the experiment and how to run it
    "Experiment", "RobotSpec", "PathSpec", "StartSpec", "PlantSpec", "LawSpec", "NominalSpec",
    "SimSpec", "Scenario", "json_schema", "build_run", "simulate", "simulate_batch",
    # studies
    "run_study", "monte_carlo", "sweep",
    # robots, motors, drives, disturbances
    "Robot", "load_robot", "MotorParameters", "MotorSet", "PAPER_MOTOR", "PAPER_PRISMATIC_MOTOR",
    "ElectricPlant", "Payload", "Drive", "Friction", "Flexibility", "BandLimitedNoise",
    "Sinusoid", "Step", "parse_disturbance",
    # paths
    "TaskPath", "Circle", "FigureEight", "Waypoints", "CsvPath", "FunctionPath",
    "PathFileError", "format_path", "parse_path",
    # laws
    "Law", "TaskSpaceLaw", "LegendreRobustLaw", "ConventionalRobustLaw", "PythonLaw",
    "OneRunLaw", "NominalModel", "Inputs", "BatchInputs", "LawOutput", "BatchOutput",
    "LawState", "RegisteredLaw", "registered_names", "resolve_law", "LegendreBasis",
    "ChebyshevBasis", "FourierBasis", "make_basis",
    # simulation and results
    "Sensing", "SensorModel", "Sampling", "Simulator", "SimulationResult", "load_result",
    # errors
    "LcpError", "ParameterError", "FeedbackError", "FrameNotFoundError", "LawFailedError",
    "LawOutputError", "OptionalDependencyError", "ResultFileError", "RobotDescriptionError",
    "RobotNotFoundError", "RunsFailedError", "SimulationDivergedError", "TrajectoryError",
    "UnsupportedRobotError",
]

#: Names of lcp-control 0.1 that were renamed: old name → "module:new name".
RENAMED_NAMES = {
    "Controller": "lcp_control.control.law:Law",
    "TaskSpaceController": "lcp_control.control.task_space:TaskSpaceLaw",
    "LegendreRobustController": "lcp_control.control.legendre:LegendreRobustLaw",
    "ConventionalRobustController": "lcp_control.control.conventional:ConventionalRobustLaw",
    "Trajectory": "lcp_control.paths.curves:TaskPath",
}
__getattr__ = renamed_attributes(__name__, RENAMED_NAMES, modules=_moved.MOVED)

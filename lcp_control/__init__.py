"""lcp-control: robust task-space voltage control of electrically driven manipulators."""

from __future__ import annotations

__version__ = "0.1.0"  # before the imports: lcp_control.study reads it

from .bases import ChebyshevBasis, FourierBasis, LegendreBasis, make_basis
from .controllers import (
    BatchInputs,
    BatchOutput,
    Controller,
    ConventionalRobustController,
    Inputs,
    LawOutput,
    LegendreRobustController,
    NominalModel,
    OneRunLaw,
    PythonLaw,
    TaskSpaceController,
)
from .disturbances import BandLimitedNoise, Sinusoid, Step, parse_disturbance
from .drive import Drive, Flexibility, Friction
from .exceptions import (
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
from .experiment import (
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
from .loading import load_robot
from .motors import PAPER_MOTOR, PAPER_PRISMATIC_MOTOR, MotorParameters, MotorSet
from .paths import CsvPath, FunctionPath, PathFileError, format_path, parse_path
from .plant import ElectricPlant, Payload
from .result import SimulationResult, load_result
from .robot import Robot
from .scenario_grid import Scenario
from .sensing import Sampling, Sensing, SensorModel
from .simulator import Simulator
from .stages import simulate, simulate_batch
from .study import monte_carlo, run_study, sweep  # the study composes everything above
from .trajectories import Circle, FigureEight, TaskPath, Trajectory, Waypoints

__all__ = [
    "Experiment",
    "LawSpec",
    "NominalSpec",
    "PathSpec",
    "PlantSpec",
    "RobotSpec",
    "Scenario",
    "SimSpec",
    "StartSpec",
    "json_schema",
    "simulate_batch",
    "run_study",
    "monte_carlo",
    "sweep",
    "BandLimitedNoise",
    "Payload",
    "Drive",
    "Friction",
    "Flexibility",
    "Sampling",
    "SensorModel",
    "Sensing",
    "Sinusoid",
    "Step",
    "parse_disturbance",
    "PAPER_MOTOR",
    "PAPER_PRISMATIC_MOTOR",
    "ChebyshevBasis",
    "Circle",
    "CsvPath",
    "FunctionPath",
    "PathFileError",
    "TaskPath",
    "Waypoints",
    "format_path",
    "parse_path",
    "BatchInputs",
    "BatchOutput",
    "Controller",
    "LawOutput",
    "LawFailedError",
    "LawOutputError",
    "OneRunLaw",
    "PythonLaw",
    "ConventionalRobustController",
    "ElectricPlant",
    "FeedbackError",
    "FigureEight",
    "FourierBasis",
    "FrameNotFoundError",
    "Inputs",
    "LcpError",
    "LegendreBasis",
    "LegendreRobustController",
    "MotorParameters",
    "MotorSet",
    "NominalModel",
    "OptionalDependencyError",
    "ParameterError",
    "ResultFileError",
    "Robot",
    "RobotDescriptionError",
    "RobotNotFoundError",
    "RunsFailedError",
    "SimulationDivergedError",
    "SimulationResult",
    "Simulator",
    "TaskSpaceController",
    "Trajectory",
    "TrajectoryError",
    "UnsupportedRobotError",
    "load_result",
    "load_robot",
    "make_basis",
    "simulate",
]

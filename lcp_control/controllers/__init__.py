"""Voltage controllers: the Legendre robust law, its u_r = 0 variant, the conventional law, and
the bases of laws written in Python."""

from __future__ import annotations

from ..result import LawState
from .controller import FEEDBACK_SIGNALS, PROVIDED_INPUTS, Controller, Inputs, LawOutput
from .conventional import ConventionalRobustController
from .legendre import LegendreRobustController
from .nominal import NominalModel
from .python_law import BatchInputs, BatchOutput, OneRunLaw, PythonLaw
from .task_space import TaskSpaceController

__all__ = [
    "FEEDBACK_SIGNALS",
    "PROVIDED_INPUTS",
    "BatchInputs",
    "BatchOutput",
    "ConventionalRobustController",
    "Controller",
    "Inputs",
    "LawOutput",
    "LawState",
    "LegendreRobustController",
    "NominalModel",
    "OneRunLaw",
    "PythonLaw",
    "TaskSpaceController",
]

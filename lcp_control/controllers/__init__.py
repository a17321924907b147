"""Voltage controllers: the Legendre robust law, its u_r = 0 variant, and the conventional law."""

from __future__ import annotations

from .controller import FEEDBACK_SIGNALS, Controller, Inputs, LawOutput
from .conventional import ConventionalRobustController
from .legendre import LegendreRobustController
from .nominal import NominalModel
from .task_space import TaskSpaceController

__all__ = [
    "FEEDBACK_SIGNALS",
    "ConventionalRobustController",
    "Controller",
    "Inputs",
    "LawOutput",
    "LegendreRobustController",
    "NominalModel",
    "TaskSpaceController",
]

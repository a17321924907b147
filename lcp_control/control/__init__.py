"""Voltage controllers: the Legendre robust law, its u_r = 0 variant, the conventional law, and
the bases of laws written in Python."""

from __future__ import annotations

from lcp_control.control.conventional import ConventionalRobustLaw
from lcp_control.control.law import FEEDBACK_SIGNALS, PROVIDED_INPUTS, Inputs, Law, LawOutput
from lcp_control.control.law_state import LawState
from lcp_control.control.legendre import LegendreRobustLaw
from lcp_control.control.nominal import NominalModel
from lcp_control.control.python_law import BatchInputs, BatchOutput, OneRunLaw, PythonLaw
from lcp_control.control.task_space import TaskSpaceLaw
from lcp_control.core.deprecation import renamed_attributes

__all__ = [
    "FEEDBACK_SIGNALS",
    "PROVIDED_INPUTS",
    "BatchInputs",
    "BatchOutput",
    "ConventionalRobustLaw",
    "Law",
    "Inputs",
    "LawOutput",
    "LawState",
    "LegendreRobustLaw",
    "NominalModel",
    "OneRunLaw",
    "PythonLaw",
    "TaskSpaceLaw",
]


#: Names of lcp-control 0.1 (DeprecationWarning).
__getattr__ = renamed_attributes(__name__, {
    "Controller": "lcp_control.control.law:Law",
    "TaskSpaceController": "lcp_control.control.task_space:TaskSpaceLaw",
    "LegendreRobustController": "lcp_control.control.legendre:LegendreRobustLaw",
    "ConventionalRobustController": "lcp_control.control.conventional:ConventionalRobustLaw",
})

"""Exceptions raised by lcp-control.

Every error the toolkit raises on purpose derives from :class:`LcpError`, so a caller can catch the
toolkit's failures without catching programming errors. Messages name the file, element, field or
value at fault and say what was expected; where a choice was made among known names, they list the
names that are available.
"""

from __future__ import annotations

from collections.abc import Iterable


def _listing(names: Iterable[str], limit: int = 40) -> str:
    names = sorted(names)
    shown = ", ".join(repr(n) for n in names[:limit])
    if len(names) > limit:
        shown += f", ... ({len(names) - limit} more)"
    return f"[{shown}]"


class LcpError(Exception):
    """Base class of every error raised by lcp-control."""


class RobotDescriptionError(LcpError, ValueError):
    """A URDF file is missing, malformed, unsafe, or describes an invalid robot."""


class UnsupportedRobotError(RobotDescriptionError):
    """A valid robot description that this toolkit does not model (floating base, mimic, ...)."""


class RobotNotFoundError(LcpError, LookupError):
    """A robot name that is neither a file nor a robot of example-robot-data."""

    def __init__(self, name: str, available: Iterable[str]) -> None:
        self.name = name
        self.available = sorted(available)
        super().__init__(
            f"Robot {name!r} is neither a URDF file nor a robot of example-robot-data. "
            f"Available robot names: {_listing(self.available)}"
        )


class FrameNotFoundError(LcpError, LookupError):
    """A frame name that the robot model does not contain."""

    def __init__(self, name: str, available: Iterable[str]) -> None:
        self.name = name
        self.available = sorted(available)
        super().__init__(
            f"Frame {name!r} does not exist. Available frame names: {_listing(self.available)}"
        )


class ParameterError(LcpError, ValueError):
    """A numeric parameter is out of its valid range or has the wrong shape."""


class ScenarioNotFoundError(LcpError, LookupError):
    """A scenario name that is not defined."""

    def __init__(self, name: str, available: Iterable[str]) -> None:
        self.name = name
        self.available = sorted(available)
        super().__init__(
            f"Scenario {name!r} does not exist. Available scenarios: {_listing(self.available)}"
        )


class TrajectoryError(LcpError, ValueError):
    """A desired trajectory that the robot cannot follow (outside the workspace, ...)."""


class FeedbackError(LcpError, LookupError):
    """A controller asked for a measurement that it did not declare, or that no sensor provides."""


class SimulationDivergedError(LcpError, RuntimeError):
    """A closed-loop run blew up (NaN/inf or runaway states).

    ``result`` holds the samples computed before the failure, so nothing already simulated is lost.
    """

    def __init__(self, message: str, result: object | None = None) -> None:
        super().__init__(message)
        self.result = result

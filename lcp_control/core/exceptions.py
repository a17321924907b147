"""Exceptions raised by lcp-control.

Every error the toolkit raises on purpose derives from :class:`LcpError`, so a caller can catch the
toolkit's failures without catching programming errors. Messages name the file, element, field or
value at fault and say what was expected; where a choice was made among known names, they list the
names that are available. Every warning derives from :class:`LcpWarning` (a ``UserWarning``), so a
caller can filter the toolkit's warnings alone.
"""

from __future__ import annotations

import difflib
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


class _UnknownName(LcpError, LookupError):
    """A name that is not among the available ones; the message lists those."""

    #: How the message starts, with ``{name!r}`` for the name asked for.
    template = "{name!r} does not exist."
    #: What the list of available names is called.
    kind = "names"

    def __init__(self, name: str, available: Iterable[str]) -> None:
        self.name = name
        self.available = sorted(available)
        close = difflib.get_close_matches(str(name), self.available, n=3)
        hint = f" Did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        super().__init__(
            f"{self.template.format(name=name)}{hint} "
            f"Available {self.kind}: {_listing(self.available)}"
        )


class RobotNotFoundError(_UnknownName):
    """A robot name that is neither a file nor a robot of example-robot-data."""

    template = "Robot {name!r} is neither a URDF file nor a robot of example-robot-data."
    kind = "robot names"


class FrameNotFoundError(_UnknownName):
    """A frame name that the robot model does not contain."""

    template = "Frame {name!r} does not exist."
    kind = "frame names"


class ParameterError(LcpError, ValueError):
    """A numeric parameter is out of its valid range or has the wrong shape."""


class ScenarioNotFoundError(_UnknownName):
    """A scenario name that is not defined."""

    template = ("Scenario {name!r} does not exist (a scenario is a built-in one, or "
                "'<model>-<law>' or a bare '<law>' with a law registered in the entry-point "
                "group 'lcp_control.laws' or named by an import path "
                "'package.module:Attribute').")
    kind = "scenarios"


class LawNotFoundError(_UnknownName):
    """A law name that is neither built in, nor registered, nor an import path."""

    template = ("Law {name!r} is neither a built-in law, nor registered in the entry-point "
                "group 'lcp_control.laws', nor an import path 'package.module:Attribute'.")
    kind = "laws"


class LawError(LcpError, TypeError):
    """A name that does not give a law: its import path does not import, its attribute is
    missing or not callable, its signature is not ``factory(nominal, kp, **parameters)``, or
    it does not return a :class:`~lcp_control.control.Law`."""


class TipFrameError(LcpError, ValueError):
    """A task frame that lies on the axis of the joint carrying it, so its position does not see
    that joint and moves in fewer directions than the chain allows; the message lists the frames
    that would work."""


class TrajectoryError(LcpError, ValueError):
    """A desired trajectory that the robot cannot follow (outside the workspace, ...)."""


class FeedbackError(LcpError, LookupError):
    """A controller asked for a measurement that it did not declare, or that no sensor provides."""


class LawOutputError(LcpError, ValueError):
    """A law written in Python returned an output of the wrong shape or kind."""


class StudyFolderError(LcpError, RuntimeError):
    """A study's output folder is in use by another study, or holds runs of other parameters."""


class ResultFileError(LcpError, ValueError):
    """A result file that cannot be read: missing, not HDF5, truncated or damaged, HDF5 of
    something else, or written by a newer format version; the message names the file."""


class OptionalDependencyError(LcpError, ImportError):
    """A feature needs a package of an optional extra that is not installed; the message says
    which extra to install."""


class SimulationDivergedError(LcpError, RuntimeError):
    """A closed-loop run blew up (NaN/inf or runaway states).

    ``result`` holds the samples computed before the failure, so nothing already simulated is lost.
    """

    def __init__(self, message: str, result: object | None = None) -> None:
        super().__init__(message)
        self.result = result


class RunsFailedError(LcpError, RuntimeError):
    """Runs of a batch whose law raised in its step or returned a wrong shape; every other run
    of the batch finished.

    ``results`` holds one entry per run of the batch: its result, or None for a failed run;
    ``errors`` maps a failed run's index to its exception (the first is the ``__cause__``).
    """

    def __init__(self, message: str, results: list, errors: dict[int, BaseException]) -> None:
        super().__init__(message)
        self.results = results
        self.errors = errors


class LawFailedError(LcpError, RuntimeError):
    """A study's law raised in its step or returned a wrong shape in some of its runs (or the
    engine refused some of its runs' drawn plants); every other run was written. The message
    has one line per failed law; ``failures`` holds each failed run
    (:class:`~lcp_control.study.execution.RunFailure`)."""

    def __init__(self, message: str, failures: list) -> None:
        super().__init__(message)
        self.failures = failures


class LcpWarning(UserWarning):
    """Base class of every warning issued by lcp-control."""


class RobotDescriptionWarning(LcpWarning):
    """A robot description read with one of the toolkit's documented readings: a mimic group
    frozen, CAD placeholder limits read as none, a default tip frame moved off a joint's axis."""

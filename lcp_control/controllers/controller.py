"""What a controller is: it declares its feedback, and maps inputs to motor voltages.

Like a Drake system, a controller sees only its input ports. The simulator fills an
:class:`Inputs` object with the time, the desired trajectory, and exactly the feedback signals
the controller declared in ``feedback``; reading any other signal raises
:class:`~lcp_control.exceptions.FeedbackError`.

Feedback signal names (frames: world; units SI):

====== ==================================================== ===========
name   signal                                               size
====== ==================================================== ===========
x      task position X of the tip [m]                       task_dim
q      joint configuration q                                nq
x_dot  task velocity Ẋ = J(q) q̇ [m/s]                       task_dim
q_dot  joint velocity q̇                                     nv
i      motor currents I_a [A]                               nv
di     current derivatives İ_a [A/s]                        nv
====== ==================================================== ===========

A controller may carry a continuous state (the Legendre law's coefficients P̂); the simulator
integrates it together with the plant, using the rate the controller writes.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ..exceptions import FeedbackError, ParameterError

FEEDBACK_SIGNALS = ("x", "q", "x_dot", "q_dot", "i", "di")


class Inputs:
    """What a controller is given at one evaluation.

    Attributes:
        t: Time [s].
        tick: Index of ``t`` in the time grid given to :meth:`Controller.prepare`.
        xd: Desired task position X_d [m].
        xd_dot: Desired task velocity Ẋ_d [m/s].
        x, q, x_dot, q_dot, i, di: Feedback signals (only those declared are present).
    """

    __slots__ = ("t", "tick", "xd", "xd_dot", "_declared", *FEEDBACK_SIGNALS)

    def __init__(self, declared: tuple[str, ...]) -> None:
        self._declared = declared
        self.t = 0.0
        self.tick = 0

    def __getattr__(self, name: str):
        # Only reached when a slot was never filled: a signal the controller did not declare.
        if name in FEEDBACK_SIGNALS:
            raise FeedbackError(
                f"the controller reads feedback {name!r} but declares only {self._declared}; "
                f"add {name!r} to its `feedback` to receive it"
            )
        raise AttributeError(name)


class Controller(ABC):
    """Base class of voltage controllers.

    Subclasses set ``feedback`` (a tuple of names from ``FEEDBACK_SIGNALS``) and implement
    :meth:`voltage`. Controllers with a continuous state also override ``state_size`` and
    :meth:`initial_state`.
    """

    #: Feedback signals this controller reads.
    feedback: tuple[str, ...] = ()
    #: Human-readable name used in tables.
    label: str = "controller"
    #: Last uncertainty bound used by the robust term (η̂ or η) [V]; NaN when there is none.
    bound: float = float("nan")
    #: Last robust-term magnitude ‖u_r‖ [V]; NaN when there is none.
    robust_voltage: float = float("nan")

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        unknown = set(cls.feedback) - set(FEEDBACK_SIGNALS)
        if unknown:
            raise ParameterError(
                f"{cls.__name__}.feedback names unknown signals {sorted(unknown)}; "
                f"available: {list(FEEDBACK_SIGNALS)}"
            )

    @property
    def state_size(self) -> int:
        """Size of the controller's continuous state."""
        return 0

    def initial_state(self) -> np.ndarray:
        """The controller state at the start of a run."""
        return np.zeros(self.state_size)

    def prepare(self, times: np.ndarray) -> None:  # noqa: B027 - optional hook
        """Called once before a run with every time at which :meth:`voltage` will be called.

        ``inputs.tick`` indexes this array, so time-only quantities can be tabulated here.
        """

    @abstractmethod
    def voltage(self, inputs: Inputs, state: np.ndarray, state_rate: np.ndarray) -> np.ndarray:
        """Motor voltages v [V] (size nv) for ``inputs``.

        Writes the time derivative of ``state`` into ``state_rate`` (both of ``state_size``).
        """

    def describe(self) -> dict:
        """Parameters of this controller, for result files."""
        return {"controller": self.label, "feedback": list(self.feedback)}

"""What a controller is: it declares its feedback and its inputs, and maps them to voltages.

Like a Drake system, a controller sees only its input ports, never the true plant. The engine
hands it the time t, the desired trajectory (X_d, Ẋ_d), exactly the feedback signals it
declared in ``feedback``, and the inputs it declared in ``provided``, which the engine
computes on the controller's nominal model; reading anything else raises
:class:`~lcp_control.core.exceptions.FeedbackError`.

Feedback signals (world frame, SI units):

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

Provided inputs (computed in the engine on the nominal model, as the compiled laws do; they
need the feedback x and q):

============ ========================================================= =================
name         input                                                     size
============ ========================================================= =================
jacobian     Ĵ(q), the nominal task Jacobian [m/rad or m/m]            task_dim × nv
error        X̃ = X_d − X [m]                                           task_dim
mu           μ = X̃ᵀ Ĵ K̂_r⁻¹, the row vector of eq. (15) [m²/V·s]       nv
rate_command Ĵ⁻¹(Ẋ_d + K_p X̃), the shared damped solve of eq. (9)      nv
============ ========================================================= =================

A controller may carry a continuous state (the Legendre law's coefficients P̂); the engine
integrates it with the plant, from the rate the controller returns. The controller declares
what the state is called and its unit (``state``, a :class:`~lcp_control.sim.result.LawState`;
default ``state``, unitless), and its results use them: ``result.coefficients`` and
``max_abs_coefficient_V`` for the Legendre law's P̂ [V], ``result.state`` and
``max_abs_state_1`` by default.

The built-in laws are compiled (:mod:`lcp_control.sim.engine`). A law of one's own is written in
Python on :class:`~lcp_control.control.python_law.PythonLaw` (arrays over the runs of a
batch, one call for all of them) or :class:`~lcp_control.control.python_law.OneRunLaw`
(one run per call); :meth:`Law.compiled` gives the engine its compiled form or adapter.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from lcp_control import _engine
from lcp_control.control.law_state import LawState
from lcp_control.core.deprecation import renamed_attributes
from lcp_control.core.exceptions import FeedbackError, ParameterError

FEEDBACK_SIGNALS = ("x", "q", "x_dot", "q_dot", "i", "di")
#: Inputs the engine computes for a Python law that declares them (the extension's table).
PROVIDED_INPUTS: tuple[str, ...] = tuple(_engine.PROVIDED)
#: Bit of each signal in the compiled engine's feedback mask (the extension's own table).
_SIGNAL_BITS: dict[str, int] = dict(_engine.SIGNALS)
#: Law kinds of the compiled engine.
LAW_NO_ROBUST, LAW_LEGENDRE_ROBUST, LAW_CONVENTIONAL_ROBUST, LAW_PYTHON = (
    _engine.LAW_KINDS[name]
    for name in ("no-robust", "legendre-robust", "conventional-robust", "python"))


def feedback_mask(feedback: tuple[str, ...]) -> int:
    """The engine's bit mask of the declared feedback signals."""
    return sum(_SIGNAL_BITS[name] for name in set(feedback))


def provided_mask(provided: tuple[str, ...]) -> int:
    """The engine's bit mask of the declared provided inputs."""
    return sum(_engine.PROVIDED[name] for name in set(provided))


@dataclass(frozen=True)
class LawOutput:
    """What a voltage law returns at one evaluation of one run.

    Attributes:
        voltage: Commanded motor voltages v [V] (size nv), before the drive's saturation.
        state_rate: Time derivative of the law's state (size state_size); None: zero.
        bound: The uncertainty bound the robust term used, η̂ or η [V]; NaN without one.
        robust_voltage: ‖u_r‖ [V]; NaN without a robust term.
        near_singular: Whether Ĵ's smallest singular value was below the nominal model's
            threshold (the damped inverse was used). For a Python law the engine records its
            own verdict on the provided Ĵ instead.
    """

    voltage: np.ndarray
    state_rate: np.ndarray | None = None
    bound: float = float("nan")
    robust_voltage: float = float("nan")
    near_singular: bool = False


class Inputs:
    """What a controller is given at one evaluation of one run.

    Attributes:
        t: Time [s].
        xd: Desired task position X_d [m].
        xd_dot: Desired task velocity Ẋ_d [m/s].
        x, q, x_dot, q_dot, i, di: Feedback signals (only those declared are present).
        jacobian, error, mu, rate_command: Provided inputs (only those declared).
    """

    __slots__ = ("t", "xd", "xd_dot", "_declared", *FEEDBACK_SIGNALS, *PROVIDED_INPUTS)

    def __init__(self, declared: tuple[str, ...]) -> None:
        self._declared = tuple(declared)
        self.t = 0.0

    def __getattr__(self, name: str):
        # Only reached when a slot was never filled: an input the controller did not declare.
        if name in FEEDBACK_SIGNALS or name in PROVIDED_INPUTS:
            raise undeclared(name, self._declared)
        raise AttributeError(name)


def undeclared(name: str, declared: tuple[str, ...]) -> FeedbackError:
    """The error for a law that reads ``name`` without declaring it."""
    where = "feedback" if name in FEEDBACK_SIGNALS else "provided"
    return FeedbackError(
        f"the controller reads {name!r} but declares only {declared}; add {name!r} to its "
        f"`{where}` to receive it"
    )


#: The longest repr of a controller [characters].
REPR_LIMIT = 300


class Law(ABC):
    """Base class of everything the engine runs as a voltage law.

    Subclasses set ``feedback`` (names from :data:`FEEDBACK_SIGNALS`) and, for a Python law,
    ``provided`` (names from :data:`PROVIDED_INPUTS`), and implement :meth:`law`. Controllers
    with a continuous state also override ``state_size`` and :meth:`initial_state`, and say
    what the state is in ``state`` (its name and unit in the results).
    """

    #: Feedback signals this controller reads.
    feedback: tuple[str, ...] = ()
    #: Inputs the engine computes for it on its nominal model (Python laws).
    provided: tuple[str, ...] = ()
    #: Human-readable name used in tables.
    label: str = "controller"
    #: The name and unit of the controller's continuous state in its results.
    state: LawState = LawState()

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        for attribute, known in (("feedback", FEEDBACK_SIGNALS), ("provided", PROVIDED_INPUTS)):
            unknown = set(getattr(cls, attribute)) - set(known)
            if unknown:
                raise ParameterError(
                    f"{cls.__name__}.{attribute} names unknown inputs {sorted(unknown)}; "
                    f"available: {list(known)}"
                )
        if not isinstance(cls.state, LawState):
            raise ParameterError(f"{cls.__name__}.state is a {type(cls.state).__name__}: "
                                 f"expected a LawState(name, unit), e.g. LawState('integral', "
                                 f"'m_per_s')")
        if cls.provided and not {"x", "q"} <= set(cls.feedback):
            raise ParameterError(
                f"{cls.__name__}.provided = {cls.provided} is computed from X and q: add 'x' "
                f"and 'q' to its feedback (it declares {cls.feedback})"
            )

    @property
    def state_size(self) -> int:
        """Size of the controller's continuous state."""
        return 0

    def initial_state(self) -> np.ndarray:
        """The controller state at the start of a run."""
        return np.zeros(self.state_size)

    def prepare(self, times: np.ndarray) -> None:  # noqa: B027 - optional hook
        """Called before each chunk of a run with every time [s] the law will be evaluated
        at in it (a compiled law tabulates its functions of time there)."""

    @abstractmethod
    def compiled(self, plant) -> _engine.CompiledLaw:
        """The compiled engine's law for a run on ``plant``, called after :meth:`prepare`.

        The plant is passed for its sizes and for sharing the tip kinematics; a law must not
        read the true plant's parameters.
        """

    def __repr__(self) -> str:
        """The class, label, feedback and the scalar parameters of :meth:`describe`, in one
        line of at most :data:`REPR_LIMIT` characters (the rest ends in ``…``)."""
        shown = [f"{self.label!r}", f"feedback={tuple(self.feedback)}"]
        try:
            described = self.describe()
        except Exception:  # a repr must not fail on a half-built law
            described = {}
        shown += [f"{k}={v:g}" if isinstance(v, float) else f"{k}={v!r}"
                  for k, v in described.items() if k not in ("controller", "feedback")
                  and isinstance(v, (int, float, str)) and not isinstance(v, bool)]
        text, name = "", type(self).__name__
        for part in shown:
            if len(name) + len(text) + len(part) + 6 > REPR_LIMIT:
                text += ", …"
                break
            text += (", " if text else "") + part
        return f"{name}({text})"

    def describe(self) -> dict:
        """Parameters of this controller, for result files."""
        return {"controller": self.label, "feedback": list(self.feedback)}


#: Names of lcp-control 0.1 (DeprecationWarning).
__getattr__ = renamed_attributes(__name__, {
    "Controller": "lcp_control.control.law:Law",
})

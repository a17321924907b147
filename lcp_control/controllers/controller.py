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

What a controller computes is its return value: :class:`LawOutput` holds the voltages and the
diagnostics the recorder keeps (the bound the robust term used, ‖u_r‖, whether Ĵ was near a
singularity). The built-in laws are compiled (:mod:`lcp_control.engine`); a controller written
in Python for one run works through :meth:`Controller.law`'s adapter, which calls its
:meth:`~Controller.voltage` at every stage of the same integrator.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from .. import _engine
from ..exceptions import FeedbackError, ParameterError

FEEDBACK_SIGNALS = ("x", "q", "x_dot", "q_dot", "i", "di")
#: Bit of each signal in the compiled engine's feedback mask (the extension's own table).
_SIGNAL_BITS: dict[str, int] = dict(_engine.SIGNALS)
#: Law kinds of the compiled engine.
LAW_NO_ROBUST, LAW_SERIES, LAW_CONVENTIONAL, LAW_PYTHON = (
    _engine.LAW_KINDS[name] for name in ("no-robust", "series", "conventional", "python"))


def feedback_mask(feedback: tuple[str, ...]) -> int:
    """The engine's bit mask of the declared feedback signals."""
    return sum(_SIGNAL_BITS[name] for name in set(feedback))


@dataclass(frozen=True)
class LawOutput:
    """What a voltage law returns at one evaluation.

    Attributes:
        voltage: Commanded motor voltages v [V] (size nv), before the drive's saturation.
        bound: The uncertainty bound the robust term used, η̂ or η [V]; NaN without one.
        robust_voltage: ‖u_r‖ [V]; NaN without a robust term.
        near_singular: Whether Ĵ's smallest singular value was below the nominal model's
            threshold (the damped inverse was used).
    """

    voltage: np.ndarray
    bound: float = float("nan")
    robust_voltage: float = float("nan")
    near_singular: bool = False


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
        """Called before a run with every time [s] at which :meth:`voltage` will be called.

        ``inputs.tick`` indexes this array, so time-only quantities can be tabulated here. A
        run longer than :data:`~lcp_control.engine.CHUNK_STEPS` steps comes in chunks: this
        is called again before each, with the chunk's times, and ticks count from its start.
        """

    @abstractmethod
    def voltage(
        self, inputs: Inputs, state: np.ndarray, state_rate: np.ndarray
    ) -> LawOutput | np.ndarray:
        """Motor voltages v [V] (size nv) for ``inputs``, as a :class:`LawOutput` (or a plain
        array of voltages, when there are no diagnostics).

        Writes the time derivative of ``state`` into ``state_rate`` (both of ``state_size``).
        """

    def law(self, plant) -> _engine.Law:
        """The compiled engine's law for a run on ``plant``, called after :meth:`prepare`.

        This default is the adapter for controllers written in Python for one run: the engine
        calls :meth:`voltage` at every stage with an :class:`Inputs` holding exactly the
        declared feedback. Built-in laws override it with their compiled form.
        """
        inputs = Inputs(tuple(self.feedback))
        rate = np.zeros(self.state_size)
        names = FEEDBACK_SIGNALS
        nv = plant.nv

        def call(tick, t, xd, xd_dot, *signals_and_state):
            *signals, state = signals_and_state
            inputs.t, inputs.tick, inputs.xd, inputs.xd_dot = t, tick, xd, xd_dot
            for name, value in zip(names, signals, strict=True):
                if value is not None:
                    setattr(inputs, name, value)
            rate[:] = 0.0
            out = self.voltage(inputs, state, rate)
            if not isinstance(out, LawOutput):
                out = LawOutput(np.asarray(out, dtype=float))
            volts = np.asarray(out.voltage, dtype=float).reshape(-1)
            if volts.shape != (nv,):
                raise ParameterError(
                    f"{type(self).__name__}.voltage returned {volts.size} voltages at "
                    f"t = {t:.6g} s: expected {nv} (one per degree of freedom) [V]"
                )
            return (volts, rate, float(out.bound), float(out.robust_voltage),
                    bool(out.near_singular))

        return _engine.Law({
            "kind": LAW_PYTHON, "feedback": feedback_mask(self.feedback), "nq": plant.nq,
            "nv": nv, "state_size": self.state_size,
            "rows": [int(a) for a in plant.robot.task_axes], "callback": call,
        })

    def describe(self) -> dict:
        """Parameters of this controller, for result files."""
        return {"controller": self.label, "feedback": list(self.feedback)}

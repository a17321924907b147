"""Laws of a user, named by import path in the tests (``custom_laws:scaled_gain``).

Each is a compiled built-in law in disguise, so the tests run at compiled speed and can check
physics-level facts: ``scaled_gain`` at ``gain = 1`` is the built-in ``no-robust`` law exactly.
The others are the wrong shapes a user may write, one per message of the law registry, and
two laws that fail while they run (one raises in its step, one returns a wrong shape),
:class:`NaNAfter`, a law gone wrong mid-run (a diverged run), and :class:`OpenLoopVoltage`, the
open-loop law of the plant tests (a voltage that ignores the arm).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from lcp_control.control import (
    BatchOutput,
    NominalModel,
    OneRunLaw,
    PythonLaw,
    TaskSpaceLaw,
)


class OpenLoopVoltage(OneRunLaw):
    """An open-loop law: the motor voltages v [V] whatever the arm does.

    ``volts`` is the (nv,) voltage vector, held constant, or a function of the time t [s]
    returning it (a number for a one-motor arm). The law reads no signal; ``feedback`` names
    signals it declares and never reads, so that the engine measures or estimates them (a
    sensor or estimator state then runs without acting on the arm).
    """

    label = "open-loop voltage"

    def __init__(self, volts: np.ndarray | Callable[[float], object],
                 feedback: tuple[str, ...] = ()) -> None:
        super().__init__()
        self.volts = volts if callable(volts) else np.asarray(volts, dtype=float)
        self.feedback = tuple(feedback)

    def voltage(self, inputs, state):
        volts = self.volts(inputs.t) if callable(self.volts) else self.volts
        return np.atleast_1d(np.array(volts, dtype=float))


class NaNAfter(OneRunLaw):
    """Holds the SCARA's arm (3 motors at 0 V), then commands NaN volts from ``t_bad`` [s] on."""

    feedback = ("q",)
    label = "NaN after t_bad"

    def __init__(self, t_bad: float) -> None:
        super().__init__()
        self.t_bad = t_bad

    def voltage(self, inputs, state):
        return np.full(3, np.nan) if inputs.t >= self.t_bad else np.zeros(3)


def scaled_gain(nominal: NominalModel, kp: float, gain: float = 1.0) -> TaskSpaceLaw:
    """The u_r = 0 law of eq. (9) with K_p scaled: K_p · ``gain`` [1/s]."""
    return TaskSpaceLaw(nominal, kp * gain)


def posture(nominal: NominalModel, kp: float, *, posture_gain: float,
            **ignored: object) -> TaskSpaceLaw:
    """u_r = 0 with a required null-space gain [1/s]; takes any other parameter (``**``)."""
    return TaskSpaceLaw(nominal, kp, posture_gain=posture_gain)


class ScaledController(TaskSpaceLaw):
    """A Law subclass whose ``__init__(nominal, kp, ...)`` is itself the factory."""

    def __init__(self, nominal: NominalModel, kp: float, gain: float = 1.0) -> None:
        super().__init__(nominal, kp * gain)


def returns_voltage(nominal: NominalModel, kp: float) -> float:
    """Not a law: returns a number."""
    return 1.0


def no_gain(nominal: NominalModel) -> TaskSpaceLaw:
    """Not a law: no ``kp``."""
    return TaskSpaceLaw(nominal, 20.0)


NOT_CALLABLE = 3.0


class RaisesInStep(OneRunLaw):
    """A law with a bug: zero volts until ``at`` [s], then its step raises a RuntimeError."""

    feedback = ("x", "q")
    label = "raises in step"

    def __init__(self, nominal: NominalModel, kp: float, at: float = 0.05) -> None:
        super().__init__(nominal, kp)
        self.at = at

    def voltage(self, inputs, state):
        if inputs.t >= self.at:
            raise RuntimeError(f"the law broke at t = {inputs.t:.4g} s")
        return np.zeros(self.nominal.robot.nv)


class WrongShapeInStep(RaisesInStep):
    """A law with a bug: zero volts until ``at`` [s], then one voltage too many."""

    label = "wrong shape in step"

    def voltage(self, inputs, state):
        return np.zeros(self.nominal.robot.nv + (inputs.t >= self.at))


class OvercurrentTrip(PythonLaw):
    """u_r = 0 (eq. 9) that trips once a measured current exceeds ``trip`` [A], as a drive's
    overcurrent protection would: it runs at small disturbances and trips at large ones, by
    raising (``action="raise"``) or by commanding NaN volts, which the engine stops as a
    diverged run (``action="nan"``)."""

    feedback = ("x", "q", "i")
    provided = ("rate_command",)
    label = "u_r = 0 with an overcurrent trip"

    def __init__(self, nominal: NominalModel, kp: float = 20.0, *, trip: float = 1.0,
                 action: str = "raise") -> None:
        super().__init__(nominal, kp)
        self.trip = float(trip)
        self.action = action

    def batch_voltage(self, t, inputs, state):
        voltage = self.nominal.k_r * inputs.rate_command
        tripped = np.max(np.abs(inputs.i), axis=1) > self.trip
        if np.any(tripped) and self.action == "raise":
            raise RuntimeError(f"overcurrent: |I_a| > {self.trip:g} A at t = {t:.3f} s")
        voltage[tripped] = np.nan
        return BatchOutput(voltage)

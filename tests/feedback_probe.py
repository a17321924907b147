"""Which feedback signals a controller really reads, in closed loop or in one call.

``Reading(controller)`` runs ``controller`` unchanged inside the simulator, as a law written in
Python for one run (:class:`~lcp_control.OneRunLaw`) that calls the controller's own
``voltage(inputs, state)`` at every stage, and records every feedback signal it reads from the
inputs; ``signals_read(controller, inputs)`` does the same for a single call. A controller's
declared ``feedback`` is only a claim; these record what the law actually used.
"""

from __future__ import annotations

import numpy as np

import lcp_control as lc
from lcp_control.control import FEEDBACK_SIGNALS


class _Logged:
    """The inputs of one call, noting each feedback signal read from them."""

    def __init__(self, inputs, read: set[str]) -> None:
        self._inputs, self._read = inputs, read

    def __getattr__(self, name: str):
        if name in FEEDBACK_SIGNALS:
            self._read.add(name)
        return getattr(self._inputs, name)


def signals_read(controller: lc.Law, inputs, state=None) -> set[str]:
    """The feedback signals one ``controller.voltage(inputs, state)`` call reads."""
    read: set[str] = set()
    state = np.asarray(controller.initial_state()) if state is None else state
    controller.voltage(_Logged(inputs, read), state)
    return read


class Reading(lc.OneRunLaw):
    """``inner`` as it is, with a record (``read``) of the feedback signals it reads.

    The inner law is prepared with the same stage times as the run, so at every call
    ``inputs.t`` is one of them and a compiled inner law reads its tabulated row there.
    """

    def __init__(self, inner: lc.Law) -> None:
        self.inner = inner  # first: __getattr__ below reads it
        super().__init__()
        self.feedback = tuple(inner.feedback)
        self.state = inner.state  # its results name the state as the inner law does
        self.read: set[str] = set()

    @property
    def label(self) -> str:
        return self.inner.label

    @property
    def state_size(self) -> int:
        return self.inner.state_size

    def __getattr__(self, name: str):  # diagnostics such as near_singular
        return getattr(self.__dict__["inner"], name)

    def initial_state(self) -> np.ndarray:
        return self.inner.initial_state()

    def prepare(self, times: np.ndarray) -> None:
        self.inner.prepare(times)

    def voltage(self, inputs, state):
        return self.inner.voltage(_Logged(inputs, self.read), state)

    def describe(self) -> dict:
        return self.inner.describe()

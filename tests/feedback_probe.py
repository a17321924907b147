"""Which feedback signals a controller really reads, in closed loop or in one call.

``Reading(controller)`` runs ``controller`` unchanged inside the simulator and records every
feedback signal its ``voltage`` reads from the inputs; ``signals_read(controller, inputs)``
does the same for a single call. A controller's declared ``feedback`` is only a claim; these
record what the law actually used.
"""

from __future__ import annotations

import numpy as np

import lcp_control as lc
from lcp_control.controllers import FEEDBACK_SIGNALS


class _Logged:
    """The inputs of one call, noting each feedback signal read from them."""

    def __init__(self, inputs, read: set[str]) -> None:
        self._inputs, self._read = inputs, read

    def __getattr__(self, name: str):
        if name in FEEDBACK_SIGNALS:
            self._read.add(name)
        return getattr(self._inputs, name)


def signals_read(controller: lc.Controller, inputs, state=None, state_rate=None) -> set[str]:
    """The feedback signals one ``controller.voltage`` call reads from ``inputs``."""
    read: set[str] = set()
    state = np.asarray(controller.initial_state()) if state is None else state
    state_rate = np.empty_like(state) if state_rate is None else state_rate
    controller.voltage(_Logged(inputs, read), state, state_rate)
    return read


class Reading(lc.Controller):
    """``inner`` as it is, with a record (``read``) of the feedback signals it reads."""

    def __init__(self, inner: lc.Controller) -> None:
        self.inner = inner
        self.feedback = tuple(inner.feedback)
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

    def voltage(self, inputs, state, state_rate):
        return self.inner.voltage(_Logged(inputs, self.read), state, state_rate)

    def describe(self) -> dict:
        return self.inner.describe()

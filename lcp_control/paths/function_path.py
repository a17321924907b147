"""Desired paths from a function of the user's: ``function(t) -> (X_d, Ẋ_d)``."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from lcp_control.core.exceptions import ParameterError
from lcp_control.core.imports import import_callable, source_sha256
from lcp_control.paths.curves import TaskPath


class FunctionPath(TaskPath):
    """X_d(t) [m], Ẋ_d(t) [m/s] (world frame) from a function of the user's.

    ``function(t)`` takes a 1-D array of times [s] (a copy) and returns (X_d, Ẋ_d), each of
    shape (len(t), 3) and finite; every call is checked, and a wrong result raises
    :class:`ParameterError` naming the function. It is given as a callable or by its import
    path ``"module:function"`` (a dotted attribute, e.g. ``"module:Class.method"``, works too).
    The path is defined for every t ≥ 0 as far as :meth:`check_span` knows. Ẋ_d must be the
    derivative of X_d; that is the function's promise, not checked here.

    Attributes:
        name: ``"module:function"``. ``source_sha256``: the hex SHA-256 of the module's source
            file (None when it has none), for result files.
    """

    kind = "function"

    def __init__(
        self, function: str | Callable[[np.ndarray], tuple[ArrayLike, ArrayLike]]
    ) -> None:
        if isinstance(function, str):
            self.name = function.strip()
            self.function = import_function(self.name)
        elif callable(function):
            self.function = function
            module = getattr(function, "__module__", type(function).__module__)
            self.name = f"{module}:{getattr(function, '__qualname__', type(function).__qualname__)}"
        else:
            raise ParameterError(f"path function {function!r}: expected a callable or its "
                                 f"import path 'module:function'")
        self.source_sha256 = source_sha256(self.function)

    def _sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        out = self.function(t.copy())
        try:
            xd, vd = out
        except (TypeError, ValueError):
            raise ParameterError(f"path function {self.name!r} returned a "
                                 f"{type(out).__name__}: expected a pair (X_d, Ẋ_d) of arrays "
                                 f"of shape ({t.size}, 3)") from None
        return self._checked("X_d", xd, t), self._checked("Ẋ_d", vd, t)

    def _checked(self, label: str, value: object, t: np.ndarray) -> np.ndarray:
        try:
            array = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(f"path function {self.name!r} returned a {label} that is not "
                                 f"an array of numbers: {type(value).__name__}") from None
        if array.shape != (t.size, 3):
            raise ParameterError(f"path function {self.name!r} returned {label} of shape "
                                 f"{array.shape} for {t.size} times: expected ({t.size}, 3)")
        bad = np.flatnonzero(~np.isfinite(array).all(axis=1))
        if bad.size:
            k = int(bad[0])
            raise ParameterError(f"path function {self.name!r} returned {label} = "
                                 f"{array[k].tolist()} at t = {t[k]:g} s: expected finite values")
        return array

    def describe(self) -> dict:
        """``kind``, the import path ``function`` and ``source_sha256``."""
        return {"kind": self.kind, "function": self.name, "source_sha256": self.source_sha256}

    def __repr__(self) -> str:
        return f"FunctionPath({self.name!r})"


def import_function(name: str) -> Callable:
    """The callable that the import path ``"module:function"`` names.

    Raises:
        ParameterError: a malformed name, a module that does not exist or fails to import, a
            missing attribute (listing the module's public callables) or one that is not
            callable (:func:`lcp_control.core.imports.import_callable`).
    """
    return import_callable(name, "path function", expected="a function",
                           example="mypaths:spiral")


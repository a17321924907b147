"""Numbers read from text (command lines, path and disturbance texts): finite, or a one-line
ParameterError naming where the text was given.

A leaf module: it imports only the toolkit's exceptions.
"""

from __future__ import annotations

import math

from lcp_control.core.exceptions import ParameterError


def parse_number(label: str, text: str) -> float:
    """A finite number from ``text``; ``label`` names where it was given."""
    try:
        value = float(text)
    except ValueError:
        raise ParameterError(f"{label}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise ParameterError(f"{label}: {text!r} is not a finite number")
    return value

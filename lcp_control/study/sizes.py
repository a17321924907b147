"""Basis sizes of a study from the command line: ``11 13`` or ranges ``11:19:2``."""

from __future__ import annotations

import re
from collections.abc import Iterable

from lcp_control.core.exceptions import ParameterError


def parse_sizes(tokens: Iterable[str]) -> tuple[int, ...]:
    """Basis sizes from CLI tokens: whole numbers ``11 13`` or inclusive ranges ``11:19:2``.

    Tokens may also be separated by commas or spaces inside one string. The result is sorted
    and without repeats.

    Raises:
        ParameterError: For a token that is not a size ≥ 1 or a non-empty range of them.
    """
    sizes: set[int] = set()
    words = [w for token in tokens for w in re.split(r"[,\s]+", str(token)) if w]
    if not words:
        raise ParameterError("no basis sizes given: expected e.g. '11 13' or '11:19:2'")
    for word in words:
        parts = word.split(":")
        if len(parts) > 3 or not all(re.fullmatch(r"[+-]?\d+", p) for p in parts):
            raise ParameterError(
                f"size {word!r}: expected a whole number of terms (e.g. 11) or a range "
                f"start:stop[:step] (e.g. 11:19:2)"
            )
        numbers = [int(p) for p in parts]
        if len(numbers) == 1:
            values = numbers
        else:
            start, stop = numbers[0], numbers[1]
            step = numbers[2] if len(numbers) == 3 else 1
            if step < 1:
                raise ParameterError(f"size range {word!r}: the step must be ≥ 1, got {step}")
            if stop < start:
                raise ParameterError(
                    f"size range {word!r} is empty: start {start} is after stop {stop} "
                    f"(ranges include stop and count up, e.g. 11:19:2)"
                )
            values = list(range(start, stop + 1, step))
        for value in values:
            if value < 1:
                raise ParameterError(f"size {value} (from {word!r}): a basis needs ≥ 1 terms")
        sizes.update(values)
    return tuple(sorted(sizes))

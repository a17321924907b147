"""The README's text, read by the tests that hold it to what the code does: its sections, the
rows of its choices table, and the numbers it prints (exact, or as a range a–b)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"

_SUPERSCRIPT = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻", "0123456789-")
#: A number as the README prints it: 0.952, −0.2572, 10⁻³, 2·10⁻⁴, 3·10⁴.
NUMBER = r"[−-]?(?:\d+(?:\.\d+)?(?:·10[⁻]?[⁰¹²³⁴⁵⁶⁷⁸⁹]+)?|10[⁻]?[⁰¹²³⁴⁵⁶⁷⁸⁹]+)"


def text() -> str:
    return README.read_text(encoding="utf-8")


def section(title: str) -> str:
    """The text of the ``## title`` section, up to the next ``## `` heading."""
    body = text()
    start = body.index(f"\n## {title}\n")
    end = body.find("\n## ", start + 1)
    return body[start:end if end >= 0 else None]


def choices_table() -> dict[str, str]:
    """The rows of the table in "Choices the paper leaves open": first cell → the whole row."""
    rows = {}
    for line in section("Choices the paper leaves open").splitlines():
        if line.startswith("| ") and not line.startswith("| choice |"):
            rows[line.split("|")[1].strip()] = line
    return rows


def number(printed: str) -> float:
    """The value of one number as the README prints it (:data:`NUMBER`)."""
    s = printed.replace("−", "-")
    sign = -1.0 if s.startswith("-") else 1.0
    s = s.lstrip("-")
    if "·10" in s:
        mantissa, power = s.split("·10")
        return sign * float(mantissa) * 10.0 ** int(power.translate(_SUPERSCRIPT))
    if s.startswith("10") and s[2:] and s[2] in "⁻⁰¹²³⁴⁵⁶⁷⁸⁹":
        return sign * 10.0 ** int(s[2:].translate(_SUPERSCRIPT))
    return sign * float(s)


def stated(row: str, pattern: str) -> float:
    """The number the README states in ``row`` where the literal ``pattern`` has ``{n}``
    (exactly one match)."""
    regex = re.escape(pattern).replace(re.escape("{n}"), f"({NUMBER})")
    found = re.findall(regex, row)
    assert len(found) == 1, f"README: expected one match of {pattern!r} in {row[:80]!r}…"
    return number(found[0])


@dataclass(frozen=True)
class Printed:
    """A number as printed: ``low``–``high`` for a range, ``low`` = ``high`` for an exact one,
    and half a unit of its last printed digit."""

    low: float
    high: float
    is_range: bool
    half_digit: float


def printed(cell: str) -> Printed:
    """The number of a printed cell: its range a–b when it shows one (after an optional
    median, "4.7726 (4.7544–4.7817)"), else its first number."""
    ranged = re.search(r"(\d+(?:\.\d+)?)–(\d+(?:\.\d+)?)", cell)
    if ranged:
        texts = ranged.groups()
    else:
        texts = (re.search(r"\d+(?:\.\d+)?", cell).group(0),) * 2
    decimals = max(len(t.partition(".")[2]) for t in texts)
    return Printed(float(texts[0]), float(texts[1]), bool(ranged), 0.5 * 10.0 ** -decimals)

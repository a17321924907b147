"""The documentation pages' text, read by the tests that hold it to what the code does: their
sections, the rows of the choices table, and the numbers they print (exact, or as a range a–b).

The pages are the MyST Markdown files under ``docs/`` (the getting-started, tutorial, model,
reproduction, performance and developing pages); ``README.md`` is read by ``test_readme.py``."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
#: The folders of the written pages (generated ones, such as the gallery's, are not read).
PAGE_FOLDERS = ("", "tutorials", "model", "reproduction")

_SUPERSCRIPT = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻", "0123456789-")
#: A number as the pages print it: 0.952, −0.2572, 10⁻³, 2·10⁻⁴, 3·10⁴ (a bare power of ten
#: first, so that a search reads 10⁻³ whole and not as 10).
NUMBER = r"[−-]?(?:10[⁻]?[⁰¹²³⁴⁵⁶⁷⁸⁹]+|\d+(?:\.\d+)?(?:·10[⁻]?[⁰¹²³⁴⁵⁶⁷⁸⁹]+)?)"


def pages() -> dict[str, str]:
    """Every written page: its path under ``docs/`` → its text."""
    found = {}
    for folder in PAGE_FOLDERS:
        for path in sorted((DOCS / folder).glob("*.md")):
            found[path.relative_to(DOCS).as_posix()] = path.read_text(encoding="utf-8")
    assert found, f"no pages under {DOCS}"
    return found


def page(name: str) -> str:
    """The text of one page, ``name`` its path under ``docs/`` (``model/choices.md``)."""
    return (DOCS / name).read_text(encoding="utf-8")


def text() -> str:
    """Every written page's text, one after the other."""
    return "\n".join(pages().values())


def section(title: str, body: str | None = None) -> str:
    """The text of the section headed ``title`` (at any level, exactly one in ``body``, every
    page by default), up to the next heading of its level or above."""
    body = text() if body is None else body
    found = list(re.finditer(rf"^(#+) {re.escape(title)}\n", body, flags=re.MULTILINE))
    assert len(found) == 1, f"docs: expected one heading {title!r}, found {len(found)}"
    start, level = found[0].start(), len(found[0].group(1))
    end = re.compile(rf"^#{{1,{level}}} ", flags=re.MULTILINE).search(body, found[0].end())
    return body[start:end.start() if end else None]


def choices_table() -> dict[str, str]:
    """The rows of the table in "Choices the paper leaves open": first cell → the whole row."""
    rows = {}
    for line in section("Choices the paper leaves open", page("model/choices.md")).splitlines():
        if line.startswith("| ") and not line.startswith("| choice |"):
            rows[line.split("|")[1].strip()] = line
    return rows


def number(printed: str) -> float:
    """The value of one number as the pages print it (:data:`NUMBER`)."""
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
    """The number the pages state in ``row`` where the literal ``pattern`` has ``{n}``
    (exactly one match)."""
    regex = re.escape(pattern).replace(re.escape("{n}"), f"({NUMBER})")
    found = re.findall(regex, row)
    assert len(found) == 1, f"docs: expected one match of {pattern!r} in {row[:80]!r}…"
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

"""The Performance page quotes its figures from the records of the commands that printed them.

Timings cannot be asserted (they depend on the machine and its load), so the page's speed,
memory and build figures are held to a different rule: each section cites the records it
quotes, ``benchmarks/records/NAME.txt`` (what ``benchmarks/record.py NAME -- COMMAND`` kept of
the command's output, with the commit, the machine and its load), and every number in the
section's text is a number printed in one of them. A figure typed by hand, rounded, or left
from an older measurement fails here.
"""

from __future__ import annotations

import re

import pytest
from docs_text import DOCS, NUMBER, ROOT, number, pages

RECORDS = ROOT / "benchmarks" / "records"
CITATION = re.compile(r"benchmarks/records/([\w-]+)\.txt")
#: Digits grouped by spaces, as the pages print large counts: 43 201, 4 320 000.
_GROUPED = re.compile(r"(?<![\d.])\d{1,3}(?: \d{3})+(?![\d.])")
#: What a page's check skips: fenced blocks and directives, inline code, link targets, and
#: equation numbers (which name the paper's equations, not a measurement).
_SKIPPED = (re.compile(r"^(```|~~~).*?^\1[ \t]*$", re.MULTILINE | re.DOTALL),
            re.compile(r"`[^`\n]*`"), re.compile(r"\]\([^)\s]*\)"),
            re.compile(r"eqs?\. \([\d,–() ]+\)"))
#: A number as a program prints it: 0.6773, 43201, 4.32e+07.
_RECORD_NUMBER = re.compile(r"\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def _value(x: float) -> float:
    """A number's magnitude to 12 digits, so that one value printed two ways (4.32·10⁷ on a
    page, 4.32e+07 in a record) meets itself and a rounded figure (0.68 for 0.6773) does not."""
    return float(f"{abs(x):.12g}")


def page_numbers(text: str) -> list[float]:
    """The numbers of a page's prose and tables (:func:`_value`)."""
    for pattern in _SKIPPED:
        text = pattern.sub(" ", text)
    text = _GROUPED.sub(lambda m: m.group(0).replace(" ", ""), text)
    return [_value(number(m)) for m in re.findall(NUMBER, text)]


def record_numbers(text: str) -> set[float]:
    """Every number a record prints (:func:`_value`)."""
    text = _GROUPED.sub(lambda m: m.group(0).replace(" ", ""), text)
    return {_value(float(m)) for m in _RECORD_NUMBER.findall(text)}


def sections(text: str) -> list[tuple[str, str]]:
    """A page cut at its headings of level 2 (``##``): (heading, text); the text before the
    first one is headed by the page's title."""
    parts = re.split(r"^(## .*)$", text, flags=re.MULTILINE)
    found = [(parts[0].splitlines()[0], parts[0])]
    found += [(parts[i], parts[i + 1]) for i in range(1, len(parts), 2)]
    return found


def quoting_pages() -> dict[str, str]:
    """The pages that cite a record."""
    return {name: body for name, body in pages().items() if CITATION.search(body)}


def test_the_performance_page_quotes_records() -> None:
    assert "performance.md" in quoting_pages()
    performance = (DOCS / "performance.md").read_text(encoding="utf-8")
    for heading, body in sections(performance)[1:]:
        assert CITATION.search(body), f"performance.md, {heading!r}: cites no record"


@pytest.mark.parametrize("name", sorted(quoting_pages()))
def test_every_number_is_in_a_record_the_section_cites(name: str) -> None:
    body = quoting_pages()[name]
    missing = []
    for index, (heading, text) in enumerate(sections(body)):
        # a page's opening (its machine, its versions) is held to every record it cites
        cited = sorted(set(CITATION.findall(body if index == 0 else text)))
        known: set[float] = set()
        for record in cited:
            path = RECORDS / f"{record}.txt"
            assert path.is_file(), f"{name}, {heading!r}: cites {path.name}, which is missing"
            known |= record_numbers(path.read_text(encoding="utf-8"))
        missing += [f"{heading!r}: {n}" for n in page_numbers(text) if n not in known]
    assert not missing, (f"{name}: numbers in no record their section cites "
                         f"({', '.join(sorted(set(missing)))})")


def test_every_record_says_what_ran_where() -> None:
    records = sorted(RECORDS.glob("*.txt"))
    assert records, f"no records in {RECORDS}"
    cited = {record for body in pages().values() for record in CITATION.findall(body)}
    for path in records:
        header = "\n".join(path.read_text(encoding="utf-8").splitlines()[:7])
        for key in ("command", "commit", "date", "machine", "versions", "load average",
                    "wall time"):
            assert re.search(rf"^{key}[^:\n]*: \S", header, re.MULTILINE), f"{path.name}: no {key}"
        script = re.search(r"^command: python (\S+\.py)", header, re.MULTILINE)
        if script:
            assert (ROOT / script.group(1)).is_file(), f"{path.name}: no {script.group(1)}"
        assert path.stem in cited, f"{path.name}: quoted by no page"


def test_the_check_reads_numbers_as_the_pages_print_them() -> None:
    # the two sides' forms of one number meet; a rounded or different figure does not
    assert page_numbers("4.32·10⁷ steps, 43 201 samples, 10⁻³, 0.68×") == [
        4.32e7, 43201, 0.001, 0.68]
    assert record_numbers("4.32e+07 43201 0.001 0.6773") == {4.32e7, 43201, 0.001, 0.6773}
    assert 0.68 not in record_numbers("0.6773")
    assert page_numbers("`--batch 64` [x](a/b2.md) eq. (9) 7") == [7]

"""Error messages about a URDF: which file, which line, which element, quoted safely."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from lxml import etree

from lcp_control.core.exceptions import RobotDescriptionError, UnsupportedRobotError

#: Longest name or value quoted in a message.
MAX_QUOTE = 80


def quote(text: object) -> str:
    """``repr`` of untrusted text, cut to :data:`MAX_QUOTE` characters."""
    text = str(text)
    if len(text) > MAX_QUOTE:
        text = text[: MAX_QUOTE - 3] + "..."
    return repr(text)


def listing(names: Iterable[object], limit: int = 20) -> str:
    """Sorted, quoted names, at most ``limit`` of them: ``['a', 'b', ... (3 more)]``."""
    names = sorted(str(n) for n in names)
    shown = ", ".join(quote(n) for n in names[:limit])
    if len(names) > limit:
        shown += f", ... ({len(names) - limit} more)"
    return f"[{shown}]"


def describe(el: etree._Element) -> str:
    """``line 12: <joint name='elbow'> <limit>`` for an element, naming its link or joint."""
    if el.tag == "robot":
        return f"line {el.sourceline}: <robot>"
    parts = []
    node: etree._Element | None = el
    while node is not None and node.tag != "robot":
        if node.tag in ("link", "joint", "material") and node.get("name") is not None:
            parts.append(f"<{node.tag} name={quote(node.get('name'))}>")
            break
        parts.append(f"<{node.tag}>")
        node = node.getparent()
    return f"line {el.sourceline}: " + " ".join(reversed(parts))


class Source:
    """The URDF file being read; builds the errors that name it.

    Attributes:
        path: The file, as it is named in every message.
    """

    def __init__(self, path: Path) -> None:
        self.path = path

    def error(self, el: etree._Element | None, message: str) -> RobotDescriptionError:
        """An invalid description, at ``el`` (or the whole file when ``None``)."""
        where = f"{describe(el)}: " if el is not None else ""
        return RobotDescriptionError(f"{self.path}: {where}{message}")

    def unsupported(self, el: etree._Element, message: str) -> UnsupportedRobotError:
        """A valid description of something the toolkit does not model, at ``el``."""
        return UnsupportedRobotError(f"{self.path}: {describe(el)}: {message}")

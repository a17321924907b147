"""Safe parsing: bytes on disk to an lxml tree, with every XML-level attack refused.

One parser configuration, :func:`xml_parser`, serves every XML file the toolkit reads (URDFs
here, Collada meshes in the viewer): no entity expansion, no DTD, no network, no recovery from
syntax errors, and libxml2's own size limits left on (``huge_tree=False``: text nodes of at most
10 MB, nesting of at most 256). On top of it, a URDF is bounded in bytes, elements and depth
before anything else looks at it, and unexpanded xacro is refused.
"""

from __future__ import annotations

from pathlib import Path

from lxml import etree

from lcp_control.core.exceptions import RobotDescriptionError
from lcp_control.model.urdf.messages import describe, quote

#: Largest URDF file read, in bytes (the largest example-robot-data URDF is ~210 kB).
MAX_URDF_BYTES = 4 * 1024 * 1024
#: Most XML elements in one file (example-robot-data: at most ~4,100).
MAX_ELEMENTS = 50_000
#: Deepest XML element nesting (URDF needs 5 or 6 levels).
MAX_XML_DEPTH = 32


def xml_parser() -> etree.XMLParser:
    """The hardened lxml parser: entities, DTDs, network access and recovery all off.

    Comments and processing instructions are dropped, so nothing of them reaches the cleaned
    XML. ``huge_tree`` stays off, keeping libxml2's limits on text-node size and nesting.
    """
    return etree.XMLParser(
        resolve_entities=False, no_network=True, load_dtd=False, dtd_validation=False,
        huge_tree=False, remove_comments=True, remove_pis=True, recover=False,
    )


def parse_file(path: Path) -> etree._Element:
    """Read and parse the URDF at ``path``; raise :class:`RobotDescriptionError` naming it.

    Refused: a missing or non-regular file, more than :data:`MAX_URDF_BYTES` bytes, an empty
    file, text that is not UTF-8, any ``<!DOCTYPE``/``<!ENTITY`` declaration, malformed XML,
    more than :data:`MAX_ELEMENTS` elements or nesting deeper than :data:`MAX_XML_DEPTH`, and
    xacro (its namespace, or ``$(...)``/``${...}`` in an attribute).
    """
    data = _read_bytes(path)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise RobotDescriptionError(
            f"{path}: not UTF-8 text (invalid byte at offset {exc.start}); URDF files must be UTF-8"
        ) from None
    for marker in ("<!DOCTYPE", "<!ENTITY"):
        if marker in text:
            raise RobotDescriptionError(
                f"{path}: contains a {marker} declaration; DTDs and entities are refused "
                "(they can read local files or expand exponentially)"
            )
    try:
        root = etree.fromstring(data, xml_parser())
    except etree.XMLSyntaxError as exc:
        if "xacro" in text:
            raise xacro_error(path) from None
        raise RobotDescriptionError(
            f"{path}: not well-formed XML (line {exc.lineno}: {quote(exc.msg)})"
        ) from None
    if root is None:
        raise RobotDescriptionError(f"{path}: no XML element found, expected <robot>")
    docinfo = root.getroottree().docinfo
    if docinfo.doctype or docinfo.internalDTD is not None or docinfo.externalDTD is not None:
        raise RobotDescriptionError(f"{path}: contains a DOCTYPE; DTDs and entities are refused")
    _check_bounds(path, root)
    _check_xacro(path.resolve(), root)
    return root


def xacro_error(path: Path) -> RobotDescriptionError:
    """The error for a xacro file handed over as a URDF."""
    return RobotDescriptionError(
        f"{path}: this is a xacro file, not a URDF; expand it first with xacro, e.g. "
        "`xacro robot.urdf.xacro > robot.urdf`, and load the result"
    )


def _read_bytes(path: Path) -> bytes:
    try:
        if not path.is_file():
            raise RobotDescriptionError(f"{path}: no such URDF file (or not a regular file)")
        with path.open("rb") as handle:
            data = handle.read(MAX_URDF_BYTES + 1)
    except OSError as exc:
        raise RobotDescriptionError(f"{path}: cannot read the URDF file ({exc.strerror})") from None
    if len(data) > MAX_URDF_BYTES:
        raise RobotDescriptionError(
            f"{path}: file is larger than {MAX_URDF_BYTES} bytes; a URDF this large is refused"
        )
    if not data.strip():
        raise RobotDescriptionError(f"{path}: file is empty, expected a <robot> XML document")
    return data


def _check_bounds(path: Path, root: etree._Element) -> None:
    count = 0
    stack = [(root, 1)]
    while stack:
        el, depth = stack.pop()
        count += 1
        if count > MAX_ELEMENTS:
            raise RobotDescriptionError(
                f"{path}: more than {MAX_ELEMENTS} XML elements; a URDF this large is refused"
            )
        if depth > MAX_XML_DEPTH:
            raise RobotDescriptionError(
                f"{path}: line {el.sourceline}: XML elements nested more than {MAX_XML_DEPTH} deep"
            )
        if isinstance(el, etree._Entity):
            raise RobotDescriptionError(
                f"{path}: line {el.sourceline}: entity reference {quote(el.text)}; "
                "entities are refused"
            )
        stack.extend((child, depth + 1) for child in el)


def _is_xacro_tag(tag: object) -> bool:
    return isinstance(tag, str) and tag.startswith("{") and "xacro" in tag[1 : tag.find("}")]


def _check_xacro(path: Path, root: etree._Element) -> None:
    for el in root.iter():
        if _is_xacro_tag(el.tag):
            raise xacro_error(path)
        for key, value in el.attrib.items():
            if "$(" in value or "${" in value or _is_xacro_tag(key):
                raise RobotDescriptionError(
                    f"{path}: {describe(el)}: attribute {key}={quote(value)} holds an "
                    "unexpanded xacro expression; run xacro on the file first"
                )

"""The URDF elements lcp-control reads, the values their attributes may hold, and one checker.

:data:`ROBOT` is a declarative table: for each element its tag, how many may appear, its
attributes and its children; for each attribute whether it is a name, one of a set of words, or
``count`` finite numbers within a bound (optionally ``>= minimum``, ``> 0`` or non-zero).
:func:`check` walks a parsed tree against it and raises on the first value that does not fit,
naming the file, line, element and attribute. Elements the table does not name (``<gazebo>``,
``<transmission>``, ...) are left alone. Names being unique and references resolving are the
kinematic tree's business (:mod:`.tree`), masses and inertias being physical Pinocchio's model's
(:mod:`.physics`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

from lxml import etree

from lcp_control.model.urdf.messages import Source, quote

#: Most links in one robot (example-robot-data: at most 130).
MAX_LINKS = 1000
#: Largest |coordinate| of an origin, and largest geometry size, in metres.
MAX_LENGTH = 1e3
#: Largest |angle| of an origin's rpy, in radians.
MAX_ANGLE = 1e3
#: Largest |lower|, |upper| of a joint limit (rad or m).
MAX_POSITION_LIMIT = 1e3
#: Largest effort (N·m or N), velocity (rad/s or m/s), damping and friction.
MAX_RATE = 1e9
#: Largest link mass [kg] and inertia component [kg·m²].
MAX_MASS = 1e6
MAX_INERTIA = 1e6

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed")
UNSUPPORTED_JOINT_TYPES = ("floating", "planar")
MOVING_TYPES = ("revolute", "continuous", "prismatic")
LIMITED_TYPES = ("revolute", "prismatic")
SHAPES = ("box", "cylinder", "sphere", "mesh")

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


@dataclass(frozen=True)
class Text:
    """A non-empty string (a name, a link reference, a file name)."""

    missing: str = "<{tag}> without a {attr!r} attribute"


@dataclass(frozen=True)
class Choice:
    """One word out of ``values``; words in ``unsupported`` are valid URDF the toolkit refuses
    with :class:`~lcp_control.core.exceptions.UnsupportedRobotError`, giving ``reason``."""

    values: tuple[str, ...]
    unsupported: tuple[str, ...] = ()
    reason: str = ""


@dataclass(frozen=True)
class Numbers:
    """``count`` finite numbers separated by spaces, each within ``±bound``.

    Attributes:
        default: Text URDF assumes when the attribute is absent; ``None``: it must be present,
            unless ``optional``.
        optional: An absent attribute is fine (and nothing is assumed).
        required_for: Joint types for which an ``optional`` attribute must be present after all.
        missing: Message when a required attribute is absent (``{attr}``, ``{tag}``, ``{type}``
            are filled in).
        minimum, positive, nonzero: Each value ``>= minimum``, ``> 0``, ``!= 0``.
        direction_for: Joint types for which the vector must not be zero (a joint axis).
    """

    count: int
    bound: float
    default: str | None = None
    optional: bool = False
    required_for: tuple[str, ...] = ()
    missing: str = "missing attribute {attr!r}, expected {what}"
    minimum: float | None = None
    positive: bool = False
    nonzero: bool = False
    direction_for: tuple[str, ...] = ()


Attribute = Text | Choice | Numbers


@dataclass(frozen=True)
class Element:
    """An element, the attributes it may carry and the children it may hold.

    Attributes:
        tag: The element's tag.
        count: ``"1"`` exactly one, ``"?"`` at most one, ``"*"`` any number, ``"+"`` at least
            one (and at most ``most``).
        required_for: Joint types for which a ``"?"`` element must be present.
        missing: Message when a required element is absent (``{tag}``, ``{type}`` filled in).
        attributes: Attribute name → rule, checked in this order.
        any_attribute: Rule for every attribute the element carries (calibration values).
        children: Child elements, checked in this order after the attributes.
        shapes: The element holds exactly one child, among these.
        ordered: Two attributes with ``first <= second`` for the joint types ``ordered_for``.
        kind: Attribute whose value is the joint type the ``*_for`` rules of this element and
            its descendants are matched against.
    """

    tag: str
    count: str = "?"
    most: int | None = None
    required_for: tuple[str, ...] = ()
    missing: str = "missing <{tag}> element"
    attributes: dict[str, Attribute] = field(default_factory=dict)
    any_attribute: Numbers | None = None
    children: tuple[Element, ...] = ()
    shapes: tuple[Element, ...] = ()
    ordered: tuple[str, str] | None = None
    ordered_for: tuple[str, ...] = ()
    kind: str | None = None


ORIGIN = Element("origin", attributes={
    "xyz": Numbers(3, MAX_LENGTH, default="0 0 0"),
    "rpy": Numbers(3, MAX_ANGLE, default="0 0 0"),
})
GEOMETRY = Element("geometry", count="1", shapes=(
    Element("box", attributes={"size": Numbers(3, MAX_LENGTH, positive=True)}),
    Element("cylinder", attributes={
        "radius": Numbers(1, MAX_LENGTH, positive=True),
        "length": Numbers(1, MAX_LENGTH, positive=True),
    }),
    Element("sphere", attributes={"radius": Numbers(1, MAX_LENGTH, positive=True)}),
    Element("mesh", attributes={
        "filename": Text(),
        "scale": Numbers(3, MAX_LENGTH, optional=True, nonzero=True),
    }),
))
LINK = Element("link", count="+", most=MAX_LINKS,
               missing="no <link> element; a robot needs at least one link",
               attributes={"name": Text()}, children=(
    Element("inertial", children=(
        ORIGIN,
        Element("mass", count="1", attributes={"value": Numbers(1, MAX_MASS, minimum=0.0)}),
        Element("inertia", count="1", attributes={
            a: Numbers(1, MAX_INERTIA) for a in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        }),
    )),
    Element("visual", count="*", children=(ORIGIN, GEOMETRY)),
    Element("collision", count="*", children=(ORIGIN, GEOMETRY)),
))
_BOUND = Numbers(
    1, MAX_POSITION_LIMIT, optional=True, required_for=LIMITED_TYPES,
    missing="missing attribute {attr!r}: a {type} joint needs lower and upper (URDF defaults "
    "both to 0, which locks the joint); use type='continuous' for an unlimited revolute joint",
)
JOINT = Element("joint", count="*", kind="type", attributes={
    "name": Text(),
    "type": Choice(JOINT_TYPES, UNSUPPORTED_JOINT_TYPES,
                   "lcp-control models fixed-base arms, floating bases are out of scope"),
}, children=(
    Element("parent", count="1", attributes={"link": Text()}),
    Element("child", count="1", attributes={"link": Text()}),
    ORIGIN,
    Element("axis", attributes={
        "xyz": Numbers(3, 1e6, default="1 0 0", direction_for=MOVING_TYPES),
    }),
    Element("limit", required_for=LIMITED_TYPES,
            missing="a {type} joint needs <limit lower= upper= effort= velocity=>; missing "
            "<limit> element",
            attributes={
                "effort": Numbers(1, MAX_RATE, minimum=0.0),
                "velocity": Numbers(1, MAX_RATE, minimum=0.0),
                "lower": _BOUND,
                "upper": _BOUND,
            }, ordered=("lower", "upper"), ordered_for=LIMITED_TYPES),
    Element("dynamics", attributes={
        "damping": Numbers(1, MAX_RATE, default="0", minimum=0.0),
        "friction": Numbers(1, MAX_RATE, default="0", minimum=0.0),
    }),
    Element("safety_controller", count="*", any_attribute=Numbers(1, MAX_RATE)),
    Element("calibration", count="*", any_attribute=Numbers(1, MAX_RATE)),
    Element("mimic", attributes={
        "multiplier": Numbers(1, 1e6, optional=True),
        "offset": Numbers(1, 1e6, optional=True),
    }),
))
#: The document: ``<robot name>`` with its links, then its joints.
ROBOT = Element("robot", count="1", attributes={
    "name": Text(missing="<robot> has no 'name' attribute"),
}, children=(LINK, JOINT))
#: Elements checked wherever they appear (colours of materials, global or inline).
ANYWHERE = (Element("color", attributes={"rgba": Numbers(4, 1e3, minimum=0.0)}),)


def check(root: etree._Element, source: Source) -> None:
    """Check ``root`` against :data:`ROBOT` and :data:`ANYWHERE`; raise on the first misfit.

    Raises:
        RobotDescriptionError: A missing, repeated or malformed element or attribute.
        UnsupportedRobotError: A joint type the toolkit does not model.
    """
    if root.tag != ROBOT.tag:
        raise source.error(None, f"root element is <{quote(root.tag)[1:-1]}>, expected <robot>")
    _check_element(root, ROBOT, source, None)
    for rule in ANYWHERE:
        for el in root.iter(rule.tag):
            _check_element(el, rule, source, None)


def numbers(el: etree._Element, attr: str, default: str = "") -> list[float]:
    """Values of an attribute :func:`check` has accepted (``default`` when absent)."""
    return [float(t) for t in el.get(attr, default).split()]


def _check_element(el: etree._Element, rule: Element, source: Source, kind: str | None) -> None:
    """``el`` against ``rule``; ``kind`` is the type of the joint ``el`` belongs to."""
    for attr, spec in rule.attributes.items():
        _check_attribute(el, attr, spec, source, kind)
        if attr == rule.kind:
            kind = el.get(attr)
    if rule.any_attribute is not None:
        for attr in el.attrib:
            _check_attribute(el, attr, rule.any_attribute, source, kind)
    if rule.ordered is not None and kind in rule.ordered_for:
        first, second = rule.ordered
        if numbers(el, first)[0] > numbers(el, second)[0]:
            raise source.error(
                el, f"{first}={quote(el.get(first))} > {second}={quote(el.get(second))}; "
                f"expected {first} <= {second}"
            )
    if rule.shapes:
        shapes = [child for child in el if isinstance(child.tag, str)]
        tags = [s.tag for s in rule.shapes]
        if len(shapes) != 1 or shapes[0].tag not in tags:
            found = [str(s.tag) for s in shapes]
            raise source.error(
                el, f"expected exactly one shape among {tags}, found {found[:5]}"
            )
        _check_element(shapes[0], rule.shapes[tags.index(shapes[0].tag)], source, kind)
    for child in rule.children:
        found = el.findall(child.tag)
        if child.count in ("1", "?") and len(found) > 1:
            raise source.error(found[1], f"more than one <{child.tag}>, expected exactly one")
        required = child.count in ("1", "+") or kind in child.required_for
        if required and not found:
            raise source.error(el, child.missing.format(tag=child.tag, type=kind))
        if child.most is not None and len(found) > child.most:
            raise source.error(
                el, f"{len(found)} {child.tag}s, more than the {child.most} this toolkit accepts"
            )
        for sub in found:
            _check_element(sub, child, source, kind)


def _check_attribute(
    el: etree._Element, attr: str, spec: Attribute, source: Source, kind: str | None
) -> None:
    raw = el.get(attr)
    if isinstance(spec, Text):
        if not raw:
            raise source.error(el, spec.missing.format(tag=el.tag, attr=attr))
    elif isinstance(spec, Choice):
        if raw in spec.unsupported:
            raise source.unsupported(
                el, f"{el.tag} {attr} {raw!r} is not supported: {spec.reason}; supported "
                f"{attr}s: {list(spec.values)}"
            )
        if raw not in spec.values:
            raise source.error(el, f"attribute {attr}={quote(raw)}: expected one of "
                               f"{list(spec.values)}")
    else:
        _check_numbers(el, attr, spec, source, kind)


def _check_numbers(
    el: etree._Element, attr: str, spec: Numbers, source: Source, kind: str | None
) -> None:
    raw = el.get(attr, spec.default)
    what = f"{spec.count} finite numbers" if spec.count > 1 else "a finite number"
    if raw is None:
        if spec.optional and kind not in spec.required_for:
            return
        raise source.error(el, spec.missing.format(attr=attr, tag=el.tag, type=kind, what=what))
    tokens = raw.split()
    if len(tokens) != spec.count or not all(_NUMBER.fullmatch(t) for t in tokens):
        raise source.error(el, f"attribute {attr}={quote(raw)}: expected {what}")
    values = [float(t) for t in tokens]
    for v in values:
        if not math.isfinite(v) or abs(v) > spec.bound:
            raise source.error(
                el, f"attribute {attr}={quote(raw)}: expected values within ±{spec.bound:g}"
            )
        if spec.minimum is not None and v < spec.minimum:
            raise source.error(
                el, f"attribute {attr}={quote(raw)}: expected values >= {spec.minimum:g}"
            )
        if spec.positive and v <= 0:
            raise source.error(el, f"attribute {attr}={quote(raw)}: expected values > 0")
        if spec.nonzero and v == 0:
            raise source.error(el, f"attribute {attr}={quote(raw)}: expected non-zero")
    if kind in spec.direction_for and math.sqrt(sum(v * v for v in values)) < 1e-9:
        raise source.error(
            el, f"attribute {attr}={quote(raw)}: a zero axis; expected a non-zero direction"
        )

"""Laws by name: the built-in ones, the registered ones and any import path.

A scenario names its law (:mod:`lcp_control.control.scenario`); :func:`resolve_law` turns the
name into a :class:`RegisteredLaw`, trying in order

1. the built-in laws :data:`LAWS` (``legendre``, ``no-robust``, ``conventional``), factories
   of :mod:`lcp_control.control.builtin` like any other;
2. an import path ``"package.module:Attribute"`` (a name with a colon);
3. a name registered in the entry-point group :data:`GROUP` by an installed distribution::

       [project.entry-points."lcp_control.laws"]
       fixed-bound = "mypackage.laws:fixed_bound"

A registered law (2 or 3) is a callable with the contract

    factory(nominal: NominalModel, kp: float, **parameters) -> Law

``nominal`` is the scenario's nominal model (:class:`~lcp_control.control.NominalModel`),
``kp`` the task-space gain K_p [1/s] of the experiment (``law.kp``), and ``parameters`` the
entries of ``law.parameters`` that its signature names (keyword parameters after the first
two; a ``**kwargs`` takes them all). A keyword named in :data:`CONTEXT` is no parameter: the
run supplies it (the run's ``duration`` [s]; the ``true_plant``, for a law with a known bound
such as the conventional one; the true ``disturbance_norm`` max ‖φ(t)‖ [V]).
A :class:`~lcp_control.control.Law` subclass whose
``__init__(self, nominal, kp, ...)`` has that form qualifies as it is. The law travels between
processes as its name and is resolved again where it runs, so a worker (``--jobs``, Dask) needs
the same import path or installed distribution.

Every failure is one line that names the law, what was tried and what was expected:
:class:`~lcp_control.core.exceptions.LawNotFoundError` (an unknown name, listing the laws there
are), :class:`~lcp_control.core.exceptions.LawError` (the path does not import, the attribute is
missing or not callable, the signature has no ``nominal, kp``, the call returns something else
than a Law) and :class:`~lcp_control.core.exceptions.ParameterError` (a parameter the law
does not accept, listing those it does, or one it needs and was not given).
"""

from __future__ import annotations

import difflib
import functools
import importlib.metadata
import inspect
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass

# the base class under a private name: this module's old `Law` (0.1) is RegisteredLaw
from lcp_control.control.law import Law as _Law
from lcp_control.control.nominal import NominalModel
from lcp_control.core.deprecation import renamed_attributes
from lcp_control.core.exceptions import LawError, LawNotFoundError, LcpError, ParameterError
from lcp_control.core.imports import import_callable, source_sha256

#: The entry-point group that registers laws by name.
GROUP = "lcp_control.laws"
#: The built-in laws: the paper's Legendre law, its u_r = 0 variant, the conventional law.
LAWS = ("legendre", "no-robust", "conventional")
#: What a run supplies to a factory that names it (module docstring); no law parameter.
CONTEXT = ("duration", "true_plant", "disturbance_norm")
#: What a registered law must be, as the messages say it.
CONTRACT = "a factory(nominal, kp, **parameters) returning a lcp_control Law"


@dataclass(frozen=True)
class RegisteredLaw:
    """A law that a scenario names.

    Attributes:
        name: The name as given (``"no-robust"``, ``"mylaws:fixed_bound"``, ``"fixed-bound"``).
        origin: Where it was found: ``"built-in"``, ``"import path"`` or ``"entry point
            <value> of <distribution>"``.
        factory: The callable.
        parameters: The keyword parameters it accepts beyond ``nominal`` and ``kp`` (and the
            :data:`CONTEXT` it asks for).
        required: Those of them without a default.
        any_parameters: Whether it takes ``**kwargs`` (then every parameter is accepted).
        context: The names of :data:`CONTEXT` it asks for.
    """

    name: str
    origin: str
    factory: Callable[..., _Law]
    parameters: tuple[str, ...] = ()
    required: tuple[str, ...] = ()
    any_parameters: bool = False
    context: tuple[str, ...] = ()

    @property
    def built_in(self) -> bool:
        """Whether this is one of :data:`LAWS`."""
        return self.origin == "built-in"

    def accepts(self, parameter: str) -> bool:
        """Whether ``parameter`` reaches this law."""
        return self.any_parameters or parameter in self.parameters

    def select(self, parameters: Mapping[str, object]) -> dict[str, object]:
        """The entries of ``parameters`` this law accepts (none for a built-in law)."""
        return {k: v for k, v in parameters.items() if self.accepts(k)}

    def check_parameters(self, parameters: Mapping[str, object]) -> None:
        """Raise :class:`ParameterError` for a parameter this law does not accept, or one it
        needs that ``parameters`` lacks, naming the law and the parameters it accepts."""
        reserved = sorted(k for k in parameters if k in CONTEXT)
        if reserved:
            raise ParameterError(f"law.parameters {reserved}: the run supplies these to a law "
                                 f"(lcp_control.control.registry.CONTEXT); they are no parameters")
        unknown = sorted(k for k in parameters if not self.accepts(k))
        if unknown:
            raise ParameterError(
                f"law {self.name!r} ({self.origin}) does not accept the parameters {unknown}; "
                f"it accepts {self.accepted_text()}")
        missing = [k for k in self.required if k not in parameters]
        if missing:
            raise ParameterError(
                f"law {self.name!r} ({self.origin}) needs the parameters {missing}: give them in "
                f"law.parameters (lcp-bench --set law.NAME=VALUE)")

    def accepted_text(self) -> str:
        """The parameters it accepts, for messages: ``['gain']``, ``none``, ``any``."""
        if self.any_parameters:
            return "any (it takes **kwargs)"
        return str(list(self.parameters)) if self.parameters else "none"

    def build(self, nominal: NominalModel, kp: float, *,
              context: Callable[[str], object] | None = None,
              **parameters: object) -> _Law:
        """The controller of this law on ``nominal`` with gain ``kp`` [1/s].

        ``context(name)`` gives each name of :data:`CONTEXT` the factory asks for.

        Raises:
            ParameterError: a parameter the law does not accept, or one it needs is missing.
            LawError: the law asks for a context no run gave, or the call returns something
                that is not a Law.
        """
        self.check_parameters(parameters)
        supplied = {}
        for name in self.context:
            if context is None:
                raise LawError(f"law {self.name!r} ({self.origin}) needs the run's {name!r}: "
                               f"build it through lcp_control.experiment.stages.build_controller")
            supplied[name] = context(name)
        try:
            controller = self.factory(nominal, kp, **parameters, **supplied)
        except LcpError:
            raise  # the law's own message, naming what it refused
        except Exception as error:  # a parameter of the wrong kind, most likely
            raise LawError(f"law {self.name!r} ({self.origin}) could not be built with "
                           f"{dict(parameters)!r}: {type(error).__name__}: {error}") from error
        if not isinstance(controller, _Law):
            kind = type(controller).__name__
            article = "an" if kind[:1].lower() in "aeiou" else "a"
            raise LawError(f"law {self.name!r} ({self.origin}) returned {article} {kind}: "
                           f"expected {CONTRACT}")
        return controller

    def label(self, parameters: Mapping[str, object]) -> str:
        """The law's name with the parameters it received, for tables:
        ``"mylaws:fixed_bound(rho=2.0)"``, the bare name without parameters."""
        return self.name + parameters_text(parameters)

    def describe(self, parameters: Mapping[str, object]) -> dict:
        """The law's name, origin, the SHA-256 of its module's source and the ``parameters``
        it received, for result files."""
        return {"name": self.name, "origin": self.origin,
                "source_sha256": source_sha256(self.factory), "parameters": dict(parameters)}


@functools.cache
def resolve_law(name: str) -> RegisteredLaw:
    """The law ``name`` names: built in, an import path ``"package.module:Attribute"``, or a
    name registered in the entry-point group :data:`GROUP` (module docstring).

    Resolved once per process (later calls return the same :class:`RegisteredLaw`); call
    ``resolve_law.cache_clear()`` after installing a distribution into a running process.

    Raises:
        LawNotFoundError: no law of that name, listing the built-in and registered ones.
        LawError: the path or entry point does not import, or does not name a law factory.
    """
    if name in LAWS:
        from lcp_control.control import builtin

        return _registered(name, "built-in", getattr(builtin, name.replace("-", "_")))
    if ":" in name:
        factory = import_callable(name, "law", expected=CONTRACT,
                                  example="mypackage.laws:fixed_bound",
                                  form="package.module:Attribute", error=LawError)
        return _registered(name, "import path", factory)
    points = [ep for ep in importlib.metadata.entry_points(group=GROUP) if ep.name == name]
    if not points:
        raise LawNotFoundError(name, [*LAWS, *registered_names()])
    values = sorted({ep.value for ep in points})
    if len(values) > 1:
        raise LawError(f"law {name!r} is registered twice in the entry-point group {GROUP!r}, "
                       f"as {values}: expected one")
    point = points[0]
    target = f"{point.module}:{point.attr}" if point.attr else point.value
    factory = import_callable(target, f"law {name!r}, registered by {_distribution(point)} as",
                              expected=CONTRACT, example="mypackage.laws:fixed_bound",
                              form="package.module:Attribute", error=LawError)
    origin = f"entry point {target!r} of {_distribution(point)}"
    return _registered(name, origin, factory)


def parameters_text(parameters: Mapping[str, object]) -> str:
    """``"(rho=2.0, mode='sat')"`` for a law's parameters, ``""`` for none."""
    given = ", ".join(f"{k}={v!r}" for k, v in parameters.items())
    return f"({given})" if given else ""


def registered_names() -> list[str]:
    """The names registered in the entry-point group :data:`GROUP`, sorted."""
    return sorted({ep.name for ep in importlib.metadata.entry_points(group=GROUP)})


def check_law_parameters(parameters: Mapping[str, object], laws: Iterable[RegisteredLaw],
                         where: str = "law.parameters") -> None:
    """Refuse a parameter that none of ``laws`` accepts, naming each law and what it accepts.

    A study passes one ``law.parameters`` to all its laws, and each takes the entries
    its signature names (:meth:`RegisteredLaw.select`); an entry no law takes is a typo or a law
    left out of the study.
    """
    laws = list(laws)
    unused = sorted(k for k in parameters if not any(law.accepts(k) for law in laws))
    if unused:
        accepted = "; ".join(f"{law.name!r} accepts {law.accepted_text()}"
                             for law in dict.fromkeys(laws))
        known = sorted({name for law in laws for name in law.parameters})
        guesses = {k: difflib.get_close_matches(k, known, n=1) for k in unused}
        hint = "".join(f"; did you mean {guess[0]!r} for {k!r}?"
                       for k, guess in guesses.items() if guess)
        raise ParameterError(f"{where}: no law of the study accepts {unused} ({accepted})"
                             f"{hint}")


def _registered(name: str, origin: str, factory: Callable) -> RegisteredLaw:
    """A registered law from its callable, its parameters read from its signature."""
    try:
        signature = inspect.signature(factory)
    except (TypeError, ValueError):
        raise LawError(f"law {name!r} ({origin}): its signature cannot be read: expected "
                       f"{CONTRACT}") from None
    listed = list(signature.parameters.values())
    positional = [p for p in listed[:2] if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    if len(positional) < 2 and not any(p.kind == p.VAR_POSITIONAL for p in listed[:2]):
        raise LawError(f"law {name!r} ({origin}) has the signature {signature}: expected "
                       f"{CONTRACT}")
    named = [p for p in listed[2:] if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    rest = [p for p in named if p.name not in CONTEXT]
    return RegisteredLaw(name, origin, factory,
               parameters=tuple(p.name for p in rest),
               required=tuple(p.name for p in rest if p.default is p.empty),
               any_parameters=any(p.kind == p.VAR_KEYWORD for p in listed),
               context=tuple(p.name for p in named if p.name in CONTEXT))


def _distribution(point: importlib.metadata.EntryPoint) -> str:
    dist = getattr(point, "dist", None)
    return f"distribution {dist.name!r}" if dist is not None else "an unnamed distribution"


#: Names of lcp-control 0.1 (DeprecationWarning).
__getattr__ = renamed_attributes(__name__, {
    "Law": "lcp_control.control.registry:RegisteredLaw",
})

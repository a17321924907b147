"""The scenario grid: names of {nominal model} × {law}, and the paper's runs.

Scenarios (names shared by the example, ``summary.json`` and ``lcp-bench``): the grid
{exact, uncertain nominal model} × {Legendre law, u_r = 0, conventional law}.

* ``nominal``      Legendre law, exact nominal model (Ĵ = J, K̂_r = K_r);
* ``uncertain``    Legendre law with Ĵ = 0.5 J and K̂_r = 0.25 K_r;
* ``no-robust``    the same law with u_r = 0, exact nominal model;
* ``conventional`` eq. (9) with the known bound η(t) of eq. (8), exact nominal model;
* ``uncertain-no-robust``, ``uncertain-conventional``: those two with the uncertain model
  (the conventional law's bound then covers the model error, eq. 8's third term).

Uncertainty that is not a scalar gain (not in the default study; :data:`ALL_SCENARIOS`):

* ``kinematic`` (and ``-no-robust``, ``-conventional``): the nominal model's link lengths are
  off by ±``kinematic_error`` (:meth:`~lcp_control.model.robot.Robot.with_link_errors`), which
  rotates Ĵ; the conventional law's bound then inverts the true J;
* ``motor`` (and ``-no-robust``, ``-conventional``): K̂_r off joint by joint, by the factors
  ``k_r_errors``.

Any other law (:mod:`lcp_control.control.registry`: an import path ``"package.module:Attribute"``
or a name registered in the entry-point group ``lcp_control.laws``) makes the scenarios
``"<model>-<law>"``, and ``"<law>"`` alone on the exact model: ``"mylaws:fixed_bound"``,
``"uncertain-mylaws:fixed_bound"``, ``"motor-fixed-bound"``. A prefix that is not a model of
:data:`NOMINAL_MODELS` is part of the law's name (``"fixed-bound"`` is a law on the exact model); a
law whose own name starts with a model and a dash is named ``"exact-<law>"`` on the exact
model. The built-in laws keep exactly the names of :data:`ALL_SCENARIOS`.

The numbers behind each model (``jacobian_scale``, ``link_error``, ...) are fields of the
experiment's ``law.nominal`` (:class:`~lcp_control.experiment.definition.NominalSpec`);
:func:`lcp_control.experiment.stages.build_controller` turns a name into a controller.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

from lcp_control.control.registry import LAWS, RegisteredLaw, registered_names, resolve_law
from lcp_control.core.exceptions import LawNotFoundError, ScenarioNotFoundError

SCENARIOS = ("nominal", "uncertain", "no-robust", "conventional", "uncertain-no-robust",
             "uncertain-conventional")
#: Nominal models ("exact" is the true arm and motors) and laws of the scenario names.
#: (The built-in laws, :data:`~lcp_control.control.registry.LAWS`, are the registry's.)
#: The nominal models a law may be built on (:class:`~lcp_control.experiment.NominalSpec`).
NOMINAL_MODELS = ("exact", "uncertain", "kinematic", "motor")
#: Every scenario: model × law, named "<model>-<law>" with "nominal" for the exact Legendre
#: run, the bare law for the exact model and the bare model for the Legendre law.
ALL_SCENARIOS = SCENARIOS + ("kinematic", "kinematic-no-robust", "kinematic-conventional",
                             "motor", "motor-no-robust", "motor-conventional")
#: The six cells of the grid {exact, uncertain model} × {Legendre, u_r = 0, conventional}: the
#: scenario, its law's label and feedback, and its model.
GRID = (
    ("nominal", "Legendre", "X, q", "exact"),
    ("no-robust", "u_r = 0", "X, q", "exact"),
    ("conventional", "conventional", "X, q, Ẋ, I_a, İ_a", "exact"),
    ("uncertain", "Legendre", "X, q", "uncertain"),
    ("uncertain-no-robust", "u_r = 0", "X, q", "uncertain"),
    ("uncertain-conventional", "conventional", "X, q, Ẋ, I_a, İ_a", "uncertain"),
)
#: The paper's basis-size study.
PAPER_TERMS = (11, 13, 15, 17, 19)


@dataclass(frozen=True)
class Scenario:
    """A law on a nominal model: one cell of the grid, parsed once from its text form.

    Attributes:
        model: The nominal model (:data:`NOMINAL_MODELS`).
        law: The law's name in the registry (:mod:`lcp_control.control.registry`).
    """

    model: str = "exact"
    law: str = "legendre"

    @staticmethod
    @functools.cache
    def parse(text: str) -> Scenario:
        """The scenario of its text form (``"uncertain"``, ``"no-robust"``,
        ``"uncertain-mylaws:pd"``), checked (:func:`check_scenario`)."""
        return Scenario(*scenario_parts(text))

    @property
    def name(self) -> str:
        """The text form (:func:`scenario_name`)."""
        return scenario_name(self.model, self.law)

    def __str__(self) -> str:
        return self.name


def check_scenario(name: str) -> str:
    """``name`` if it names a scenario: one of :data:`ALL_SCENARIOS`, or a model and a law
    that resolves (:func:`~lcp_control.control.registry.resolve_law`), else
    ScenarioNotFoundError listing the built-in scenarios and the registered laws.

    Raises:
        ScenarioNotFoundError: an unknown name, or a built-in law under another name than its
            own (``"exact-legendre"``; it is ``"nominal"``).
        LawError: the law's import path or entry point does not give a law.
    """
    if not isinstance(name, str) or not name:
        raise ScenarioNotFoundError(name, ALL_SCENARIOS)
    law = _parts(name)[1]
    if law in LAWS:
        if name not in ALL_SCENARIOS:
            raise ScenarioNotFoundError(name, ALL_SCENARIOS)
        return name
    try:
        resolve_law(law)
    except LawNotFoundError:
        raise ScenarioNotFoundError(name, [*ALL_SCENARIOS, *registered_names()]) from None
    return name


def scenario_parts(name: str) -> tuple[str, str]:
    """(model, law) of a scenario name: ``"uncertain-conventional"`` → (uncertain,
    conventional), ``"nominal"`` → (exact, legendre), ``"no-robust"`` → (exact, no-robust),
    ``"fixed-bound"`` → (exact, fixed-bound), ``"motor-mylaws:pd"`` → (motor, mylaws:pd).
    The name is checked first (:func:`check_scenario`)."""
    check_scenario(name)
    return _parts(name)


def scenario_law(name: str) -> RegisteredLaw:
    """The :class:`~lcp_control.control.registry.Law` of a scenario (checked)."""
    return resolve_law(scenario_parts(name)[1])


def scenario_name(model: str, law: str) -> str:
    """The scenario of ``law`` on the nominal model ``model``, the inverse of
    :func:`scenario_parts`: (exact, legendre) → ``"nominal"``, (uncertain, legendre) →
    ``"uncertain"``, (exact, ``law``) → ``law``, else ``"<model>-<law>"``."""
    if law == "legendre":
        return "nominal" if model == "exact" else model
    return law if model == "exact" else f"{model}-{law}"


def _parts(name: str) -> tuple[str, str]:
    """(model, law) of a name, from its text alone."""
    if name == "nominal":
        return "exact", "legendre"
    if name in NOMINAL_MODELS and name != "exact":
        return name, "legendre"
    if name in LAWS:
        return "exact", name
    model, dash, law = name.partition("-")
    if dash and law and model in NOMINAL_MODELS:
        return model, law
    return "exact", name


def run_name(scenario: str, basis: str, terms: int) -> str:
    """The name of a run: ``"<scenario>-<basis>-<terms>"`` for the Legendre law (the only one
    with a basis), the bare scenario for the others (``"uncertain-legendre-11"``,
    ``"conventional"``)."""
    if scenario_parts(scenario)[1] == "legendre":
        return f"{scenario}-{basis}-{terms}"
    return scenario


def paper_study() -> list[tuple[str, int]]:
    """(scenario, terms) of the paper's runs: nominal 11–19, then the three comparisons."""
    return [("nominal", m) for m in PAPER_TERMS] + [
        ("uncertain", 11),
        ("no-robust", 11),
        ("conventional", 11),
        ("uncertain-no-robust", 11),
        ("uncertain-conventional", 11),
    ]

"""What a law's continuous state is called in its results, and its unit."""

from __future__ import annotations

from dataclasses import dataclass

from lcp_control.core.exceptions import ParameterError
from lcp_control.core.units import unit_of


@dataclass(frozen=True)
class LawState:
    """What a law's continuous state is called in its results, and its unit.

    The result refuses a name that is already one of its attributes
    (:func:`lcp_control.sim.result.check_state_name`, when the run is built).

    A law declares it (:attr:`~lcp_control.control.Controller.state`); the result records
    the state as ``result.<name>`` (also ``result.law_state``) and reports its largest
    magnitude as :attr:`max_key`, ``max_abs_<component>_<unit>``.

    Attributes:
        name: The result's array of the state, (N, m): ``coefficients`` for the Legendre
            law's P̂; by default ``state``.
        unit: The state's unit as a result-key suffix (:mod:`lcp_control.core.units`): ``V``,
            ``m_per_s``, ``rad_per_s``, ``A_s``, ...; ``1`` (the default) for a unitless state.
        component: What one entry is called in :attr:`max_key` (default: ``name``):
            ``coefficient`` for the Legendre law.
    """

    name: str = "state"
    unit: str = "1"
    component: str | None = None

    def __post_init__(self) -> None:
        for what, value in (("name", self.name), ("component", self.component)):
            if value is not None and not (isinstance(value, str) and value.isidentifier()):
                raise ParameterError(f"LawState {what}={value!r}: expected a Python identifier")
        if not isinstance(self.unit, str) or unit_of(self.max_key) != self.unit:
            raise ParameterError(
                f"LawState unit={self.unit!r}: expected a result-key unit of "
                f"lcp_control.core.units.SUFFIXES (without the underscore; '1' for unitless)")

    @property
    def max_key(self) -> str:
        """The metric key of the state's largest magnitude, ``max_abs_<component>_<unit>``."""
        return f"max_abs_{self.component or self.name}_{self.unit}"

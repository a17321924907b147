"""The outcome of a closed-loop run: sampled arrays that know how to summarise themselves."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from . import metrics
from .exceptions import ParameterError
from .units import unit_of


@dataclass(frozen=True)
class LawState:
    """What a law's continuous state is called in its results, and its unit.

    A law declares it (:attr:`~lcp_control.controllers.Controller.state`); the result records
    the state as ``result.<name>`` (also ``result.law_state``) and reports its largest
    magnitude as :attr:`max_key`, ``max_abs_<component>_<unit>``.

    Attributes:
        name: The result's array of the state, (N, m): ``coefficients`` for the Legendre
            law's P̂; by default ``state``.
        unit: The state's unit as a result-key suffix (:mod:`lcp_control.units`): ``V``,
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
        taken = {f.name for f in dataclasses.fields(SimulationResult)} | set(dir(SimulationResult))
        if self.name in taken:
            raise ParameterError(f"LawState name={self.name!r} is already an attribute of "
                                 f"SimulationResult: choose another")
        if not isinstance(self.unit, str) or unit_of(self.max_key) != self.unit:
            raise ParameterError(
                f"LawState unit={self.unit!r}: expected a result-key unit of "
                f"lcp_control.units.SUFFIXES (without the underscore; '1' for unitless)")

    @property
    def max_key(self) -> str:
        """The metric key of the state's largest magnitude, ``max_abs_<component>_<unit>``."""
        return f"max_abs_{self.component or self.name}_{self.unit}"


@dataclass
class SimulationResult:
    """Samples of one run, at the simulation's step times.

    Arrays (first axis: time sample):
        t [s] (N,); q (N, nq); q_dot (N, nv); current I_a [A] (N, nv);
        voltage_command [V] (N, nv) as the controller asked; voltage [V] (N, nv) as applied
        after saturation; x, xd, xd_dot [m, m/s] (N, 3) tip position, desired position and
        velocity in the world frame (all three axes; ``task_axes`` says which are controlled);
        law_state (N, m) the law's continuous state (empty for controllers without one), also
        under the name the law declares (``law_state_kind``, a :class:`LawState`:
        ``coefficients`` P̂ [V] for the Legendre law); bound [V] (N,) the η̂ or η
        the robust term used (NaN without one); robust_voltage [V] (N,) ‖u_r‖, at most |η|: it
        reaches |η| only outside the boundary layer, |η|‖μ‖ ≫ λe^{−βt}; near_singular (N,) bool.
    Other attributes: ``dt``, ``wall_time`` [s] of the integration loop (a batch's share per
    run), ``feedback`` the signals the controller used, ``controller`` (its parameters),
    ``diverged`` (message or None), ``saturation`` per-joint fraction of samples whose command
    exceeded ±v_max. Every array is recorded in the integration loop (X included); a result
    holds arrays only, no plant or controller.

    ``record_every``: the arrays hold every ``record_every``-th step (from t₀); ``totals``: the
    metrics the engine streamed over every step (``{"metrics": …, "span_s": …}``; None for a
    result built by hand, whose metrics come from its arrays).

    With sensor models or digital control (:mod:`lcp_control.sensing`): ``t_sample`` [s] the
    controller's sample times and ``measured`` the signals it saw there, by feedback name
    (x, q, x_dot, q_dot, i, di; those it declared), measured or estimated; ``sensing`` every
    sensor, estimator and sampling parameter.
    """

    t: np.ndarray
    q: np.ndarray
    q_dot: np.ndarray
    current: np.ndarray
    voltage_command: np.ndarray
    law_state: np.ndarray
    bound: np.ndarray
    robust_voltage: np.ndarray
    near_singular: np.ndarray
    x: np.ndarray
    xd: np.ndarray
    xd_dot: np.ndarray
    dt: float
    v_max: np.ndarray
    feedback: tuple[str, ...]
    controller: dict
    task_axes: np.ndarray
    wall_time: float = 0.0
    diverged: str | None = None
    measured: dict[str, np.ndarray] | None = None
    t_sample: np.ndarray | None = None
    #: The drive's states (N, n_e), in this order: θ [rad] then θ̇ [rad/s] of a flexible drive
    #: (nv columns each), the LuGre bristles' deflections z [rad at the joint, m on a prismatic
    #: joint] (nv columns), then the energy terms [J] (lcp_control.drive.ENERGY_TERMS) when
    #: integrated; (N, 0) without any.
    plant_state: np.ndarray | None = None
    sensing: dict | None = None
    record_every: int = 1
    totals: dict | None = None
    #: What the law calls its state and its unit (the keys of ``law_state``).
    law_state_kind: LawState = field(default_factory=LawState)
    voltage: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        # the voltage the drives delivered: the command clipped to ±v_max
        self.voltage = np.clip(self.voltage_command, -self.v_max, self.v_max)

    def __getattr__(self, name: str):
        # only reached for a missing attribute: the law state under the name its law declared
        kind = self.__dict__.get("law_state_kind")
        if kind is not None and name == kind.name:
            return self.__dict__["law_state"]
        where = f" (this run's law state is {kind.name!r}, also law_state)" if kind else ""
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}{where}")

    # --- summaries ------------------------------------------------------------------------------
    @property
    def error(self) -> np.ndarray:
        """‖X̃(t)‖ = ‖X_d − X‖ over the controlled axes, per recorded sample [m]."""
        axes = self.task_axes
        return metrics.error_norm(self.xd[:, axes], self.x[:, axes])

    @property
    def saturation(self) -> np.ndarray:
        """Fraction of samples, per joint, whose commanded |v| exceeded the limit."""
        return np.asarray(self.metrics()["saturation_fraction"])

    @property
    def simulated_time(self) -> float:
        """The run's span [s], first to last step (recorded or not)."""
        if self.totals is not None:
            return self.totals["span_s"]
        return float(self.t[-1] - self.t[0]) if len(self.t) else 0.0

    def metrics(self) -> dict:
        """C_f, ISE, IAE, RMS, voltages, final error, … (see :mod:`lcp_control.metrics`), from
        every step of the run: streamed by the engine, or from the samples of a result built
        by hand."""
        if self.totals is not None:
            out = dict(self.totals["metrics"])
        else:
            t = self.t
            settled = t[0] + (1.0 - metrics.SETTLED_FRACTION) * (t[-1] - t[0]) if len(t) else 0.0
            running = metrics.RunMetrics(settled, self.v_max,
                                         state_key=self.law_state_kind.max_key)
            running.update(t, self.error, self.voltage_command, near_singular=self.near_singular,
                           law_state=self.law_state, bound=self.bound,
                           robust_voltage=self.robust_voltage)
            out = running.summary()
        out["voltage_hf_rms_V"] = (metrics.voltage_hf_rms(self.t, self.voltage)
                                   if self.record_every == 1 else None)
        return out

    def summary(self) -> dict:
        """Metrics plus run facts: feedback, wall time, speed, divergence."""
        return {
            **self.metrics(),
            "feedback": list(self.feedback),
            "wall_s": self.wall_time,
            "sim_s_per_wall_s": self.simulated_time / self.wall_time if self.wall_time else None,
            "record_every": self.record_every,
            "diverged": self.diverged,
        }

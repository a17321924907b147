"""The outcome of a closed-loop run: sampled arrays that know how to summarise themselves,
save themselves (:meth:`SimulationResult.save`, :func:`load_result`) and become a table
(:meth:`SimulationResult.to_dataframe`)."""

from __future__ import annotations

import dataclasses
import html
import importlib.metadata
import os
import platform
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lcp_control.control.law_state import LawState
from lcp_control.core.exceptions import OptionalDependencyError, ParameterError, ResultFileError
from lcp_control.sim import metrics, result_file

#: The task-space axes, by index.
_AXES = "xyz"
#: Units of the signals a law may have measured (``SimulationResult.measured``), by name.
MEASURED_UNITS = {"x": "m", "q": "rad (m on a prismatic joint)", "x_dot": "m/s",
                  "q_dot": "rad/s (m/s on a prismatic joint)", "i": "A", "di": "A/s"}


@dataclass(repr=False)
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

    With sensor models or digital control (:mod:`lcp_control.sim.sensing`): ``t_sample`` [s] the
    controller's sample times and ``measured`` the signals it saw there, by feedback name
    (x, q, x_dot, q_dot, i, di; those it declared), measured or estimated; ``sensing`` every
    sensor, estimator and sampling parameter.

    What the run was: ``robot`` (its name), ``dof_names`` (one per degree of freedom, the
    columns of q̇, I_a and the voltages), ``prismatic`` (per degree of freedom, True for a
    prismatic joint: its q is in m), ``drive_state_columns`` ((name, unit) of each column of
    ``drive_state``), ``law_sha256`` (the SHA-256 of the source of the module defining the
    controller's class, None without one) and ``provenance``, a mapping the caller fills
    (an experiment's text, a study's key, …) and that :meth:`save` keeps as JSON.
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
    #: joint] (nv columns), then the energy terms [J] (lcp_control.model.drive.ENERGY_TERMS) when
    #: integrated; (N, 0) without any. Columns by name: ``drive_state_columns``.
    drive_state: np.ndarray | None = None
    sensing: dict | None = None
    record_every: int = 1
    totals: dict | None = None
    #: What the law calls its state and its unit (the keys of ``law_state``).
    law_state_kind: LawState = field(default_factory=LawState)
    robot: str = ""
    dof_names: tuple[str, ...] = ()
    prismatic: np.ndarray | None = None
    drive_state_columns: tuple[tuple[str, str], ...] = ()
    law_sha256: str | None = None
    provenance: dict = field(default_factory=dict)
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
        """C_f, ISE, IAE, RMS, voltages, final error, … (see :mod:`lcp_control.sim.metrics`), from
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

    @property
    def step_cost(self) -> float | None:
        """The wall time per RK4 step of this run [s]: :attr:`wall_time` (the run's share of
        its engine batch: the batch's wall time over its runs) over the steps it advanced;
        None without a timing. In a batch of one law's runs (as a study batches them) it is
        that law's cost per run-step, plant and law together."""
        steps = round(self.simulated_time / self.dt) if self.dt else 0
        return self.wall_time / steps if self.wall_time and steps else None

    def summary(self) -> dict:
        """Metrics plus run facts: feedback, wall time, cost per step, speed, divergence."""
        cost = self.step_cost
        return {
            **self.metrics(),
            "feedback": list(self.feedback),
            "wall_s": self.wall_time,
            "step_cost_us": None if cost is None else 1e6 * cost,
            "sim_s_per_wall_s": self.simulated_time / self.wall_time if self.wall_time else None,
            "record_every": self.record_every,
            "diverged": self.diverged,
        }

    # --- what it is, in one line -----------------------------------------------------------
    @property
    def law_name(self) -> str:
        """The controller's name (its ``describe()["controller"]``)."""
        return str(self.controller.get("controller", "?"))

    def _facts(self) -> dict[str, str]:
        """The facts of :meth:`__repr__` and :meth:`_repr_html_`, as text."""
        try:
            cost = f"{self.metrics()['C_f_mm']:.4g} mm"
        except (ValueError, IndexError, KeyError, TypeError):
            cost = "-"
        diverged = self.diverged
        if diverged is not None and len(diverged) > 80:
            diverged = diverged[:77] + "..."
        return {"robot": self.robot or "?", "law": self.law_name,
                "duration": f"{self.simulated_time:g} s", "samples": f"{len(self.t)}",
                "record_every": f"{self.record_every}", "feedback": ",".join(self.feedback),
                "C_f": cost, "diverged": "no" if diverged is None else diverged}

    def __repr__(self) -> str:
        facts = self._facts()
        every = "" if self.record_every == 1 else f" (every {self.record_every} steps)"
        state = "diverged: " + facts["diverged"] if self.diverged else "not diverged"
        return (f"SimulationResult(robot={facts['robot']!r}, law={facts['law']!r}, "
                f"{facts['duration']}, {facts['samples']} samples{every}, {state}, "
                f"C_f={facts['C_f']})")

    def _repr_html_(self) -> str:
        """A small table of the run's facts, for notebooks."""
        rows = "".join(f"<tr><th style='text-align:left'>{html.escape(k)}</th>"
                       f"<td style='text-align:left'>{html.escape(v)}</td></tr>"
                       for k, v in self._facts().items())
        return f"<table><caption>SimulationResult</caption>{rows}</table>"

    # --- as data ----------------------------------------------------------------------------
    def units(self) -> dict[str, str | list[str]]:
        """The unit of every array (one per column where the columns differ): time [s],
        joint signals in rad or m per degree of freedom, currents [A], voltages [V], task
        positions [m] and velocities [m/s], P̂ and the bound [V]."""
        nv = self.q_dot.shape[1]
        prismatic = (np.zeros(nv, dtype=bool) if self.prismatic is None
                     else np.asarray(self.prismatic, dtype=bool))
        position = ["m" if p else "rad" for p in prismatic]
        if self.q.shape[1] != nv:  # joints with nq ≠ nv: Pinocchio's configuration
            position = "rad (m on a prismatic joint; Pinocchio's configuration vector)"
        return {
            "t": "s", "q": position, "q_dot": [u + "/s" for u in
                                               ["m" if p else "rad" for p in prismatic]],
            "current": "A", "voltage_command": "V", "voltage": "V",
            "law_state": self.law_state_kind.unit,
            "bound": "V", "robust_voltage": "V", "near_singular": "1 (true where σ_min(Ĵ) "
            "is below the threshold)", "x": "m", "xd": "m", "xd_dot": "m/s", "v_max": "V",
            "task_axes": "1 (index: 0 = x, 1 = y, 2 = z)", "t_sample": "s",
            "drive_state": [unit for _, unit in self.drive_state_columns] or "1",
            "prismatic": "1 (true for a prismatic joint)",
            **{f"measured/{k}": v for k, v in MEASURED_UNITS.items()},
        }

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write this run to ``path`` as an HDF5 file (:mod:`lcp_control.sim.result_file`),
        losslessly: :func:`load_result` gives it back bit for bit.

        Every array is a dataset with its ``unit`` attribute (:meth:`units`); the root's
        attributes hold ``dt`` [s], ``wall_time`` [s], ``record_every``, ``robot`` and JSON
        documents: ``law`` (name, parameters, ``source_sha256``), ``versions`` (lcp-control,
        numpy, pin, h5py, Python), ``provenance`` and the rest of the run's facts. Read it in
        MATLAB with ``h5read(path, "/x")``, in Julia with ``h5read(path, "x")`` (HDF5.jl; both
        show the arrays transposed, as column-major readers do), in Python with h5py.
        """
        arrays = {name: getattr(self, name) for name in _ARRAYS + _OPTIONAL_ARRAYS}
        arrays["voltage"] = self.voltage  # derived on loading; stored for other readers
        arrays["measured"] = self.measured
        content = result_file.ResultFile(
            arrays=arrays, units=self.units(), descriptions=_DESCRIPTIONS,
            scalars={"dt": float(self.dt), "wall_time": float(self.wall_time),
                     "record_every": int(self.record_every), "robot": self.robot},
            documents={
                "law": {"name": self.law_name, "parameters": self.controller,
                        "source_sha256": self.law_sha256},
                "versions": versions(),
                "provenance": self.provenance,
                "feedback": list(self.feedback), "diverged": self.diverged,
                "sensing": self.sensing, "totals": self.totals,
                "dof_names": list(self.dof_names),
                "drive_state_columns": [list(c) for c in self.drive_state_columns],
                "law_state_kind": dataclasses.asdict(self.law_state_kind),
            })
        return result_file.write(path, content)

    def to_dataframe(self):
        """The time series as a pandas DataFrame, one row per recorded sample, indexed by
        ``t [s]``; each column is ``name[component] [unit]``: ``q[joint] [rad]`` (m for a
        prismatic joint), ``q_dot[joint] [rad/s]``, ``current[joint] [A]``,
        ``voltage_command[joint] [V]``, ``voltage[joint] [V]`` (applied), ``x[x] [m]``,
        ``xd[x] [m]``, ``xd_dot[x] [m/s]`` (all three world axes), ``error [m]`` (‖X̃‖ over the
        controlled axes), the law's state (``coefficients[k] [V]`` for the Legendre law, by
        the name and unit it declares), ``bound [V]``, ``robust_voltage [V]``,
        ``near_singular [1]`` and the drive's states (``drive_state_columns``). The signals
        a law measured lie on their own times (``t_sample``) and are not among them.

        Needs pandas: ``pip install "lcp-control[tables]"``.
        """
        try:
            import pandas as pd
        except ImportError:
            raise OptionalDependencyError(
                'to_dataframe needs pandas: pip install "lcp-control[tables]"') from None
        units = self.units()
        names = list(self.dof_names) or [str(j + 1) for j in range(self.q_dot.shape[1])]
        columns: dict[str, np.ndarray] = {}

        def add(name: str, array: np.ndarray, labels, unit) -> None:
            unit_of = unit if isinstance(unit, list) else [unit] * array.shape[1]
            for k, label in enumerate(labels):
                columns[f"{name}[{label}] [{unit_of[k]}]"] = array[:, k]

        q_names = names if self.q.shape[1] == len(names) else range(self.q.shape[1])
        q_unit = units["q"] if isinstance(units["q"], list) else "rad|m"
        add("q", self.q, q_names, q_unit)
        add("q_dot", self.q_dot, names, units["q_dot"])
        for name in ("current", "voltage_command", "voltage"):
            add(name, getattr(self, name), names, units[name])
        for name in ("x", "xd", "xd_dot"):
            add(name, getattr(self, name), _AXES, units[name])
        columns["error [m]"] = self.error
        kind = self.law_state_kind
        add(kind.name, self.law_state, range(self.law_state.shape[1]), kind.unit)
        columns["bound [V]"] = self.bound
        columns["robust_voltage [V]"] = self.robust_voltage
        columns["near_singular [1]"] = self.near_singular
        if self.drive_state is not None:
            state_names = [n for n, _ in self.drive_state_columns]
            if len(state_names) != self.drive_state.shape[1]:
                state_names = [str(k) for k in range(self.drive_state.shape[1])]
                state_units = ["1"] * len(state_names)
            else:
                state_units = [u for _, u in self.drive_state_columns]
            for k, (name, unit) in enumerate(zip(state_names, state_units, strict=True)):
                columns[f"drive_state[{name}] [{unit}]"] = self.drive_state[:, k]
        return pd.DataFrame(columns, index=pd.Index(self.t, name="t [s]"))


#: The arrays every result has, and those that may be None.
_ARRAYS = ("t", "q", "q_dot", "current", "voltage_command", "law_state", "bound",
           "robust_voltage", "near_singular", "x", "xd", "xd_dot", "v_max", "task_axes")
_OPTIONAL_ARRAYS = ("t_sample", "drive_state", "prismatic")
_DESCRIPTIONS = {
    "t": "time of each recorded step", "q": "joint configuration", "q_dot": "joint velocity",
    "current": "armature current I_a", "voltage_command": "motor voltage the law asked for",
    "voltage": "motor voltage applied: the command clipped to ±v_max",
    "law_state": "the law's state (P̂ of the Legendre law; named by law_state_kind)",
    "bound": "the bound η̂ or η the robust term used (NaN without one)",
    "robust_voltage": "‖u_r‖", "near_singular": "σ_min(Ĵ) below the threshold",
    "x": "tip position X, world frame", "xd": "desired tip position X_d, world frame",
    "xd_dot": "desired tip velocity, world frame", "v_max": "voltage limit per motor",
    "task_axes": "controlled world axes", "t_sample": "the controller's sample times",
    "drive_state": "the drive's states (columns: drive_state_columns)",
    "prismatic": "per degree of freedom, a prismatic joint",
}


def check_state_name(kind: LawState) -> None:
    """Refuse a law state whose name is already an attribute of :class:`SimulationResult`."""
    taken = {f.name for f in dataclasses.fields(SimulationResult)} | set(dir(SimulationResult))
    if kind.name in taken:
        raise ParameterError(f"LawState name={kind.name!r} is already an attribute of "
                             f"SimulationResult: choose another")


def versions() -> dict[str, str | None]:
    """The versions a result file records: lcp-control, numpy, pin, h5py, Python."""
    def version(name: str) -> str | None:
        try:
            return importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            return None

    return {"lcp_control": version("lcp-control"), "numpy": np.__version__,
            "pin": version("pin"), "h5py": version("h5py"),
            "python": platform.python_version()}


def load_result(path: str | os.PathLike[str]) -> SimulationResult:
    """The run saved at ``path`` by :meth:`SimulationResult.save`, equal to it bit for bit:
    every array in its dtype and shape, None where it was None.

    Raises:
        ResultFileError: (one line naming the file) the file is missing, not HDF5, truncated,
            HDF5 of something else, of a newer format version, or lacks a part of a result.
    """
    content = result_file.read(path)
    arrays, docs, scalars = content.arrays, content.documents, content.scalars
    try:
        law = docs["law"]
        given = {name: arrays[name] for name in _ARRAYS + _OPTIONAL_ARRAYS}
        given.update(
            dt=scalars["dt"], wall_time=scalars["wall_time"],
            record_every=scalars["record_every"], robot=scalars["robot"],
            feedback=tuple(docs["feedback"]), controller=law["parameters"],
            law_sha256=law["source_sha256"], diverged=docs["diverged"],
            measured=arrays["measured"], sensing=docs["sensing"], totals=docs["totals"],
            dof_names=tuple(docs["dof_names"]),
            drive_state_columns=tuple(tuple(c) for c in docs["drive_state_columns"]),
            provenance=docs["provenance"],
            law_state_kind=LawState(**docs["law_state_kind"]))
    except KeyError as missing:
        raise ResultFileError(f"{path}: not a whole result: {missing} is missing") from None
    return SimulationResult(**given)

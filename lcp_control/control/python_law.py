"""Laws written in Python: arrays over the runs of a batch, one call per evaluation.

A :class:`PythonLaw` is called by the engine once per RK4 stage (or once per sample under
digital control) for all the runs of a batch that share it, with arrays over those runs (row b
is run b): the time t [s] (on the grid X_d is sampled on, t₀ + tick·dt/2:
:func:`~lcp_control.core.time_grid.tick_times`, where the compiled laws tabulate their functions
of time too), X_d and Ẋ_d, the declared feedback, the declared provided inputs
(Ĵ, X̃, μ, Ĵ⁻¹(Ẋ_d + K_p X̃), computed in the engine on the law's nominal model through the same
code as the compiled laws) and the law's state. It returns the voltages, the state rate and
its diagnostics as values (:class:`BatchOutput`, or the voltages alone)::

    class NoRobust(PythonLaw):                    # eq. (9) with u_r = 0
        feedback = ("x", "q")
        provided = ("rate_command",)
        label = "u_r = 0 (NumPy)"

        def batch_voltage(self, t, inputs, state):
            return self.nominal.k_r * inputs.rate_command        # (B, nv) [V]

The runs advance in lock-step (``lcp_control/csrc/core/batch.cpp``): every run steps to its next
evaluation, the law evaluates them all, and so on; a batch of B runs costs one Python call per
stage instead of B. :class:`OneRunLaw` is the same for one run at a time (1-D arrays), for laws
that are easier to write that way.

The arrays a law receives are the engine's buffers: valid during the call, overwritten at the
next (copy what must be kept). Outputs are checked: a wrong shape raises
:class:`~lcp_control.core.exceptions.LawOutputError` naming the law, the output and both shapes; a
non-finite voltage stops that run as diverged (its samples until then are kept) and names the
law.
"""

from __future__ import annotations

import json
import weakref
from abc import abstractmethod
from dataclasses import dataclass

import numpy as np

from lcp_control import _engine
from lcp_control.control.law import (
    LAW_PYTHON,
    Inputs,
    Law,
    LawOutput,
    feedback_mask,
    provided_mask,
)
from lcp_control.control.nominal import NominalModel
from lcp_control.control.task_space import TaskSpaceLaw
from lcp_control.core.deprecation import warn_moved
from lcp_control.core.exceptions import LawOutputError, ParameterError

_NAN = float("nan")


@dataclass(frozen=True)
class BatchOutput:
    """What a :class:`PythonLaw` returns for the B runs of one evaluation.

    Attributes:
        voltage: Commanded motor voltages v [V], (B, nv), before the drive's saturation.
        state_rate: Time derivative of the law's state, (B, state_size); None: zero.
        bound: The bound η [V] the robust term used, (B,) or one for all; NaN without one.
        robust_voltage: ‖u_r‖ [V], (B,) or one for all; NaN without a robust term.
    """

    voltage: np.ndarray
    state_rate: np.ndarray | None = None
    bound: np.ndarray | float = _NAN
    robust_voltage: np.ndarray | float = _NAN


class BatchInputs(Inputs):
    """The inputs of one evaluation over B runs (row b: run b), SI units, world frame.

    Attributes:
        t: Time [s] (the same for every run of the batch), t₀ + tick·dt/2 at the stage's tick
            (:func:`~lcp_control.core.time_grid.tick_times`).
        xd, xd_dot: X_d [m] and Ẋ_d [m/s], (B, task_dim).
        x, q, x_dot, q_dot, i, di: The declared feedback (table in
            :mod:`lcp_control.control.law`), (B, size).
        jacobian, error, mu, rate_command: The declared provided inputs: Ĵ (B, task_dim, nv),
            X̃ (B, task_dim), μ (B, nv), Ĵ⁻¹(Ẋ_d + K_p X̃) (B, nv).
        near_singular: (B,) whether Ĵ was near-singular (with provided inputs).
        parameters: For a law with ``per_run`` parameters, each one's value per row, (B, ...).
    """

    __slots__ = ("near_singular", "parameters")


class PythonLaw(Law):
    """Base class of voltage laws written in Python, evaluated for many runs at once.

    Subclasses set ``feedback``, ``provided`` and ``label``, override ``state_size`` and
    :meth:`initial_state` if they carry a state, and implement :meth:`batch_voltage`. Parameters
    go to ``__init__`` after the nominal model and K_p, so that a law can be named to the
    studies (``lcp-bench --law module:Class``) and built as ``Class(nominal, kp, **params)``.

    The runs of one law object form one batch. A law whose parameters vary between runs (a
    sweep builds one law per value) names them in ``per_run``: laws of one class whose
    :meth:`describe` agrees but for those parameters then share a batch, :meth:`batch_voltage` is
    called on one of them, and each row's values are in ``inputs.parameters[name]`` (B, ...),
    which the law must read instead of ``self``. Its :meth:`describe` must therefore give every
    other parameter its voltages depend on.

    Args:
        nominal: The law's model of the robot (K̂_r, Ĵ); needed for provided inputs.
        kp: K_p [1/s] of the provided X̃-based inputs (scalar, diagonal or matrix).
    """

    feedback: tuple[str, ...] = ("x", "q")
    label = "python law"
    #: Whether the runs sharing this law are evaluated together (arrays of B runs).
    batched = True
    #: Attributes that may differ between the runs of one batch (see above).
    per_run: tuple[str, ...] = ()

    def __init__(self, nominal: NominalModel | None = None, kp=20.0) -> None:
        if nominal is not None and not isinstance(nominal, NominalModel):
            raise ParameterError(f"{type(self).__name__}: nominal must be a NominalModel, "
                                 f"got {type(nominal).__name__}")
        if self.provided and nominal is None:
            raise ParameterError(f"{type(self).__name__} declares provided inputs "
                                 f"{self.provided}: they are computed on its nominal model; "
                                 f"pass nominal=")
        self.nominal = nominal
        self._terms = None if nominal is None else TaskSpaceLaw(nominal, kp)
        self.kp = None if self._terms is None else self._terms.kp
        self._callbacks: dict[tuple[int, int, int], object] = {}
        self._nv = 0
        self._group: _Group | None = None

    def __init_subclass__(cls, **kwargs) -> None:
        # a law written before 0.2 implements voltages(t, inputs, state): it is batch_voltage
        if "voltages" in cls.__dict__ and "batch_voltage" not in cls.__dict__:
            # frames: warn_moved, here, ABCMeta.__new__, the class statement
            warn_moved(f"{cls.__name__}.voltages", f"{cls.__name__}.batch_voltage", stacklevel=4)
            cls.batch_voltage = cls.__dict__["voltages"]
        super().__init_subclass__(**kwargs)

    def __getstate__(self) -> dict:
        # the engine's callbacks are closures, made again where the law runs (processes, Dask)
        return {**self.__dict__, "_callbacks": {}, "_group": None}

    @abstractmethod
    def batch_voltage(self, t: float, inputs: BatchInputs, state: np.ndarray
                 ) -> BatchOutput | np.ndarray:
        """Voltages [V] for the B runs of ``inputs``: a :class:`BatchOutput`, or the (B, nv)
        voltages alone. ``state`` is the laws' states, (B, state_size)."""

    # --- the engine's side --------------------------------------------------------------------
    def compiled(self, plant) -> _engine.CompiledLaw:
        robot = plant.robot
        if self.nominal is not None and (plant.nv, plant.nq) != (self.nominal.robot.nv,
                                                                 self.nominal.robot.nq):
            raise ParameterError(
                f"{self.label}: the nominal model has nq = {self.nominal.robot.nq}, nv = "
                f"{self.nominal.robot.nv}, the plant nq = {plant.nq}, nv = {plant.nv}")
        spec = self._terms._spec(plant) if self.provided else {
            "nq": plant.nq, "nv": plant.nv, "rows": [int(a) for a in robot.task_axes]}
        key = (plant.nq, plant.nv, robot.task_dim)
        self._nv = plant.nv
        tag = -1
        if self.per_run and self.batched:  # one callback for the laws that share a batch
            group = _Group.of(self, key)
            callback, tag = group.callback, group.tag(self)
        else:  # one per law and sizes: the engine groups runs by it
            if key not in self._callbacks:
                self._callbacks[key] = self._factory(plant.nv, robot.task_dim)
            callback = self._callbacks[key]
        return _engine.CompiledLaw({
            **spec, "kind": LAW_PYTHON, "feedback": feedback_mask(self.feedback),
            "state_size": self.state_size, "provided": provided_mask(self.provided),
            "callback": callback, "batched": bool(self.batched), "tag": tag,
        })

    def _factory(self, nv: int, task_dim: int, group: _Group | None = None):
        """The engine's callback (``lcp_control/csrc/python/python_law.hpp``): the named
        input arrays (the engine's buffers) → caller(t, n), which returns the named outputs
        ``voltage`` (n, nv) [V], ``state_rate`` (n, state_size), ``bound`` (n,) [V] and
        ``robust_voltage`` (n,) [V] as float64 arrays, checked. With a ``group``, each row's
        per-run parameters come from its law, by the row's tag."""
        declared = tuple(self.feedback) + tuple(self.provided)
        m = self.state_size
        evaluate, outputs = self._evaluate, self._outputs

        def factory(arrays: dict[str, np.ndarray]):
            views: dict[int, tuple] = {}
            parameters: dict[bytes, dict[str, np.ndarray]] = {}

            def caller(t: float, n: int):
                view = views.get(n)
                if view is None:  # the inputs' views, and the outputs of a law without any
                    inputs, state = self._views(arrays, n, declared)
                    shape = (n, nv) if isinstance(inputs, BatchInputs) else (nv,)
                    view = views[n] = (inputs, state, shape, np.zeros((n, m)),
                                       np.full(n, _NAN))
                inputs, state, shape, rate, nan = view
                inputs.t = t
                if group is not None:
                    tags = arrays["tag"][:n]
                    key = tags.tobytes()
                    if key not in parameters:
                        parameters[key] = group.parameters(tags)
                    inputs.parameters = parameters[key]
                out = evaluate(t, inputs, state)
                # the common case first: the voltages alone, as float64 of the right shape
                if (not m and type(out) is np.ndarray and out.shape == shape
                        and out.dtype == np.float64):
                    return {"voltage": out, "state_rate": rate, "bound": nan,
                            "robust_voltage": nan}
                return outputs(out, n, nv, m, t)

            return caller

        return factory

    def _views(self, arrays: dict[str, np.ndarray], n: int, declared: tuple[str, ...]):
        inputs = BatchInputs(declared)
        for name, array in arrays.items():
            if name not in ("state", "tag"):
                setattr(inputs, name, array[:n])
        return inputs, arrays["state"][:n]

    def _evaluate(self, t: float, inputs, state):
        return self.batch_voltage(t, inputs, state)

    def _outputs(self, out, n: int, nv: int, m: int, t: float) -> dict[str, np.ndarray]:
        """The engine's named outputs (voltage, state_rate, bound, robust_voltage) from a
        law's output, checked."""
        if not isinstance(out, BatchOutput):
            out = BatchOutput(out)
        rate = (np.zeros((n, m)) if out.state_rate is None
                else self._array(out.state_rate, "state_rate", (n, m), t))
        return {"voltage": self._array(out.voltage, "voltage", (n, nv), t),
                "state_rate": rate, "bound": self._per_run(out.bound, "bound", n, t),
                "robust_voltage": self._per_run(out.robust_voltage, "robust_voltage", n, t)}

    def _array(self, value, name: str, shape: tuple[int, ...], t: float) -> np.ndarray:
        try:
            array = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise LawOutputError(f"{self.label}: {name} at t = {t:.6g} s is not an array of "
                                 f"numbers ({type(value).__name__})") from None
        if array.shape != shape:
            raise LawOutputError(f"{self.label}: {name} at t = {t:.6g} s has shape "
                                 f"{array.shape}, expected {shape}")
        return np.ascontiguousarray(array)

    def _per_run(self, value, name: str, n: int, t: float) -> np.ndarray:
        array = np.asarray(value, dtype=float)
        if array.ndim == 0:
            return np.full(n, float(array))
        return self._array(array, name, (n,), t)

    def describe(self) -> dict:
        out = {**super().describe(), "provided": list(self.provided)}
        if self.nominal is not None:
            out.update(kp=self.kp.tolist(), **self.nominal.describe())
        return out


class _Group:
    """The laws of one class that share a batch (:attr:`PythonLaw.per_run`): one engine
    callback made by the first of them, a tag per law, and each row's per-run parameters."""

    #: (class, sizes, the description the laws share) → its group, while a law holds it
    _live: weakref.WeakValueDictionary = weakref.WeakValueDictionary()

    def __init__(self, first: PythonLaw, sizes: tuple[int, int, int]) -> None:
        self.names = tuple(first.per_run)
        self.members: list[weakref.ref] = []
        self.callback = first._factory(sizes[1], sizes[2], self)

    @classmethod
    def of(cls, law: PythonLaw, sizes: tuple[int, int, int]) -> _Group:
        shared = {k: v for k, v in law.describe().items() if k not in law.per_run}
        key = (type(law), sizes, json.dumps(shared, sort_keys=True, default=repr))
        group = cls._live.get(key)
        if group is None:
            group = cls._live[key] = cls(law, sizes)
        law._group = group  # the law keeps its group alive
        return group

    def tag(self, law: PythonLaw) -> int:
        """The law's row in :meth:`parameters` (added on first use)."""
        for k, member in enumerate(self.members):
            if member() is law:
                return k
        self.members.append(weakref.ref(law))
        return len(self.members) - 1

    def parameters(self, tags: np.ndarray) -> dict[str, np.ndarray]:
        """Each per-run parameter's value for the rows of ``tags``, (B, ...)."""
        laws = [self.members[int(k)]() for k in tags]
        return {name: np.array([getattr(law, name) for law in laws]) for name in self.names}


class OneRunLaw(PythonLaw):
    """A :class:`PythonLaw` written for one run: :meth:`voltage` gets an
    :class:`~lcp_control.control.controller.Inputs` of 1-D arrays and the run's state
    (state_size,), and returns a :class:`~lcp_control.control.controller.LawOutput` or the
    (nv,) voltages. The engine calls it once per run and stage."""

    batched = False

    @abstractmethod
    def voltage(self, inputs: Inputs, state: np.ndarray) -> LawOutput | np.ndarray:
        """Voltages [V] (nv) of one run at ``inputs.t``."""

    def batch_voltage(self, t: float, inputs: BatchInputs, state: np.ndarray) -> BatchOutput:
        """Each run of ``inputs`` in turn through :meth:`voltage`."""
        n = state.shape[0]
        outs = []
        for b in range(n):
            one = Inputs(inputs._declared)
            one.t = t
            for name in (*inputs._declared, "xd", "xd_dot"):
                setattr(one, name, getattr(inputs, name)[b])
            outs.append(self._one(self.voltage(one, state[b])))
        return BatchOutput(np.array([o.voltage for o in outs]),
                           None if not self.state_size else np.array([o.state_rate for o in outs]),
                           np.array([o.bound for o in outs]),
                           np.array([o.robust_voltage for o in outs]))

    def _one(self, out) -> LawOutput:
        if isinstance(out, LawOutput):
            if out.state_rate is None and self.state_size:
                return LawOutput(out.voltage, np.zeros(self.state_size), out.bound,
                                 out.robust_voltage)
            return out
        return LawOutput(out, np.zeros(self.state_size) if self.state_size else None)

    def _views(self, arrays: dict[str, np.ndarray], n: int, declared: tuple[str, ...]):
        if n != 1:
            return super()._views(arrays, n, declared)
        inputs = Inputs(declared)
        for name, array in arrays.items():
            if name not in ("state", "near_singular"):
                setattr(inputs, name, array[0])
        return inputs, arrays["state"][0]

    def _evaluate(self, t: float, inputs, state):
        if isinstance(inputs, BatchInputs):
            return self.batch_voltage(t, inputs, state)
        out = self.voltage(inputs, state)
        if isinstance(out, LawOutput):
            rate = out.state_rate
            return BatchOutput(self._one_row(out.voltage, "voltage", t),
                               None if rate is None else self._one_row(rate, "state_rate", t),
                               out.bound, out.robust_voltage)
        if type(out) is np.ndarray and out.dtype == np.float64 and out.shape == (self._nv,):
            return out if not self.state_size else out.reshape(1, -1)  # the caller's fast path
        return self._one_row(out, "voltage", t)

    def _one_row(self, value, name: str, t: float) -> np.ndarray:
        """One run's output as the engine's row (1, size), its shape checked as one run's."""
        size = self.state_size if name == "state_rate" else self._nv
        return self._array(value, name, (size,), t).reshape(1, -1)

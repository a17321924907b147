"""The voltage-based task-space law of eq. (9), and the robust term shared by its variants.

    v = K̂_b r̂⁻¹ Ĵ⁻¹(q) (Ẋ_d + K_p X̃) + u_r,      X̃ = X_d − X                  (eq. 9)

With u_r = 0 this is :class:`TaskSpaceLaw`. The robust variants add

    u_r = ŷ η / (‖ŷ‖ + λ e^{−βt}),   ŷ = η μᵀ,   μ = X̃ᵀ Ĵ K̂_r⁻¹                 (eq. 15)

with η the known bound of eq. (8) (:mod:`.conventional`) or its Legendre estimate η̂ = P̂ᵀξ
of eq. (11) (:mod:`.legendre`). Since ŷ = η μᵀ, u_r = η² μᵀ / (|η| ‖μ‖ + λ e^{−βt}): a vector
along μᵀ of amplitude |η| once |η| ‖μ‖ ≫ λ e^{−βt}, smoothed inside that boundary layer.

The laws are compiled (``lcp_control/csrc/``): Ĵ, X̃, Ĵ⁻¹(Ẋ_d + K_p X̃) and μ are computed
once per evaluation in one place for all three, and the engine shares the plant's tip
kinematics of the stage with them when the nominal kinematics are the plant's. The classes
here hold the parameters, validate them and build the compiled law; :meth:`voltage` evaluates
the same compiled code for one set of inputs.
"""

from __future__ import annotations

import numpy as np

from lcp_control import _engine
from lcp_control.control.law import (
    FEEDBACK_SIGNALS,
    LAW_NO_ROBUST,
    Inputs,
    Law,
    LawOutput,
    feedback_mask,
)
from lcp_control.control.nominal import NominalModel
from lcp_control.core.deprecation import renamed_attributes
from lcp_control.core.exceptions import ParameterError
from lcp_control.model.model_spec import same_kinematics
from lcp_control.model.plant import ElectricPlant
from lcp_control.model.validation import check_number


def gain_matrix(value, size: int, name: str = "K_p") -> np.ndarray:
    """A symmetric positive-definite gain from a scalar, a diagonal or a full matrix."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.eye(size) * float(arr)
    elif arr.ndim == 1:
        if arr.size != size:
            raise ParameterError(
                f"{name} has {arr.size} entries: expected {size} (one per task axis)"
            )
        arr = np.diag(arr)
    if arr.shape != (size, size):
        raise ParameterError(f"{name} has shape {arr.shape}: expected ({size}, {size})")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} has non-finite entries: {arr.tolist()}")
    if not np.allclose(arr, arr.T, rtol=1e-12, atol=1e-12):
        raise ParameterError(f"{name} is not symmetric: {arr.tolist()}")
    smallest = float(np.linalg.eigvalsh(arr).min())
    if smallest <= 0.0:
        raise ParameterError(
            f"{name} is not positive definite (smallest eigenvalue {smallest:.3g}): {arr.tolist()}"
        )
    return arr


class TaskSpaceLaw(Law):
    """Eq. (9) with u_r = 0: the nominal voltage-based task-space law.

    Args:
        nominal: The controller's model (K̂_b r̂⁻¹, Ĵ).
        kp: Task-space gain K_p [1/s], scalar, diagonal or symmetric positive-definite matrix.
        posture_gain: For a redundant arm (nv > task_dim), gain k₀ [1/s] of the null-space term
            (I − Ĵ⁺Ĵ) k₀ (q_rest − q) added to the joint-rate command; 0 disables it.
        posture: q_rest (size nq); defaults to the middle of the joint limits
            (:meth:`~lcp_control.model.robot.Robot.middle`).
    """

    feedback = ("x", "q")
    label = "task-space (u_r = 0)"
    _kind = LAW_NO_ROBUST

    def __init__(
        self,
        nominal: NominalModel,
        kp=20.0,
        *,
        posture_gain: float = 0.0,
        posture: np.ndarray | None = None,
    ) -> None:
        self.nominal = nominal
        self.task_dim = nominal.robot.task_dim
        self.kp = gain_matrix(kp, self.task_dim)
        self.posture_gain = check_number("posture_gain", posture_gain, strict=False)
        model = nominal.robot.model
        if posture is None:
            posture = nominal.robot.middle()
        posture = np.asarray(posture, dtype=float)
        if posture.shape != (model.nq,):
            raise ParameterError(f"posture has shape {posture.shape}: expected ({model.nq},)")
        self.posture = posture
        self._times: np.ndarray | None = None
        # the compiled laws voltage() evaluates, on the prepared grid (key None) and at one time
        # off it (key "off-grid"), each with a copy of the spec it was built from
        self._standalone: dict[str | None, tuple[dict, _engine.CompiledLaw]] = {}

    # --- the compiled law ---------------------------------------------------------------------
    def _law_fields(self, at: float | None) -> dict:
        """Parameters of the compiled law beyond eq. (9) (robust term, adaptation, eq. 8);
        ``at``: a single evaluation time instead of the prepared grid."""
        return {}

    def _spec(self, plant: ElectricPlant | None, at: float | None = None) -> dict:
        nominal, robot = self.nominal, self.nominal.robot
        # the engine hands the law the plant's tip Jacobian of the stage when the kinematics
        # agree (masses may differ): the tip kinematics are then computed once per stage
        shares = plant is not None and same_kinematics(plant.spec, nominal.spec)
        return {
            "kind": self._kind, "feedback": feedback_mask(self.feedback), "nq": robot.nq,
            "nv": robot.nv, "state_size": self.state_size,
            "rows": [int(a) for a in robot.task_axes],
            "nominal": nominal.spec, "shares_plant_kinematics": shares,
            "jacobian_scale": nominal.jacobian_scale, "damping": nominal.damping,
            "singular_threshold": nominal.singular_threshold, "kp": self.kp,
            "k_r_hat": nominal.k_r, "posture_gain": self.posture_gain, "posture": self.posture,
            **self._law_fields(at),
        }

    def prepare(self, times: np.ndarray) -> None:
        self._times = np.asarray(times, dtype=float)
        self._standalone.clear()

    def compiled(self, plant: ElectricPlant) -> _engine.CompiledLaw:
        if plant.nv != self.nominal.robot.nv or plant.nq != self.nominal.robot.nq:
            raise ParameterError(
                f"{self.label}: the nominal model has nq = {self.nominal.robot.nq}, nv = "
                f"{self.nominal.robot.nv}, the plant nq = {plant.nq}, nv = {plant.nv}"
            )
        return _engine.CompiledLaw(self._spec(plant))

    def _standalone_law(self, at: float | None) -> _engine.CompiledLaw:
        """The compiled law :meth:`voltage` evaluates: on the grid of :meth:`prepare` (``at``
        None) or at the single time ``at`` [s].

        Built once and reused for as long as the spec it would be built from stays the same
        (:func:`_same_spec`: parameters by value, so a gain changed in place counts too); a
        changed parameter (K_p, λ, β, γ, the nominal model or its fields, the true motors, ...),
        a new grid or, for a law whose spec tabulates a function of time (ξ(t) of the Legendre
        law), another ``at`` builds it anew. A law keeps no state between evaluations, so a
        reused law gives the voltages a new one would.
        """
        spec = self._spec(None, at=at)
        key = None if at is None else "off-grid"
        cached = self._standalone.get(key)
        if cached is None or not _same_spec(cached[0], spec):
            cached = self._standalone[key] = (_snapshot(spec), _engine.CompiledLaw(spec))
        return cached[1]

    def voltage(self, inputs: Inputs, state: np.ndarray) -> LawOutput:
        """The compiled law at one evaluation of one run, at ``inputs.t`` [s] (the engine
        calls the same code at every stage), with its state rate in the output.

        At a time of the grid given to :meth:`prepare` the law's tabulated functions of time
        are read there; at any other time they are evaluated at ``inputs.t`` alone. The
        compiled law is built once per parameters and grid (:meth:`_standalone_law`), not per
        call.
        """
        t = float(inputs.t)
        tick = -1
        if self._times is not None and self._times.size:
            k = int(np.searchsorted(self._times, t))
            if k < self._times.size and self._times[k] == t:
                tick = k
        if tick < 0:
            law, tick = self._standalone_law(t), 0
        else:
            law = self._standalone_law(None)
        # the signals this law declares; the compiled law sees NaN for the others
        signals = [np.asarray(getattr(inputs, name), dtype=float) if name in self.feedback
                   else None for name in FEEDBACK_SIGNALS]
        volts, rate, bound, robust, near = law.evaluate(
            tick, t, inputs.xd, inputs.xd_dot, *signals, np.asarray(state, dtype=float),
        )
        return LawOutput(np.asarray(volts), np.asarray(rate), bound, robust, near)

    def describe(self) -> dict:
        return {
            **super().describe(),
            "kp": self.kp.tolist(),
            "posture_gain": self.posture_gain,
            **self.nominal.describe(),
        }


#: Law spec entries that come from caches of their own, the same object for as long as they
#: hold: the nominal kinematics (NominalModel.spec), the true body of eq. (8) and the tabulated
#: ξ(t). They are compared by identity, every other entry by value.
_CACHED_ENTRIES = ("nominal", "true_body", "xi")


def _snapshot(spec: dict) -> dict:
    """A copy of a law spec that later changes to the controller's arrays cannot reach (the
    cached entries are kept as they are)."""
    return {key: value if key in _CACHED_ENTRIES or not isinstance(value, np.ndarray)
            else value.copy() for key, value in spec.items()}


def _same_spec(snapshot: dict, spec: dict) -> bool:
    """Whether ``spec`` is the spec ``snapshot`` was taken of: the same entries, the cached
    ones the same objects, arrays of the same shape and values, other values equal."""
    if snapshot.keys() != spec.keys():
        return False
    for key, then in snapshot.items():
        now = spec[key]
        if key in _CACHED_ENTRIES:
            same = now is then
        elif isinstance(then, np.ndarray) or isinstance(now, np.ndarray):
            same = (isinstance(then, np.ndarray) and isinstance(now, np.ndarray)
                    and then.shape == now.shape and np.array_equal(then, now))
        else:
            same = type(then) is type(now) and then == now
        if not same:
            return False
    return True


def robust_parameters(lam: float, beta: float) -> tuple[float, float]:
    """λ > 0 (boundary-layer width, units of η‖μ‖) and β ≥ 0 [1/s] of u_r (eq. 15), checked."""
    return check_number("lambda", lam), check_number("beta", beta, strict=False)


#: Names of lcp-control 0.1 (DeprecationWarning).
__getattr__ = renamed_attributes(__name__, {
    "TaskSpaceController": "lcp_control.control.task_space:TaskSpaceLaw",
})

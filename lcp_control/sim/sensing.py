"""What a controller receives, and when: measurement chains, rate estimators, digital control.

By default a controller sees the plant's exact signals at every RK4 stage (the continuous-time
law of the paper). :class:`Sensing` replaces that with a measurement chain per measured signal

    y_m(t_k) = Q( clip( s(t_k) + b + n_k ) ),     ṡ = ω_c (y − s)                 (sensor)

* ``x`` task position X [m] (the controlled axes), ``q`` joint positions [rad, or m for a
  prismatic joint], ``i`` motor currents I_a [A];
* s is the sensor's first-order response to the true signal y (cut-off ``bandwidth`` [Hz];
  without one, s = y), integrated by RK4 with the plant, starting at rest on y(0);
* b a constant bias; n_k white Gaussian noise of standard deviation ``noise`` per component,
  one draw per controller sample (per RK4 step, held over its stages, for the continuous-time
  law); clip to ±``range`` (an ADC's full scale); Q rounds to a multiple of ``resolution``
  (2π/counts for an encoder on a revolute joint, 1/counts per metre on a prismatic one,
  2·range/2^bits for an ADC).

Ẋ, q̇ and İ_a, for controllers that declare them, come from an estimator on the *measured* X, q
and I_a (``estimator``):

* ``"dirty"``: the dirty derivative s/(τs + 1). Continuous-time law: integrated as a state
  (ż = (u − z)/τ, output (u − z)/τ). Digital control: its Tustin discretisation at T_s,
  d_k = (2τ − T_s)/(2τ + T_s) d_{k−1} + 2/(2τ + T_s) (u_k − u_{k−1}).
* ``"difference"``: (u_k − u_{k−1}) / T_s, the finite difference at the controller's rate
  (digital control only).
* ``"ideal"``: the plant's own Ẋ = J q̇, q̇ and İ_a (for İ_a, that of the previous RK4 stage, or
  under the voltage held up to the sample). Only this option reads the plant's internals; it is
  the paper reproduction's behaviour.

Both estimators start at 0 (the first sample has no predecessor).

:class:`Sampling` makes the controller digital: it samples every T_s = 1/``rate`` (a whole
number of RK4 steps), evaluates the law once, and holds the voltage (zero-order hold),
``delay`` samples late (0 V until the first voltage arrives). The controller's state (P̂)
advances at the samples, P̂ ← P̂ + T_s dP̂/dt, for every law alike.

Noise realisations depend only on ``seed``, the signal and the sample index (stream
``(seed, k)`` for signal k of :data:`MEASURED`), never on the controller: with one seed, every
controller of a study sees the same noise (common random numbers).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Literal

import numpy as np

from lcp_control import _engine
from lcp_control.core.exceptions import ParameterError
from lcp_control.core.typed import refuse_unknown_keywords
from lcp_control.model.validation import check_number, check_whole

#: Measured signals, in the engine's order, with their units.
MEASURED = {"x": "m", "q": "rad (m for a prismatic joint)", "i": "A"}
#: The derived signal each measured one gives through the estimator.
DERIVED = {"x": "x_dot", "q": "q_dot", "i": "di"}
#: Estimators of Ẋ, q̇ and İ_a, and their codes in the engine.
ESTIMATORS: dict[str, int] = dict(_engine.ESTIMATORS)
NEEDS_RATE = ("estimator='difference' is a finite difference at the controller's rate: it "
              "needs digital control (a sample rate, e.g. sampling.rate = 1000)")
#: Every feedback signal the engine can record, in its order.
RECORDED = ("x", "q", "x_dot", "q_dot", "i", "di")


@refuse_unknown_keywords
@dataclass(frozen=True)
class SensorModel:
    """The measurement chain of one signal (units: the signal's own, see :data:`MEASURED`).

    Attributes:
        noise: σ of the additive white Gaussian noise, per component (≥ 0) [signal unit].
        bias: Constant offset added to every component [signal unit].
        resolution: Quantisation step (0: none) [signal unit]. See :meth:`encoder` and
            :meth:`adc`.
        range: Full scale: the reading is clipped to ±range (∞: none) [signal unit].
        bandwidth: First-order cut-off frequency of the sensor [Hz] (∞: none).
        counts: Encoder counts per revolution (per metre for a prismatic joint) [counts per
            revolution]; for ``q`` only, sets the resolution joint by joint (None:
            ``resolution`` applies).
        bits: An ADC's bits over ±``range`` [bits]: sets the resolution 2·range/2^bits (None:
            ``resolution`` applies). See :meth:`adc`.
    """

    noise: float = 0.0
    bias: float = 0.0
    resolution: float = 0.0
    range: float = math.inf
    bandwidth: float = math.inf
    counts: int | None = None
    bits: int | None = None

    def __post_init__(self) -> None:
        check_number("SensorModel.noise", self.noise, strict=False)
        check_number("SensorModel.bias", self.bias, low=None)
        check_number("SensorModel.resolution", self.resolution, strict=False)
        check_number("SensorModel.range", self.range, allow_inf=True)
        check_number("SensorModel.bandwidth", self.bandwidth, allow_inf=True)
        if self.counts is not None:
            check_whole("SensorModel encoder counts", self.counts, low=1)
        if self.bits is not None:
            check_whole("SensorModel ADC bits", self.bits, low=1)
            if math.isinf(self.range):
                raise ParameterError(f"SensorModel bits={self.bits}: an ADC needs its full "
                                     f"scale, a finite range (±range is clipped and cut into "
                                     f"2^bits steps)")
            if self.counts is not None or self.resolution:
                raise ParameterError("SensorModel: give one of bits, counts and resolution")

    @classmethod
    def encoder(cls, counts: int, **others) -> SensorModel:
        """An incremental encoder of ``counts`` per revolution (per metre when prismatic)."""
        return cls(counts=check_whole("encoder counts", counts, low=1), **others)

    @classmethod
    def adc(cls, bits: int, full_scale: float, **others) -> SensorModel:
        """An ADC of ``bits`` over ±``full_scale``: step 2·full_scale / 2^bits, clipped."""
        bits = check_whole("ADC bits", bits, low=1)
        full_scale = check_number("ADC range", full_scale)
        return cls(bits=bits, range=full_scale, **others)

    @property
    def exact(self) -> bool:
        return (self.noise == 0.0 and self.bias == 0.0 and self.resolution == 0.0
                and self.counts is None and self.bits is None and math.isinf(self.range)
                and math.isinf(self.bandwidth))

    def steps(self, prismatic: np.ndarray | None, size: int) -> np.ndarray:
        """The quantisation step of each component [signal unit] (0: none)."""
        if self.bits is not None:
            return np.full(size, 2.0 * self.range / 2**self.bits)
        if self.counts is None:
            return np.full(size, self.resolution)
        if prismatic is None:
            raise ParameterError("encoder counts apply to the joint positions q only")
        return np.where(prismatic, 1.0 / self.counts, 2.0 * math.pi / self.counts)


@refuse_unknown_keywords
@dataclass(frozen=True)
class Sampling:
    """Digital control: the law is sampled at ``rate`` and its voltage held (zero-order hold).

    Attributes:
        rate: Sample rate [Hz]; T_s = 1/rate must be a whole number of RK4 steps (checked by
            :meth:`every`).
        delay: Computation delay [samples]: each voltage is applied this many samples late.
    """

    rate: float
    delay: int = 0

    def __post_init__(self) -> None:
        check_number("rate", self.rate)
        check_whole("delay", self.delay)

    def every(self, dt: float) -> int:
        """RK4 steps per sample; refuses a rate above 1/dt or a T_s that is not k·dt."""
        steps = 1.0 / (self.rate * dt)
        if steps < 1.0 - 1e-9:
            raise ParameterError(
                f"rate={self.rate:g} Hz is above the simulation's 1/dt = {1.0 / dt:g} Hz: the "
                f"controller cannot sample faster than the RK4 step dt={dt:g} s"
            )
        if abs(steps - round(steps)) > 1e-6 * steps:
            raise ParameterError(
                f"rate={self.rate:g} Hz: T_s = {1.0 / self.rate:g} s is not a whole multiple "
                f"of dt={dt:g} s ({steps:.4g} steps); choose dt = T_s / k"
            )
        return int(round(steps))


@refuse_unknown_keywords
@dataclass(frozen=True)
class Sensing:
    """Measurement chains, rate estimator and noise seed of a run.

    Attributes:
        x: The task position's sensor chain (X [m]; default: exact).
        q: The joint positions' (q [rad, m on a prismatic joint]; default: exact).
        i: The motor currents' (I_a [A]; default: exact).
        estimator: ``"dirty"``, ``"difference"`` or ``"ideal"`` (module docstring), the
            estimator of Ẋ, q̇ and İ_a from the measured signals.
        tau: Time constant τ [s] of the dirty derivative.
        seed: Seed of the noise realisation [1], shared by every controller (common random
            numbers).
        motor_encoder: q is measured on the motor side, θ = θ_m · r [rad] (a flexible drive's
            motor encoder, lcp_control.model.drive); False: on the link. X is always the link's.
    """

    x: SensorModel = field(default_factory=SensorModel)
    q: SensorModel = field(default_factory=SensorModel)
    i: SensorModel = field(default_factory=SensorModel)
    estimator: Literal["ideal", "dirty", "difference"] = "ideal"
    tau: float = 2e-3
    seed: int = 0
    motor_encoder: bool = False

    def __post_init__(self) -> None:
        for name in MEASURED:
            model = getattr(self, name)
            if not isinstance(model, SensorModel):
                raise ParameterError(f"sensing {name} is a {type(model).__name__}: expected "
                                     f"a SensorModel")
            if model.counts is not None and name != "q":
                raise ParameterError(f"sensing {name}: encoder counts apply to q only")
        if self.estimator not in ESTIMATORS:
            raise ParameterError(f"estimator={self.estimator!r}: expected one of "
                                 f"{sorted(ESTIMATORS)}")
        check_number("tau", self.tau)
        check_whole("noise seed", self.seed)
        if not isinstance(self.motor_encoder, bool):
            raise ParameterError(f"motor_encoder={self.motor_encoder!r}: expected True or False")

    def model(self, signal: str) -> SensorModel:
        """The sensor chain of ``signal`` (``x``, ``q`` or ``i``)."""
        return getattr(self, signal)

    @property
    def ideal(self) -> bool:
        """Exact sensors and the plant's own rates: today's behaviour, nothing to record."""
        return (self.estimator == "ideal" and not self.motor_encoder
                and all(self.model(name).exact for name in MEASURED))

    def describe(self) -> dict:
        """Every parameter, for result files."""
        return {"sensors": {k: asdict(self.model(k)) for k in MEASURED},
                "estimator": self.estimator, "tau": self.tau, "noise_seed": self.seed,
                "motor_encoder": self.motor_encoder}

    def engine_spec(self, robot, feedback: tuple[str, ...], sampling: Sampling | None,
                    dt: float, steps: int, streams: NoiseStreams | None = None,
                    final: bool = True) -> dict:
        """The run entry ``sensing`` of the compiled engine for a chunk of ``steps`` steps,
        with its recording buffers. Its noise comes from ``streams`` (a run's, drawn on from
        the previous chunk); a chunk that is not the ``final`` one does not read its last row
        (the next chunk starts there), so that row is not drawn."""
        streams = streams or NoiseStreams(self)
        every = 0 if sampling is None else sampling.every(dt)
        if self.estimator == "difference" and sampling is None:
            raise ParameterError(NEEDS_RATE)
        rows = steps // every + 1 if every else steps + 1
        sizes = {"x": robot.task_dim, "q": robot.nq, "i": robot.nv}
        if robot.nq != robot.nv and (not self.model("q").exact or (
                self.estimator != "ideal" and "q_dot" in feedback)):
            raise ParameterError(
                f"{robot.name!r} has continuous joints (nq = {robot.nq} ≠ nv = {robot.nv}): a "
                f"sensor model or estimator on q needs one coordinate per joint"
            )
        chains = []
        for name in MEASURED:
            model = self.model(name)
            size = sizes[name]
            prismatic = np.asarray(robot.prismatic, dtype=bool) if name == "q" else None
            chains.append({
                "bias": np.full(size, model.bias), "range": np.full(size, model.range),
                "resolution": model.steps(prismatic, size),
                "bandwidth": 0.0 if math.isinf(model.bandwidth) else 2 * math.pi * model.bandwidth,
                "noise": streams.draw(name, rows, size, final=final),
            })
        spec = {"chains": chains, "estimator": ESTIMATORS[self.estimator], "tau": self.tau,
                "sample_every": every, "delay": 0 if sampling is None else sampling.delay,
                "record": True, "motor_encoder": self.motor_encoder}
        recorded_sizes = {"x": robot.task_dim, "q": robot.nq, "x_dot": robot.task_dim,
                          "q_dot": robot.nv, "i": robot.nv, "di": robot.nv}
        for name in RECORDED:
            spec[f"measured_{name}"] = np.full((rows, recorded_sizes[name]), np.nan)
        return spec


def engine_spec(sensing: Sensing | None, sampling: Sampling | None, robot,
                feedback: tuple[str, ...], dt: float, steps: int,
                streams: NoiseStreams | None = None, final: bool = True) -> dict | None:
    """The engine's ``sensing`` entry of a run (or of a chunk of ``steps`` steps of it, see
    :meth:`Sensing.engine_spec`); None for ideal continuous-time feedback."""
    if sampling is None and (sensing is None or sensing.ideal):
        return None
    return (sensing or Sensing()).engine_spec(robot, feedback, sampling, dt, steps, streams,
                                              final)


class NoiseStreams:
    """The noise generators of one run, one per measured signal, drawn on chunk after chunk.

    Signal k draws from ``numpy.random.default_rng([seed, k])`` (k in the order of
    :data:`MEASURED`) by ``standard_normal``, row after row, times σ: rows drawn in pieces are
    the rows drawn at once, so a run cut into chunks sees the noise of the run in one piece.
    """

    def __init__(self, sensing: Sensing | None) -> None:
        self.sensing = sensing
        self._generators: dict[str, np.random.Generator] = {}

    def draw(self, signal: str, rows: int, size: int, *, final: bool = True
             ) -> np.ndarray | None:
        """The next ``rows`` rows (rows × size) of ``signal``'s noise [signal unit], or None
        without noise; ``final=False`` leaves the last row undrawn (NaN)."""
        if self.sensing is None:
            return None
        sigma = self.sensing.model(signal).noise
        if sigma == 0.0:
            return None
        rng = self._generators.get(signal)
        if rng is None:
            rng = np.random.default_rng([self.sensing.seed, list(MEASURED).index(signal)])
            self._generators[signal] = rng
        drawn = rows if final else rows - 1
        table = np.full((rows, size), np.nan)
        table[:drawn] = sigma * rng.standard_normal((drawn, size))
        return table

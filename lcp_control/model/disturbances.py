"""Voltage disturbances φ(t) of eq. (4): L İ_a = v − R I_a − K_b r⁻¹ q̇ − φ(t).

Each is a function of time [s] returning one voltage [V] per motor, and tabulates itself on a
grid of times (:meth:`Disturbance.table`, what the engine uses). All are smooth or piecewise
constant functions of t, so RK4 integrates them as it integrates the plant; band-limited noise
is a sum of sinusoids with random frequencies in the band and random phases (a deterministic
function of t for a given seed, with a flat spectrum up to the band edge).

Text form (``lcp-bench --disturbance``), terms joined by ``+``:

* ``step:A@T``        A volts on every motor from T seconds on;
* ``sine:A:F``        A sin(2π F t) volts on every motor;
* ``noise:S:B[:SEED]`` band-limited noise, RMS S volts per motor, frequencies up to B Hz.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from lcp_control.core.exceptions import ParameterError
from lcp_control.model.validation import parse_number


class Disturbance(ABC):
    """φ(t) [V], one value per motor."""

    size: int

    @abstractmethod
    def table(self, times: np.ndarray) -> np.ndarray:
        """φ at every time of ``times`` [s], shape (len(times), size) [V]."""

    def __call__(self, t: float) -> np.ndarray:
        return self.table(np.array([float(t)]))[0]

    def __add__(self, other: Disturbance) -> Disturbance:
        return Sum((self, other))

    @abstractmethod
    def describe(self) -> str:
        """The text form of :func:`parse_disturbance`."""


@dataclass(frozen=True)
class Step(Disturbance):
    """``amplitude`` [V] on each of ``size`` motors from ``time`` [s] on."""

    amplitude: float
    time: float
    size: int

    def table(self, times: np.ndarray) -> np.ndarray:
        on = (np.asarray(times, dtype=float) >= self.time).astype(float)
        return np.repeat(self.amplitude * on[:, None], self.size, axis=1)

    def describe(self) -> str:
        return f"step:{self.amplitude:g}@{self.time:g}"


@dataclass(frozen=True)
class Sinusoid(Disturbance):
    """``amplitude`` · sin(2π ``frequency`` t) [V] on each of ``size`` motors."""

    amplitude: float
    frequency: float
    size: int

    def table(self, times: np.ndarray) -> np.ndarray:
        wave = self.amplitude * np.sin(2 * math.pi * self.frequency * np.asarray(times, float))
        return np.repeat(wave[:, None], self.size, axis=1)

    def describe(self) -> str:
        return f"sine:{self.amplitude:g}:{self.frequency:g}"


@dataclass(frozen=True)
class BandLimitedNoise(Disturbance):
    """Noise of RMS ``rms`` [V] per motor with a flat spectrum on (0, ``band``] Hz.

    φ_j(t) = Σ_k a sin(2π f_jk t + θ_jk), a = rms √(2/N), f_jk ~ U(0, band], θ_jk ~ U[0, 2π),
    N = ``components``, independent per motor, drawn from ``seed``. Its mean square over a long
    run tends to rms²; |φ_j| ≤ N a always.
    """

    rms: float
    band: float
    size: int
    seed: int = 0
    components: int = 64

    def __post_init__(self) -> None:
        rng = np.random.default_rng([int(self.seed), 4242])
        shape = (self.size, self.components)
        object.__setattr__(self, "_frequencies", self.band * (1.0 - rng.random(shape)))
        object.__setattr__(self, "_phases", 2 * math.pi * rng.random(shape))

    def table(self, times: np.ndarray) -> np.ndarray:
        t = np.asarray(times, dtype=float)
        amplitude = self.rms * math.sqrt(2.0 / self.components)
        out = np.empty((t.size, self.size))
        for j in range(self.size):
            angles = 2 * math.pi * np.multiply.outer(t, self._frequencies[j]) + self._phases[j]
            out[:, j] = amplitude * np.sin(angles).sum(axis=1)
        return out

    def describe(self) -> str:
        return f"noise:{self.rms:g}:{self.band:g}:{self.seed}"


@dataclass(frozen=True)
class Sum(Disturbance):
    """The sum of disturbances of the same size."""

    terms: tuple[Disturbance, ...]

    @property
    def size(self) -> int:  # type: ignore[override]
        return self.terms[0].size

    def table(self, times: np.ndarray) -> np.ndarray:
        return sum(term.table(times) for term in self.terms)

    def describe(self) -> str:
        return "+".join(term.describe() for term in self.terms)


def _numbers(term: str, parts: list[str], names: tuple[str, ...]) -> list[float]:
    return [parse_number(f"disturbance {term!r}, {name}", text)
            for name, text in zip(names, parts, strict=True)]


def parse_disturbance(text: str, size: int) -> Disturbance:
    """A disturbance for ``size`` motors from its text form (module docstring).

    Raises:
        ParameterError: naming the term and what was expected.
    """
    terms = []
    for term in str(text).replace(" ", "").split("+"):
        kind, _, rest = term.partition(":")
        if kind == "step":
            amplitude, at, when = rest.partition("@")
            if not at:
                raise ParameterError(f"disturbance {term!r}: expected step:AMPLITUDE@TIME, "
                                     f"e.g. step:0.5@2")
            a, t0 = _numbers(term, [amplitude, when], ("amplitude [V]", "time [s]"))
            if t0 < 0:
                raise ParameterError(f"disturbance {term!r}: the time must be ≥ 0 s")
            terms.append(Step(a, t0, size))
        elif kind == "sine":
            parts = rest.split(":")
            if len(parts) != 2:
                raise ParameterError(f"disturbance {term!r}: expected sine:AMPLITUDE:FREQUENCY, "
                                     f"e.g. sine:0.5:2")
            a, f = _numbers(term, parts, ("amplitude [V]", "frequency [Hz]"))
            if f <= 0:
                raise ParameterError(f"disturbance {term!r}: the frequency must be > 0 Hz")
            terms.append(Sinusoid(a, f, size))
        elif kind == "noise":
            parts = rest.split(":")
            if len(parts) not in (2, 3):
                raise ParameterError(f"disturbance {term!r}: expected noise:RMS:BAND[:SEED], "
                                     f"e.g. noise:0.2:20")
            rms, band = _numbers(term, parts[:2], ("RMS [V]", "band [Hz]"))
            seed = parts[2] if len(parts) == 3 else "0"
            if not seed.isdigit():
                raise ParameterError(f"disturbance {term!r}: the seed must be a whole number")
            if rms < 0 or band <= 0:
                raise ParameterError(f"disturbance {term!r}: expected RMS ≥ 0 V and band > 0 Hz")
            terms.append(BandLimitedNoise(rms, band, size, int(seed)))
        else:
            raise ParameterError(
                f"disturbance {term!r}: unknown kind {kind!r}; expected step:A@T, sine:A:F or "
                f"noise:RMS:BAND[:SEED]"
            )
    return terms[0] if len(terms) == 1 else Sum(tuple(terms))

"""Tracking and effort metrics of a run, from its samples, streamed chunk by chunk.

All integrals use the trapezoidal rule on the simulation's sample grid, every RK4 step (also
when the run records only every ``record_every``-th sample). With X̃ = X_d − X the task error
[m] over the controlled axes and e(t) = ‖X̃(t)‖ (Euclidean norm):

* ``ise_m2s``  = ∫₀ᵀ e² dt                       [m²·s]
* ``iae_ms``   = ∫₀ᵀ e dt                        [m·s]
* ``rms_m``    = √(ise / T)                      [m]
* ``C_f_mm``   = 10³ · rms, the RMS error in millimetres (:data:`COST_DEFINITION`)  [mm]
* ``final_error_mm`` = 10³ · max e(t) over the last ``SETTLED_FRACTION`` of the planned run,
  t ≥ t₀ + (1 − 0.2)·T_planned (None for a run that stopped before that window)  [mm]
* ``max_abs_voltage_V`` = max_t max_j |v_j(t)| of the applied voltage  [V]
* ``max_abs_voltage_command_V``: the same of the command, before the drive clips it  [V]
* ``rms_voltage_V`` = √(mean over samples and motors of v_j²)  [V]
* ``voltage_variation_V_per_s`` = (1/T) Σ_k Σ_j |v_j(t_{k+1}) − v_j(t_k)|, the total
  variation of the applied voltage per second, a chattering index  [V/s]
* ``voltage_hf_rms_V`` = RMS (over samples and motors) of the part of v above
  :data:`CHATTER_HZ`, from the discrete Fourier transform of each motor's whole voltage record
  (so only when every sample is recorded; None otherwise)  [V]
* ``saturation_fraction``: per joint, the fraction of samples whose |command| > v_max  [1]
* ``near_singular_fraction``: the fraction of samples where σ_min(Ĵ) < the threshold  [1]
* ``max_abs_<component>_<unit>`` = max |entry| of the law's state over the run, named by the
  law (:class:`~lcp_control.sim.result.LawState`): ``max_abs_coefficient_V`` = max |P̂_i| for the
  Legendre law (P̂ weighs a dimensionless basis) [V], ``max_abs_state_1`` by default [1]
* ``max_bound_V`` = max |η̂| or |η| the robust term used; ``max_robust_voltage_V`` = max ‖u_r‖;
  ``max_robust_to_bound_ratio`` = max ‖u_r‖ / |η| (None without a robust term)  [V], [V], [1]
"""

from __future__ import annotations

import numpy as np

#: The paper does not define its cost C_f; this toolkit uses the RMS task error in millimetres.
COST_DEFINITION = (
    "C_f = sqrt((1/T) * integral_0^T ||X_d(t) - X(t)||^2 dt) in millimetres: the RMS task-space "
    "tracking error over the whole run, transient included (trapezoidal rule on every step)"
)
#: Fraction of the planned run, at its end, over which ``final_error_mm`` is taken.
SETTLED_FRACTION = 0.2
#: Frequency above which voltage content counts as chattering [Hz].
CHATTER_HZ = 50.0


def error_norm(xd: np.ndarray, x: np.ndarray) -> np.ndarray:
    """e(t) = ‖X_d(t) − X(t)‖ per sample [m]."""
    return np.linalg.norm(np.asarray(xd) - np.asarray(x), axis=1)


def voltage_hf_rms(times: np.ndarray, voltage: np.ndarray, above: float = CHATTER_HZ) -> float:
    """RMS of v's content above ``above`` [Hz] on the uniform grid ``times`` [V] (Parseval on
    the real DFT of each motor's samples; the mean and every bin at or below ``above`` dropped)."""
    n = len(times)
    if n < 3:
        return 0.0
    spectrum = np.fft.rfft(voltage, axis=0)
    freqs = np.fft.rfftfreq(n, d=float(times[1] - times[0]))
    weight = np.full(freqs.size, 2.0)  # each bin stands for ±f ...
    weight[0] = 1.0
    if n % 2 == 0:
        weight[-1] = 1.0  # ... except 0 and Nyquist
    weight[freqs <= above] = 0.0
    power = (weight[:, None] * np.abs(spectrum) ** 2).sum(axis=0) / n**2  # mean square per motor
    return float(np.sqrt(power.mean()))


def _max_finite(values: np.ndarray) -> float:
    finite = values[np.isfinite(values)]
    return float(np.max(finite)) if finite.size else -np.inf


class RunMetrics:
    """The metrics above, accumulated over consecutive chunks of a run's samples.

    Every chunk continues the previous one (its first sample follows the previous chunk's
    last). Sums and maxima are kept, and the last sample for the trapezoid and the variation
    across a chunk boundary, so memory does not grow with the run.

    Args:
        settled_from: Start of the ``final_error_mm`` window [s] (the planned run's last 20 %).
        v_max: The drives' voltage limits [V] (nv).
        state_key: The key of the law state's largest magnitude (``LawState.max_key``).
    """

    def __init__(self, settled_from: float, v_max: np.ndarray, *, state_key: str) -> None:
        self.state_key = state_key
        self.settled_from = float(settled_from)
        self.v_max = np.asarray(v_max, dtype=float)
        nv = self.v_max.size
        self.samples = 0
        self.t_first = self.t_last = np.nan
        self.ise = self.iae = self.voltage_squares = self.variation = 0.0
        self.final = -np.inf
        self.max_voltage = self.max_command = self.max_state = 0.0
        self.max_bound = self.max_robust = self.max_ratio = -np.inf
        self.saturated = np.zeros(nv)
        self.singular = 0
        self._last: tuple[float, float, np.ndarray] | None = None  # t, e, v of the last sample

    def update(self, t: np.ndarray, error: np.ndarray, command: np.ndarray, *,
               near_singular: np.ndarray, law_state: np.ndarray, bound: np.ndarray,
               robust_voltage: np.ndarray) -> None:
        """Add the samples of one chunk: times [s], e [m], commanded voltage [V] (n × nv), and
        the law's diagnostics (n,), its state (n × m; P̂ [V] for the Legendre law), η [V] (n,),
        ‖u_r‖ [V] (n,)."""
        n = len(t)
        if n == 0:
            return
        voltage = np.clip(command, -self.v_max, self.v_max)  # what the drives apply
        if self._last is not None:  # the interval across the chunk boundary
            t_prev, e_prev, v_prev = self._last
            t_all, e_all = np.concatenate([[t_prev], t]), np.concatenate([[e_prev], error])
            v_all = np.concatenate([v_prev[None, :], voltage])
        else:
            t_all, e_all, v_all = t, error, voltage
            self.t_first = float(t[0])
        if n + (self._last is not None) > 1:
            self.ise += float(np.trapezoid(e_all**2, t_all))
            self.iae += float(np.trapezoid(e_all, t_all))
            self.variation += float(np.abs(np.diff(v_all, axis=0)).sum())
        settled = error[t >= self.settled_from - 1e-12]
        if settled.size:
            self.final = max(self.final, float(np.max(settled)))
        self.voltage_squares += float(np.sum(np.square(voltage)))
        if voltage.size:
            self.max_voltage = max(self.max_voltage, float(np.max(np.abs(voltage))))
            self.max_command = max(self.max_command, float(np.max(np.abs(command))))
        if law_state.size:
            self.max_state = max(self.max_state, float(np.max(np.abs(law_state))))
        self.saturated += np.sum(np.abs(command) > self.v_max, axis=0)
        self.singular += int(np.sum(near_singular))
        self.max_bound = max(self.max_bound, _max_finite(np.abs(bound)))
        self.max_robust = max(self.max_robust, _max_finite(robust_voltage))
        with np.errstate(divide="ignore", invalid="ignore"):
            self.max_ratio = max(self.max_ratio, _max_finite(robust_voltage / np.abs(bound)))
        self.samples += n
        self.t_last = float(t[-1])
        self._last = (float(t[-1]), float(error[-1]), voltage[-1].copy())

    def summary(self) -> dict:
        """The metrics, keyed as in result files (each key names its unit)."""
        span = self.t_last - self.t_first if self.samples else 0.0
        if span > 0:
            rms = float(np.sqrt(self.ise / span))
        else:
            rms = float(abs(self._last[1])) if self._last is not None else 0.0
        nv = self.v_max.size
        return {
            "C_f_mm": 1e3 * rms,
            "ise_m2s": self.ise,
            "iae_ms": self.iae,
            "rms_m": rms,
            "max_abs_voltage_V": self.max_voltage,
            "max_abs_voltage_command_V": self.max_command,
            "final_error_mm": 1e3 * self.final if np.isfinite(self.final) else None,
            "rms_voltage_V": float(np.sqrt(self.voltage_squares / (self.samples * nv)))
            if self.samples and nv else 0.0,
            "voltage_variation_V_per_s": self.variation / span if span > 0 else 0.0,
            "saturation_fraction": (self.saturated / self.samples).tolist()
            if self.samples else [0.0] * nv,
            "near_singular_fraction": self.singular / self.samples if self.samples else 0.0,
            self.state_key: self.max_state,
            "max_bound_V": _finite_or_none(self.max_bound),
            "max_robust_voltage_V": _finite_or_none(self.max_robust),
            "max_robust_to_bound_ratio": _finite_or_none(self.max_ratio),
        }


def _finite_or_none(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None

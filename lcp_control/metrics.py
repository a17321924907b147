"""Tracking and effort metrics of a run, from sampled signals.

All integrals use the trapezoidal rule on the simulation's sample grid. With X̃ = X_d − X the
task error [m] and e(t) = ‖X̃(t)‖:

* ``ise``  = ∫₀ᵀ e² dt                       [m²·s]
* ``iae``  = ∫₀ᵀ e dt                        [m·s]
* ``rms``  = √(ise / T)                      [m]
* ``C_f``  = 10³ · rms, the RMS error in millimetres (:data:`COST_DEFINITION`)  [mm]
* ``final_error`` = max e(t) over the last ``settled_fraction`` of the run  [m]
* ``max_abs_voltage`` = max_t max_j |v_j(t)| of the applied voltage  [V]
* ``rms_voltage`` = √(mean over samples and motors of v_j²)  [V]
* ``voltage_variation`` = (1/T) Σ_k Σ_j |v_j(t_{k+1}) − v_j(t_k)|, the total variation of the
  applied voltage per second, a chattering index  [V/s]
* ``voltage_hf_rms`` = RMS (over samples and motors) of the part of v above
  :data:`CHATTER_HZ`, from the discrete Fourier transform of each motor's voltage  [V]
"""

from __future__ import annotations

import numpy as np

#: The paper does not define its cost C_f; this toolkit uses the RMS task error in millimetres.
COST_DEFINITION = (
    "C_f = sqrt((1/T) * integral_0^T ||X_d(t) - X(t)||^2 dt) in millimetres: the RMS task-space "
    "tracking error over the whole run, transient included (trapezoidal rule on the sample grid)"
)
#: Fraction of the run, at its end, over which ``final_error`` is taken.
SETTLED_FRACTION = 0.2
#: Frequency above which voltage content counts as chattering [Hz].
CHATTER_HZ = 50.0


def _trapezoid(values: np.ndarray, times: np.ndarray) -> float:
    return float(np.trapezoid(values, times)) if values.size > 1 else 0.0


def error_norm(xd: np.ndarray, x: np.ndarray) -> np.ndarray:
    """e(t) = ‖X_d(t) − X(t)‖ per sample [m]."""
    return np.linalg.norm(np.asarray(xd) - np.asarray(x), axis=1)


def ise(times: np.ndarray, error: np.ndarray) -> float:
    """∫ e² dt [m²·s]."""
    return _trapezoid(error**2, times)


def iae(times: np.ndarray, error: np.ndarray) -> float:
    """∫ e dt [m·s]."""
    return _trapezoid(error, times)


def rms(times: np.ndarray, error: np.ndarray) -> float:
    """√(ise / T) [m]."""
    span = float(times[-1] - times[0])
    return float(np.sqrt(ise(times, error) / span)) if span > 0 else float(abs(error[0]))


def cost(times: np.ndarray, error: np.ndarray) -> float:
    """C_f of :data:`COST_DEFINITION` [mm]."""
    return 1e3 * rms(times, error)


def final_error(times: np.ndarray, error: np.ndarray, fraction: float = SETTLED_FRACTION) -> float:
    """max e(t) over the last ``fraction`` of the run [m]."""
    start = times[0] + (1.0 - fraction) * (times[-1] - times[0])
    return float(np.max(error[times >= start - 1e-12]))


def rms_voltage(voltage: np.ndarray) -> float:
    """√(mean v²) over samples and motors [V]."""
    return float(np.sqrt(np.mean(np.square(voltage)))) if voltage.size else 0.0


def voltage_variation(times: np.ndarray, voltage: np.ndarray) -> float:
    """Total variation of v per second, summed over motors [V/s]."""
    span = float(times[-1] - times[0]) if len(times) > 1 else 0.0
    return float(np.abs(np.diff(voltage, axis=0)).sum() / span) if span > 0 else 0.0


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


def summary(times: np.ndarray, error: np.ndarray, voltage: np.ndarray) -> dict[str, float]:
    """All scalar metrics of a run, keyed as in result files."""
    return {
        "C_f": cost(times, error),
        "ise": ise(times, error),
        "iae": iae(times, error),
        "rms": rms(times, error),
        "max_abs_voltage": float(np.max(np.abs(voltage))) if voltage.size else 0.0,
        "final_error": final_error(times, error),
        "rms_voltage": rms_voltage(voltage),
        "voltage_variation": voltage_variation(times, voltage),
        "voltage_hf_rms": voltage_hf_rms(times, voltage),
    }

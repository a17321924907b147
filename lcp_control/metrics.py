"""Tracking and effort metrics of a run, from sampled signals.

All integrals use the trapezoidal rule on the simulation's sample grid. With X̃ = X_d − X the
task error [m] and e(t) = ‖X̃(t)‖:

* ``ise``  = ∫₀ᵀ e² dt                       [m²·s]
* ``iae``  = ∫₀ᵀ e dt                        [m·s]
* ``rms``  = √(ise / T)                      [m]
* ``C_f``  = 10³ · rms, the RMS error in millimetres (:data:`COST_DEFINITION`)  [mm]
* ``final_error`` = max e(t) over the last ``settled_fraction`` of the run  [m]
* ``max_abs_voltage`` = max_t max_j |v_j(t)| of the applied voltage  [V]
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


def summary(times: np.ndarray, error: np.ndarray, voltage: np.ndarray) -> dict[str, float]:
    """All scalar metrics of a run, keyed as in result files."""
    return {
        "C_f": cost(times, error),
        "ise": ise(times, error),
        "iae": iae(times, error),
        "rms": rms(times, error),
        "max_abs_voltage": float(np.max(np.abs(voltage))) if voltage.size else 0.0,
        "final_error": final_error(times, error),
    }

"""The outcome of a closed-loop run: sampled arrays that know how to summarise themselves."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import metrics


@dataclass
class SimulationResult:
    """Samples of one run, at the simulation's step times.

    Arrays (first axis: time sample):
        t [s] (N,); q (N, nq); q_dot (N, nv); current I_a [A] (N, nv);
        voltage_command [V] (N, nv) as the controller asked; voltage [V] (N, nv) as applied
        after saturation; x, xd, xd_dot [m, m/s] (N, 3) tip position, desired position and
        velocity in the world frame (all three axes; ``task_axes`` says which are controlled);
        coefficients P̂ (N, m) (empty for controllers without state); bound [V] (N,) the η̂ or η
        the robust term used (NaN without one); robust_voltage [V] (N,) ‖u_r‖, at most |η|: it
        reaches |η| only outside the boundary layer, |η|‖μ‖ ≫ λe^{−βt}; near_singular (N,) bool.
    Other attributes: ``dt``, ``wall_time`` [s] of the integration loop (a batch's share per
    run), ``feedback`` the signals the controller used, ``controller`` (its parameters),
    ``diverged`` (message or None), ``saturation`` per-joint fraction of samples whose command
    exceeded ±v_max. Every array is recorded in the integration loop (X included); a result
    holds arrays only, no plant or controller.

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
    coefficients: np.ndarray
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
    sensing: dict | None = None
    voltage: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        # the voltage the drives delivered: the command clipped to ±v_max
        self.voltage = np.clip(self.voltage_command, -self.v_max, self.v_max)

    # --- summaries ------------------------------------------------------------------------------
    @property
    def error(self) -> np.ndarray:
        """‖X̃(t)‖ = ‖X_d − X‖ over the controlled axes, per sample [m]."""
        axes = self.task_axes
        return metrics.error_norm(self.xd[:, axes], self.x[:, axes])

    @property
    def saturation(self) -> np.ndarray:
        """Fraction of samples, per joint, whose commanded |v| exceeded the limit."""
        if not len(self.t):
            return np.zeros(self.voltage_command.shape[1])
        return np.mean(np.abs(self.voltage_command) > self.v_max, axis=0)

    @property
    def simulated_time(self) -> float:
        return float(self.t[-1] - self.t[0]) if len(self.t) else 0.0

    def metrics(self) -> dict[str, float]:
        """C_f, ISE, IAE, RMS, max |v|, final error (see :mod:`lcp_control.metrics`)."""
        return metrics.summary(self.t, self.error, self.voltage)

    def summary(self) -> dict:
        """Metrics plus run facts: feedback, wall time, speed, saturation, singularity flags."""
        return {
            **self.metrics(),
            "feedback": list(self.feedback),
            "wall_s": self.wall_time,
            "sim_s_per_wall_s": self.simulated_time / self.wall_time if self.wall_time else None,
            # the controller's command before the drive clips it (max_abs_voltage is applied)
            "max_abs_voltage_command": float(np.max(np.abs(self.voltage_command)))
            if self.voltage_command.size else 0.0,
            "saturation_fraction": self.saturation.tolist(),
            "near_singular_fraction": float(np.mean(self.near_singular)) if len(self.t) else 0.0,
            "max_abs_coefficient": float(np.max(np.abs(self.coefficients)))
            if self.coefficients.size else 0.0,
            # How hard the robust term works: ‖u_r‖ against the bound it may use. A ratio near 0
            # means u_r acts inside its boundary layer, as an extra gain (η²/λ) K̂_r⁻¹ĴᵀX̃.
            "max_bound": _max(np.abs(self.bound)),
            "max_robust_voltage": _max(self.robust_voltage),
            "max_robust_to_bound": _max(_ratio(self.robust_voltage, np.abs(self.bound))),
            "diverged": self.diverged,
        }


def _max(values: np.ndarray) -> float | None:
    """Largest finite value, or None when there is none (controllers without a robust term)."""
    finite = values[np.isfinite(values)]
    return float(np.max(finite)) if finite.size else None


def _ratio(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        return a / b

"""The outcome of a closed-loop run: sampled arrays that know how to summarise themselves."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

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
    Other attributes: ``dt``, ``wall_time`` [s] of the integration loop, ``feedback`` the
    signals the controller used, ``controller`` (its parameters), ``diverged`` (message or
    None), ``saturation`` per-joint fraction of samples whose command exceeded ±v_max.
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
    xd: np.ndarray
    xd_dot: np.ndarray
    dt: float
    v_max: np.ndarray
    feedback: tuple[str, ...]
    controller: dict
    task_axes: np.ndarray
    x: np.ndarray = field(default_factory=lambda: np.empty((0, 3)))
    voltage: np.ndarray = field(default_factory=lambda: np.empty((0, 0)))
    wall_time: float = 0.0
    diverged: str | None = None
    _plant: object = field(default=None, repr=False)

    # --- filled by the simulator ----------------------------------------------------------------
    @classmethod
    def allocate(cls, times, nq, nv, task_dim, n_state, controller, plant, trajectory, *, dt,
                 xd, xd_dot) -> SimulationResult:
        n = times.size
        return cls(
            t=times.copy(), q=np.empty((n, nq)), q_dot=np.empty((n, nv)),
            current=np.empty((n, nv)), voltage_command=np.empty((n, nv)),
            coefficients=np.empty((n, n_state)), bound=np.full(n, np.nan),
            robust_voltage=np.full(n, np.nan),
            near_singular=np.zeros(n, dtype=bool), xd=xd.copy(), xd_dot=xd_dot.copy(),
            dt=float(dt), v_max=plant.v_max.copy(), feedback=tuple(controller.feedback),
            controller=controller.describe(), task_axes=plant.robot.task_axes.copy(),
            _plant=plant,
        )

    def record(self, k: int, q, y, volts, controller) -> None:
        nv = self.q_dot.shape[1]
        self.q[k] = q
        self.q_dot[k] = y[:nv]
        self.current[k] = y[nv : 2 * nv]
        self.coefficients[k] = y[2 * nv :]
        self.voltage_command[k] = volts
        self.bound[k] = controller.bound
        self.robust_voltage[k] = controller.robust_voltage
        self.near_singular[k] = getattr(controller, "near_singular", False)

    def finish(self, n: int, wall_time: float) -> None:
        """Trim to the ``n`` samples computed and derive X and the applied voltage."""
        for name in ("t", "q", "q_dot", "current", "voltage_command", "coefficients", "bound",
                     "robust_voltage", "near_singular", "xd", "xd_dot"):
            setattr(self, name, getattr(self, name)[:n])
        self.wall_time = float(wall_time)
        plant = self._plant
        self.voltage = plant.applied_voltage(self.voltage_command)
        model, data, tip = plant.model, plant.model.createData(), plant.robot.tip_id
        x = np.empty((n, 3))
        for k in range(n):
            pin.forwardKinematics(model, data, self.q[k])
            x[k] = pin.updateFramePlacement(model, data, tip).translation
        self.x = x
        self._plant = None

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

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

    ``record_every``: the arrays hold every ``record_every``-th step (from t₀); ``totals``: the
    metrics the engine streamed over every step (``{"metrics": …, "span_s": …}``; None for a
    result built by hand, whose metrics come from its arrays).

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
    #: The drive's states (N, n_e): θ [rad], θ̇ [rad/s] of a flexible drive, the LuGre bristles
    #: z [rad], then the energy terms [J] (lcp_control.drive.ENERGY_TERMS) when integrated;
    #: (N, 0) without them. Columns by name: ``plant.compiled.drive_state_parts``.
    drive_state: np.ndarray | None = None
    sensing: dict | None = None
    record_every: int = 1
    totals: dict | None = None
    voltage: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        # the voltage the drives delivered: the command clipped to ±v_max
        self.voltage = np.clip(self.voltage_command, -self.v_max, self.v_max)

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
        """C_f, ISE, IAE, RMS, voltages, final error, … (see :mod:`lcp_control.metrics`), from
        every step of the run: streamed by the engine, or from the samples of a result built
        by hand."""
        if self.totals is not None:
            out = dict(self.totals["metrics"])
        else:
            t = self.t
            settled = t[0] + (1.0 - metrics.SETTLED_FRACTION) * (t[-1] - t[0]) if len(t) else 0.0
            running = metrics.RunMetrics(settled, self.v_max)
            running.update(t, self.error, self.voltage_command, near_singular=self.near_singular,
                           coefficients=self.coefficients, bound=self.bound,
                           robust_voltage=self.robust_voltage)
            out = running.summary()
        out["voltage_hf_rms_V"] = (metrics.voltage_hf_rms(self.t, self.voltage)
                                   if self.record_every == 1 else None)
        return out

    def summary(self) -> dict:
        """Metrics plus run facts: feedback, wall time, speed, divergence."""
        return {
            **self.metrics(),
            "feedback": list(self.feedback),
            "wall_s": self.wall_time,
            "sim_s_per_wall_s": self.simulated_time / self.wall_time if self.wall_time else None,
            "record_every": self.record_every,
            "diverged": self.diverged,
        }

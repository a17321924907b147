"""Your own voltage law: the paper's three laws on the public batched API
======================================================================

The paper's three laws written on the public batched API, checked against the compiled ones on
the six cells of the grid.

A law of one's own subclasses :class:`lcp_control.PythonLaw`: it declares its feedback and the
inputs the engine computes for it on its nominal model (``provided``: Ĵ, X̃, μ, Ĵ⁻¹(Ẋ_d + K_p X̃)),
and maps arrays over the runs of a batch to voltages, once per RK4 stage for all of them. This
script writes the paper's laws that way, in NumPy:

* :class:`NoRobustLaw`     eq. (9) with u_r = 0;
* :class:`LegendreLaw`     eq. (9) + u_r of eq. (15) with η̂ = P̂ᵀξ(t) (eq. 11), dP̂/dt = γ‖μ‖ξ
  (eq. 18): the proposed law, feedback X and q;
* :class:`ConventionalLaw` eq. (9) + u_r of eq. (15) with the known bound η of eq. (8). It is the
  law *with the known bound*: it is given the true motors' R, L and K_r and the true Jacobian's
  scale as constructor parameters, and needs X, q, Ẋ, I_a and İ_a.

It runs each cell of :data:`lcp_control.control.scenario.GRID` (the paper's default experiment on
the SCARA) with the compiled law and with the law written here (``lc.simulate_batch(...,
laws=...)``), one batch per law kind and side,
prints C_f and the largest voltage difference, writes ``custom_law.json`` into ``--out``, and
exits with a message unless C_f and every voltage sample agree to 1e-12.

::

    python examples/custom_law.py                    # writes out/custom_law/custom_law.json
    python examples/custom_law.py --duration 1 --out DIR

A law is called at t₀ + tick·dt/2, the grid on which X_d and the compiled law's ξ(t) are
sampled and given to :meth:`~lcp_control.Law.prepare`, so :class:`LegendreLaw` reads
ξ(t) from the same table as the compiled law. The norms and Ĵ⁻¹ of NumPy round otherwise
than the engine's Eigen, by at most 1e-13 V in the voltages here.

Gallery run: ``python examples/custom_law.py --duration 1 --out DIR``
(the documentation build's own run: each cell runs 1 s instead of 10 s; ``DIR`` is a fresh folder
of the build).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from abc import abstractmethod
from pathlib import Path

import numpy as np

import lcp_control as lc
from lcp_control import LcpError, resolve_law
from lcp_control.control.scenario import GRID
from lcp_control.core.files import write_json
from lcp_control.experiment import scenarios
from lcp_control.study import sweeps

#: Largest |ΔC_f| [mm] and |Δv| [V] accepted between a compiled law and its public-API twin.
TOLERANCE = 1e-12


# --- the laws ---------------------------------------------------------------------------------
class NoRobustLaw(lc.PythonLaw):
    """Eq. (9) with u_r = 0: v = K̂_r Ĵ⁻¹(Ẋ_d + K_p X̃) [V], (B, nv), feedback X [m] and q."""

    feedback = ("x", "q")
    provided = ("rate_command",)
    label = "u_r = 0 (public API)"

    def batch_voltage(self, t, inputs, state):
        return self.nominal.k_r * inputs.rate_command


class RobustLaw(lc.PythonLaw):
    """Eq. (9) with the robust term of eq. (15) and a bound η [V] given by :meth:`bound`:

        u_r = η² μᵀ / (|η| ‖μ‖ + λ e^{−βt}),   μ = X̃ᵀ Ĵ K̂_r⁻¹ [m²/(V·s)]

    Args:
        nominal, kp: The nominal model (K̂_r, Ĵ) and K_p [1/s].
        lam: λ > 0 [m²/s], the boundary layer's width in units of |η| ‖μ‖.
        beta: β ≥ 0 [1/s], its decay rate.
    """

    provided = ("rate_command", "mu")

    def __init__(self, nominal: lc.NominalModel, kp=20.0, *, lam: float = 1e-4,
                 beta: float = 0.0) -> None:
        super().__init__(nominal, kp)
        self.lam, self.beta = float(lam), float(beta)

    @abstractmethod
    def bound(self, t: float, inputs: lc.BatchInputs, state: np.ndarray,
              mu_norm: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """(η [V] (B,), the state rate (B, state_size) or None) at time t [s]."""

    def batch_voltage(self, t, inputs, state):
        mu = inputs.mu
        mu_norm = np.linalg.norm(mu, axis=1)
        eta, rate = self.bound(t, inputs, state, mu_norm)
        layer = self.lam * math.exp(-self.beta * t)
        gain = eta * eta / (np.abs(eta) * mu_norm + layer)  # ŷη/(‖ŷ‖ + λe^{−βt}), ŷ = ημᵀ
        volts = self.nominal.k_r * inputs.rate_command + gain[:, None] * mu  # eqs. (9), (15)
        return lc.BatchOutput(volts, rate, eta, gain * mu_norm)


class LegendreLaw(RobustLaw):
    """The paper's law: η̂ = P̂ᵀξ(t) (eq. 11), dP̂/dt = γ‖μ‖ξ(t) (eq. 18), feedback X and q.

    Args:
        nominal, kp, lam, beta: As for :class:`RobustLaw`.
        basis: ξ(t), m functions on their window [s] (e.g. ``lc.LegendreBasis(11, (0, 10))``).
        gamma: γ > 0 [V²/m²].
        initial_scale, seed: P̂(0) uniform on [0, initial_scale) [V] from ``seed``, drawn as
            :class:`~lcp_control.LegendreRobustLaw` draws it.
    """

    label = "Legendre (public API)"
    #: P̂ [V], as the compiled law names it: ``result.coefficients``, ``max_abs_coefficient_V``
    state = lc.control.LawState("coefficients", "V", component="coefficient")

    def __init__(self, nominal: lc.NominalModel, kp=20.0, *, basis, gamma: float,
                 lam: float = 1e-4, beta: float = 0.0, initial_scale: float = 0.01,
                 seed: int = 0) -> None:
        super().__init__(nominal, kp, lam=lam, beta=beta)
        self.basis, self.gamma = basis, float(gamma)
        self.p0 = initial_scale * np.random.default_rng(seed).random(basis.terms)
        self._times = self._xi = np.empty(0)

    @property
    def state_size(self) -> int:
        return self.basis.terms

    def initial_state(self) -> np.ndarray:
        return self.p0.copy()

    def prepare(self, times: np.ndarray) -> None:
        # ξ once per chunk on its stage ticks, the times the law will be called at
        if not np.array_equal(times, self._times):
            self._times, self._xi = np.array(times), self.basis.table(times)

    def xi(self, t: float) -> np.ndarray:
        """ξ(t): the row of the chunk's table at t [s], t₀ + tick·dt/2 (the engine calls the
        law at the times it gave :meth:`prepare`)."""
        return self._xi[np.searchsorted(self._times, t)]

    def bound(self, t, inputs, state, mu_norm):
        xi = self.xi(t)
        # η̂ = P̂ᵀξ (eq. 11) and dP̂/dt = γ‖μ‖ξ (eq. 18), (B,) and (B, m)
        return state @ xi, (self.gamma * mu_norm)[:, None] * xi


class ConventionalLaw(RobustLaw):
    """The conventional law: u_r of eq. (15) with the known bound of eq. (8),

        η = ‖R‖ ‖I_a‖ + ‖L‖ ‖İ_a‖ + ‖K_r J⁻¹ − K̂_r Ĵ⁻¹‖_F ‖Ẋ‖ + φ̄   [V]

    with the true J = (true_jacobian_scale / Ĵ's scale) Ĵ, so K_r J⁻¹ − K̂_r Ĵ⁻¹ = (K_r s_Ĵ/s_J
    − K̂_r) Ĵ⁻¹. Feedback X, q, Ẋ, I_a, İ_a.

    Args:
        nominal, kp, lam, beta: As for :class:`RobustLaw`.
        true_motors: The true motors (R [Ω], L [H], K_r [V·s/rad]): the known bound's numbers.
        true_jacobian_scale: J = true_jacobian_scale · (J of the nominal robot).
        disturbance_bound: φ̄ ≥ ‖φ(t)‖ [V].
    """

    feedback = ("x", "q", "x_dot", "i", "di")
    provided = ("jacobian", "rate_command", "mu")
    label = "conventional (public API)"

    def __init__(self, nominal: lc.NominalModel, kp=20.0, *, true_motors: lc.MotorSet,
                 true_jacobian_scale: float = 1.0, disturbance_bound: float = 0.0,
                 lam: float = 1e-4, beta: float = 0.0) -> None:
        super().__init__(nominal, kp, lam=lam, beta=beta)
        self.r_norm = float(np.max(true_motors.resistance))  # ‖R‖, R diagonal
        self.l_norm = float(np.max(true_motors.inductance))  # ‖L‖
        ratio = nominal.jacobian_scale / true_jacobian_scale
        self.gap = true_motors.k_r * ratio - nominal.k_r  # K_r s_Ĵ/s_J − K̂_r (nv,)
        self.disturbance_bound = float(disturbance_bound)

    def bound(self, t, inputs, state, mu_norm):
        mismatch = self.gap[:, None] * np.linalg.inv(inputs.jacobian)  # (B, nv, task_dim)
        norm = np.linalg.norm
        eta = (self.r_norm * norm(inputs.i, axis=1) + self.l_norm * norm(inputs.di, axis=1)
               + norm(mismatch, axis=(1, 2)) * norm(inputs.x_dot, axis=1)
               + self.disturbance_bound)  # eq. (8), Frobenius norm of the mismatch
        return eta, None


def law_parameters(experiment: lc.Experiment) -> dict:
    """The parameters of the experiment's law: ``law.parameters``, and every other parameter
    its factory takes at the factory's default (lcp_control/control/builtin.py)."""
    name = experiment.law.name
    return {**{key: sweeps.default_value(f"law.{key}", name)
               for key in resolve_law(name).parameters}, **experiment.law.parameters}


def public_law(run: scenarios.Run) -> lc.PythonLaw:
    """The law of ``run``'s scenario written here, on the scenario's nominal model and the
    experiment's law parameters (the conventional law: also the true motors and disturbance
    bound)."""
    experiment = run.experiment
    kp, law, p = experiment.law.kp, experiment.law.name, law_parameters(experiment)
    nominal = scenarios.nominal_model(experiment, run.robot, run.plant.motors)
    if law == "no-robust":
        return NoRobustLaw(nominal, kp)
    if law == "conventional":
        bound = run.disturbance_norm if p["disturbance_bound"] is None else p["disturbance_bound"]
        return ConventionalLaw(nominal, kp, true_motors=run.plant.motors,
                               disturbance_bound=bound, lam=p["lam"], beta=p["beta"])
    window = (0.0, p["basis_horizon"] or experiment.sim.duration)
    return LegendreLaw(nominal, kp, basis=lc.make_basis(p["basis"], p["terms"], window),
                       gamma=p["gamma"], lam=p["lam"], beta=p["beta"],
                       initial_scale=p["initial_scale"], seed=p["seed"])


# --- the comparison ---------------------------------------------------------------------------
def compare(experiment: lc.Experiment, cells: list[str]) -> list[dict]:
    """Each cell of ``experiment`` run with its compiled law and with :func:`public_law`'s
    (``lc.simulate_batch(..., laws=...)``), one batch per law kind and side; one row per
    cell."""
    robot = lc.load_robot(experiment.robot.source, experiment.robot.tip)
    cases = {cell: experiment.with_scenario(cell) for cell in cells}
    kinds: dict[str, list[str]] = {}
    for cell in cells:
        kinds.setdefault(cases[cell].law.name, []).append(cell)
    compiled, public = {}, {}
    for group in kinds.values():
        members = [cases[cell] for cell in group]
        compiled.update(zip(group, lc.simulate_batch(members, robot=robot), strict=True))
        laws = [public_law(scenarios.build_run(case, robot=robot)) for case in members]
        public.update(zip(group, lc.simulate_batch(members, laws=laws, robot=robot),
                          strict=True))
    rows = []
    for cell in cells:
        a, b = compiled[cell], public[cell]
        c_a, c_b = a.metrics()["C_f_mm"], b.metrics()["C_f_mm"]
        same_length = a.voltage_command.shape == b.voltage_command.shape
        rows.append({
            "cell": cell, "compiled_law": a.controller["controller"],
            "public_law": b.controller["controller"], "feedback": list(b.feedback),
            "C_f_compiled_mm": c_a, "C_f_public_mm": c_b, "C_f_difference_mm": abs(c_a - c_b),
            "max_voltage_difference_V": (float(np.max(np.abs(a.voltage_command
                                                              - b.voltage_command)))
                                         if same_length else math.inf),
            "wall_compiled_s": a.wall_time, "wall_public_s": b.wall_time,
            "diverged": a.diverged or b.diverged,
        })
    return rows


def table(rows: list[dict]) -> str:
    lines = [f"{'cell':<24}{'C_f [mm] compiled':>19}{'public API':>14}{'|ΔC_f| [mm]':>13}"
             f"{'max |Δv| [V]':>14}{'wall compiled':>15}{'public API':>12}"]
    for r in rows:
        lines.append(f"{r['cell']:<24}{r['C_f_compiled_mm']:>19.6f}{r['C_f_public_mm']:>14.6f}"
                     f"{r['C_f_difference_mm']:>13.1e}{r['max_voltage_difference_V']:>14.1e}"
                     f"{r['wall_compiled_s']:>14.3f}s{r['wall_public_s']:>11.3f}s")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/custom_law"), help="output folder")
    parser.add_argument("--duration", type=float, default=None,
                        help="run length [s] (default: the paper's experiment, 10 s)")
    args = parser.parse_args()
    try:
        experiment = lc.Experiment() if args.duration is None else lc.Experiment().replace(
            {"sim.duration": args.duration})
        start = time.perf_counter()
        rows = compare(experiment, [cell for cell, *_ in GRID])
        wall = time.perf_counter() - start
    except LcpError as exc:
        sys.exit(f"{parser.prog}: error: {exc}")
    print(table(rows))
    args.out.mkdir(parents=True, exist_ok=True)
    sim = experiment.sim
    print(f"\n{sim.duration:g} s runs, dt = {sim.dt:g} s; wall: the engine's time per run "
          f"(its batch's share); {wall:.1f} s in all")
    path = write_json(args.out / "custom_law.json", {
        "duration_s": sim.duration, "dt_s": sim.dt, "tolerance_mm": TOLERANCE,
        "tolerance_V": TOLERANCE, "wall_total_s": wall, "cells": rows})
    print(f"wrote {path}")
    bad = [r["cell"] for r in rows if r["diverged"] or r["C_f_difference_mm"] > TOLERANCE
           or r["max_voltage_difference_V"] > TOLERANCE]
    if bad:
        raise SystemExit(f"{parser.prog}: the public-API laws differ from the compiled ones by "
                         f"more than {TOLERANCE:g} on {bad}")
    print(f"every cell agrees to {TOLERANCE:g} (C_f [mm] and every voltage sample [V])")


if __name__ == "__main__":
    main()

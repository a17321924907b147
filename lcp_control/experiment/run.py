"""One simulation's parts (:class:`Run`) and its row of ``summary.json`` (:func:`record`).

A :class:`Run` is what :func:`lcp_control.experiment.stages.build_run` gives: the true plant, the
controller, the desired path, the start state and what the controller receives (sensing,
sampling). It joins them into a :class:`~lcp_control.sim.engine.ClosedLoop`, settling the arm
first for a ``start.current = "hold"`` start (:func:`settled_start`); :func:`record` turns a
finished run into one table row.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from lcp_control.control import Law
from lcp_control.control.scenario import scenario_law
from lcp_control.core.exceptions import SimulationDivergedError
from lcp_control.experiment.definition import Experiment
from lcp_control.model.drive import ENERGY_TERMS
from lcp_control.model.plant import ElectricPlant
from lcp_control.model.robot import Robot
from lcp_control.paths.curves import TaskPath
from lcp_control.sim.engine import ClosedLoop, simulate_loops, simulate_one
from lcp_control.sim.result import SimulationResult
from lcp_control.sim.sensing import Sampling, Sensing


@dataclass
class Run:
    """Everything one simulation needs, built from an :class:`Experiment`.

    ``plant`` is the truth (robot and motors, disturbance φ(t) [V], payload); ``controller``
    was built from a nominal model of it; ``trajectory`` is X_d(t) [m] (world frame; its
    ``describe()`` goes into the run's row); ``q0`` the start configuration (nq: rad per
    revolute joint, m per prismatic one), at rest with I_a = 0, or settled first for a
    ``start.current = "hold"`` start (:meth:`loop`). ``basis`` and ``terms`` are the law's
    basis and size (None for a law without a basis); ``sensing`` and ``sampling`` are None for
    the paper's exact continuous-time feedback.
    """

    name: str
    scenario: str
    experiment: Experiment
    robot: Robot
    plant: ElectricPlant
    controller: Law
    trajectory: TaskPath
    q0: np.ndarray
    basis: str | None = None
    terms: int | None = None
    sensing: Sensing | None = None
    sampling: Sampling | None = None
    #: max over the run of ‖φ(t)‖ [V] at the stage times (0 without a disturbance).
    disturbance_norm: float = 0.0
    #: The settled start of a "hold" start, once computed (:func:`settled_start`).
    settled: dict | None = field(default=None, repr=False)

    def loop(self, plant: ElectricPlant | None = None) -> ClosedLoop:
        """The closed loop of this run (on ``plant`` instead of the run's own, if given),
        from rest with I_a = 0, or from the settled state of a "hold" start."""
        plant = plant or self.plant
        start = {}
        if self.experiment.start.current == "hold":
            start = settled_start(self, plant)
        return ClosedLoop(plant, self.controller, self.trajectory, start.get("q0", self.q0),
                          start.get("qdot0"), start.get("current0"), name=self.name,
                          sensing=self.sensing, sampling=self.sampling,
                          law_state0=start.get("law_state0"),
                          drive_state0=start.get("drive_state0"), settled=bool(start))

    def simulate(self) -> SimulationResult:
        """This run over ``sim.duration`` [s] with RK4 step ``sim.dt`` [s]."""
        sim = self.experiment.sim
        return simulate_one(self.loop(), sim.duration, sim.dt, record_every=sim.record_every)

    def __repr__(self) -> str:
        return (f"Run({self.name!r}: {self.robot.name}, law {type(self.controller).__name__}, "
                f"{self.experiment.sim.duration:g} s)")


def holding_current(plant: ElectricPlant, q: np.ndarray) -> np.ndarray:
    """The motor currents I_a [A] that hold the arm at ``q`` against gravity: eq. (1)–(2) at
    rest, r G(q) = K_b I_a, so I_a = G(q)/K_r with K_r = K_b/r (``MotorSet.k_r``)."""
    gravity = pin.computeGeneralizedGravity(plant.model, plant.data, np.asarray(q, dtype=float))
    return np.asarray(gravity, dtype=float) / plant.motors.k_r


class _HeldPath:
    """X_d(t) ≡ X_d(0) of ``path``, at rest: the path a "hold" start settles on."""

    def __init__(self, path: TaskPath) -> None:
        xd, _ = path.sample(np.array([0.0]))
        self.point = xd[0]

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        times = np.asarray(times, dtype=float).reshape(-1)
        return np.tile(self.point, (times.size, 1)), np.zeros((times.size, 3))


def settled_start(run: Run, plant: ElectricPlant | None = None) -> dict:
    """The state a ``start.current = "hold"`` run begins from.

    The closed loop (a copy of the run's law, its own sensing and sampling) first runs for
    ``start.settle`` seconds, over t ∈ [−settle, 0), on the constant X_d(0), from q0 at rest
    with I_a(0) the holding current (:func:`holding_current`); the run then begins from where
    that ends: q, q̇, I_a, the law's state and the drive's (its energy terms reset to 0, so
    the run's energy balance starts at its own start). A law of a polynomial basis on
    [0, H] holds ξ(0) while it settles (τ is clamped before the window), so it starts the
    run with the bound it learned there; a disturbance φ(t) and a payload see the negative
    times too. Computed once per run and plant, and kept in
    ``run.settled`` with the settling's last task error [m] and tip speed [m/s].
    """
    plant = plant or run.plant
    if run.settled is not None and run.settled["plant"] is plant:
        return run.settled
    sim = run.experiment.sim
    steps = max(1, int(round(run.experiment.start.settle / sim.dt)))
    if run.sampling is not None:  # a whole number of controller samples
        every = run.sampling.every(sim.dt)
        steps = -(-steps // every) * every
    loop = ClosedLoop(plant, copy.deepcopy(run.controller), _HeldPath(run.trajectory),
                      run.q0, None, holding_current(plant, run.q0), name=f"{run.name} (settle)",
                      sensing=run.sensing, sampling=run.sampling)
    # the settling's clock runs up to the run's t = 0, so a law of a basis on the window
    # [0, H] holds ξ(0) throughout (a polynomial basis clamps τ to −1 before its window) and
    # the run begins with the bound its law has learned at ξ(0)
    [settling] = simulate_loops([loop], steps * sim.dt, sim.dt, t0=-steps * sim.dt)
    if settling.diverged:
        raise SimulationDivergedError(f"the hold start of {run.name!r} did not settle: "
                                      f"{settling.diverged}", settling)
    drive = np.array(settling.drive_state[-1], dtype=float)
    if plant.drive.energy:
        drive[-len(ENERGY_TERMS):] = 0.0
    error = np.linalg.norm((settling.xd[-1] - settling.x[-1])[list(run.robot.task_axes)])
    run.settled = {
        "plant": plant, "q0": settling.q[-1].copy(), "qdot0": settling.q_dot[-1].copy(),
        "current0": settling.current[-1].copy(),
        "law_state0": settling.law_state[-1].copy(), "drive_state0": drive,
        "error_m": float(error),
        "speed_m_per_s": float(np.linalg.norm(run.robot.task_jacobian(settling.q[-1])
                                              @ settling.q_dot[-1])),
    }
    return run.settled


def record(run: Run, result: SimulationResult) -> dict:
    """One row of ``summary.json`` / ``results.json`` for a finished run.

    A registered law's row (:mod:`lcp_control.control.registry`) is labelled with the law's name
    and the parameters it received (``"mylaws:pd(k=2.0)"``), and its
    ``controller_parameters`` add ``"law"``: the name, where it was found, its module's
    SHA-256 and those parameters."""
    controller = run.controller
    payload = run.experiment.plant.payload
    params = controller.describe()
    label = params["controller"]
    law = None if run.scenario == "custom" else scenario_law(run.scenario)
    if law is not None and not law.built_in:  # a built-in law's parameters are its describe()
        given = law.select(run.experiment.law.parameters)
        params = {**params, "law": law.describe(given)}
        label = law.label(given)
    return {
        "name": run.name,
        "scenario": run.scenario,
        "controller": label,
        # no-robust and conventional rows use no basis; they carry the study's basis and size
        # so that tables line up, and say so in "uses_basis".
        "basis": run.basis,
        "terms": run.terms,
        "uses_basis": "terms" in params,
        **result.summary(),  # max_abs_voltage applied, max_abs_voltage_command asked for
        "robot": run.robot.name,
        # the path and its parameters (a CSV file's SHA-256, a function's source hash)
        "path": run.trajectory.describe(),
        "controller_parameters": params,
        "sensing": result.sensing,
        "disturbance": {
            "phi": run.experiment.plant.disturbance,
            "max_norm_V": run.disturbance_norm,
            "stated_bound_V": params.get("disturbance_bound"),
            "payload_kg": 0.0 if payload is None else payload.mass,
            "payload_time_s": 0.0 if payload is None else payload.time,
        },
    }

"""Cost of a closed-loop RK4 step of the engine against the bare Pinocchio calls it needs.

    python benchmarks/step_cost.py [--duration 2] [--batch 64] [--repeat 5]

Prints, in one process, medians of ``--repeat``:

1. The *floors*: per RK4 step, at each of the 4 stages, the Pinocchio calls a loop must
   make on the run's own states: the tip Jacobian J (LOCAL_WORLD_ALIGNED, for the controller
   and Ẋ), the tip position X (the sensor) and ABA (the plant). ``pin.integrate`` is not
   counted. Two floors, both in this process:

   * *Python*: ``pin.computeFrameJacobian`` + ``pin.updateFramePlacement`` + ``pin.aba``
     called from Python, what a Python loop cannot avoid;
   * *compiled*: the same calls in C++, on the engine's own model and with the engine's flags,
     J and X read from ABA's first pass as the engine does (what the engine itself cannot
     avoid; the ratios are to it), and, for comparison, from a kinematics pass of their own:
     ``lcp_control/csrc/bench/floor.cpp``,
     a benchmark-only module this script builds on first use into ``build/floor/`` (it needs
     the build requirements: ``pip install pybind11 "setuptools>=77" cmeel-eigen
     libpinocchio``).
2. SCARA, nominal (Legendre law, 11 terms, dt = 2 ms, the law at every stage): the engine's
   wall time per run-step for a batch of ``--batch`` runs (different seeds) on 1 and 2
   threads, and for a single run; ratios to the Python floor and to the compiled floor
   (targets at B = 64: ≤ 1.5 and ≤ 1.2).
3. A single 10 s SCARA run: the integration loop, and build + simulate (target ≤ 0.25 s).
4. UR5 and Panda (example-robot-data, :func:`~lcp_control.experiment.scenarios.arm_experiment`):
per run-step at the same batch size, against their own floors.
5. The drive (:mod:`lcp_control.model.drive`): SCARA, nominal, B = ``--batch``, 1 thread, at
   dt = 0.125 ms (stable for every drive below), per run-step with friction (realistic,
   examples/actuator_study.py; tanh and LuGre), a flexible gear, and a flexible gear with
   friction and backlash (tanh and LuGre), each against the rigid, frictionless run (targets:
   friction ≤ 1.1×, flexible ≤ 1.5×).

Timings only: nothing here is asserted.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import importlib.util
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin

from lcp_control import Experiment, load_robot
from lcp_control.experiment.scenarios import arm_experiment, build_run
from lcp_control.model.robot import Robot
from lcp_control.sim.engine import ClosedLoop, simulate_loops

ROOT = Path(__file__).resolve().parent.parent
#: The floor module's own unit and the engine units it calls (Pinocchio's, and model reading).
FLOOR_SOURCES = ("bench/floor.cpp", "core/rigid_body.cpp", "core/kinematics.cpp",
                 "core/dynamics.cpp", "python/body_spec.cpp", "python/fields.cpp")


def floor_module():
    """The benchmark-only module ``_floor`` (csrc/bench/floor.cpp), built with the engine's
    flags (setup.py's :func:`extension`) into build/floor/ unless it is newer than its sources."""
    from pybind11.setup_helpers import ParallelCompile, build_ext
    from setuptools import Distribution

    ParallelCompile("LCP_BUILD_JOBS", default=0).install()  # its units in parallel

    folder = ROOT / "build" / "floor"
    spec = importlib.util.spec_from_file_location("lcp_setup", ROOT / "setup.py")
    setup_py = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(setup_py)
    with contextlib.chdir(ROOT):  # setup.py names its sources relative to the repository
        sources = [str(setup_py.CSRC / name) for name in FLOOR_SOURCES]
        dist = Distribution({"ext_modules": [setup_py.extension("_floor", sources)],
                             "cmdclass": {"build_ext": build_ext}})
        command = dist.get_command_obj("build_ext")
        command.build_lib, command.build_temp = str(folder), str(folder / "temp")
        command.ensure_finalized()
        command.run()
    sys.path.insert(0, str(folder))
    return importlib.import_module("_floor")


def loops(experiment: Experiment, robot: Robot, count: int) -> list[ClosedLoop]:
    """``count`` nominal runs that differ in the seed of P̂(0)."""
    out = []
    for seed in range(count):
        run = build_run(experiment.replace({"law.seed": seed}), robot=robot)
        out.append(ClosedLoop(run.plant, run.controller, run.trajectory, run.q0))
    return out


def per_run_step(experiment: Experiment, robot: Robot, batch: int, threads: int, repeat: int):
    """Median wall time [s] per run and RK4 step of a batch, and the first run's samples."""
    runs = loops(experiment, robot, batch)
    sim = experiment.sim
    steps = int(round(sim.duration / sim.dt))
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        results = simulate_loops(runs, sim.duration, sim.dt, threads=threads)
        times.append((time.perf_counter() - start) / (batch * steps))
        result = results[0]
    return statistics.median(times), result


def floor_cost(robot: Robot, q_samples: np.ndarray, repeat: int) -> float:
    """Median wall time [s] per step of 4 × (frame Jacobian + tip read + ABA) from Python."""
    model = robot.model
    data = model.createData()
    tip = robot.tip_id
    rng = np.random.default_rng(0)
    qdot = rng.normal(scale=0.1, size=(len(q_samples), model.nv))
    tau = rng.normal(scale=0.1, size=(len(q_samples), model.nv))
    frame = pin.LOCAL_WORLD_ALIGNED
    place, jacobian, aba = pin.updateFramePlacement, pin.computeFrameJacobian, pin.aba
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        for q, v, u in zip(q_samples, qdot, tau, strict=True):
            for _stage in range(4):
                jacobian(model, data, q, tip, frame)
                place(model, data, tip)
                aba(model, data, q, v, u)
        times.append((time.perf_counter() - start) / len(q_samples))
    return statistics.median(times)


def compiled_floor(floor, plant, q_samples: np.ndarray, repeat: int,
                   one_pass: bool = True) -> float:
    """Median wall time [s] per step of the same calls made in C++ (the compiled floor), on
    the model of ``plant`` (an :class:`~lcp_control.model.plant.ElectricPlant`); J and X from ABA's
    first pass (``one_pass``) or from a kinematics pass of their own."""
    rng = np.random.default_rng(0)
    nv = plant.nv
    qdot = rng.normal(scale=0.1, size=(len(q_samples), nv))
    tau = rng.normal(scale=0.1, size=(len(q_samples), nv))
    q = np.ascontiguousarray(q_samples)
    return statistics.median(floor.floor_seconds(plant.spec, q, qdot, tau, one_pass) / len(q)
                             for _ in range(repeat))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=2.0, help="simulated seconds per run")
    parser.add_argument("--batch", type=int, default=64, help="runs per batch")
    parser.add_argument("--repeat", type=int, default=5, help="measurements per figure (median)")
    args = parser.parse_args()
    experiment = Experiment().replace({"sim.duration": args.duration})  # the nominal scenario
    scara = load_robot("scara")
    b = args.batch
    floor_seconds = floor_module()
    print(f"pinocchio {pin.__version__}, numpy {np.__version__}; {args.duration:g} s runs at "
          f"dt = {experiment.sim.dt:g} s; medians of {args.repeat}")

    single, result = per_run_step(experiment, scara, 1, 1, args.repeat)
    plant = build_run(experiment, robot=scara).plant
    floor = floor_cost(scara, result.q, args.repeat)
    compiled = compiled_floor(floor_seconds, plant, result.q, args.repeat)
    two_pass = compiled_floor(floor_seconds, plant, result.q, args.repeat, one_pass=False)
    print("\n1.-2. SCARA, nominal, 11 Legendre terms, law at every stage")
    print(f"{'':56s}µs/run-step  × Python  × compiled")
    print(f"   floor: 4 × (J + X + ABA) from Python{'':19s}{floor * 1e6:7.2f}")
    print(f"   floor: the same in C++, J and X from ABA's first pass{'':3s}{compiled * 1e6:7.2f}")
    print(f"   floor: the same in C++, J and X from a pass of their own {two_pass * 1e6:7.2f}")
    for threads in (1, 2):
        cost, _ = per_run_step(experiment, scara, b, threads, args.repeat)
        print(f"   engine, B = {b}, {threads} thread{'s' if threads > 1 else ' '}"
              f"{'':34s}{cost * 1e6:7.2f}  {cost / floor:8.2f}  {cost / compiled:9.2f}")
    print(f"   engine, B = 1{'':45s}{single * 1e6:7.2f}  {single / floor:8.2f}  "
          f"{single / compiled:9.2f}")

    ten = Experiment()
    walls, totals = [], []
    for _ in range(args.repeat):
        start = time.perf_counter()
        run = build_run(ten, robot=scara)
        result = run.simulate()
        totals.append(time.perf_counter() - start)
        walls.append(result.wall_time)
    print(f"\n3. one 10 s SCARA run: integration {statistics.median(walls):.3f} s, build + "
          f"simulate {statistics.median(totals):.3f} s (target ≤ 0.25 s)")

    print(f"\n4. other arms, nominal, B = {b}, 1 thread   µs/run-step  Python floor  × floor  "
          f"compiled floor  × floor")
    for name in ("ur5", "panda"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # Panda's mimic fingers are frozen, and says so
            robot = load_robot(name)
        arm = arm_experiment(robot, changes={"sim.duration": args.duration})
        cost, result = per_run_step(arm, robot, b, 1, args.repeat)
        arm_floor = floor_cost(robot, result.q, args.repeat)
        arm_plant = build_run(arm, robot=robot).plant
        arm_compiled = compiled_floor(floor_seconds, arm_plant, result.q, args.repeat)
        print(f"   {name:<6} nv = {robot.nv}{'':24s}{cost * 1e6:7.2f}  {arm_floor * 1e6:12.2f}  "
              f"{cost / arm_floor:7.2f}  {arm_compiled * 1e6:14.2f}  {cost / arm_compiled:7.2f}")

    drive_costs(scara, b, args.repeat)


#: The drives of section 5 (motor side, examples/actuator_study.py's realistic levels).
_FR, _FLEX = "plant.drive.friction.", "plant.drive.flexibility."
_FRICTION = {_FR + "coulomb": 0.47, _FR + "static": 0.61, _FR + "side": "motor"}
_SPRING = {_FLEX + "stiffness": 43.0, _FLEX + "damping": 0.005}
_GEAR = {**_SPRING, _FLEX + "backlash": 0.05}
_LUGRE = {_FR + "model": "lugre"}
DRIVES = (
    ("rigid, no friction", {}),
    ("friction (tanh)", _FRICTION),
    ("friction (LuGre)", {**_FRICTION, **_LUGRE}),
    ("flexible", _SPRING),
    ("flexible + friction (tanh) + backlash", {**_GEAR, **_FRICTION}),
    ("flexible + friction (LuGre) + backlash", {**_GEAR, **_FRICTION, **_LUGRE}),
)


def drive_costs(scara: Robot, batch: int, repeat: int) -> None:
    print(f"\n5. the drive: SCARA, nominal, B = {batch}, 1 thread, dt = 0.125 ms"
          f"{'':7s}µs/run-step  × rigid")
    base = None
    for name, changes in DRIVES:
        experiment = Experiment().replace({"sim.duration": 0.25, "sim.dt": 1.25e-4, **changes})
        cost, _ = per_run_step(experiment, scara, batch, 1, repeat)
        base = cost if base is None else base
        print(f"   {name:<54s}{cost * 1e6:7.2f}  {cost / base:7.2f}")


if __name__ == "__main__":
    main()

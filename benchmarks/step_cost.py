"""Cost of one closed-loop RK4 step against the bare Pinocchio calls it cannot avoid.

    python benchmarks/step_cost.py [--duration 2] [--repeat 5]

Prints, in one process:

1. SCARA, nominal scenario (Legendre law, 11 terms): wall time per RK4 step of the simulator's
   integration loop (``SimulationResult.wall_time`` / steps) and the *floor*: per step, at each
   of the 4 RK4 stages,
       pin.forwardKinematics + pin.updateFramePlacement   (the tip position X, sensor)
       pin.computeFrameJacobian(LOCAL_WORLD_ALIGNED)       (the controller's J(q))
       pin.aba                                             (the plant's forward dynamics)
   on the run's own states, so 4 × (FK + frame placement + frame Jacobian + ABA) per step.
   The three ``pin.integrate`` calls of a step are not counted. Target: ratio ≤ 3.
2. Cost per step against the number of basis terms (11 … 99), SCARA nominal.
3. Cost per step and floor against the number of joints: SCARA (3), UR5 (6), Panda (7) from
   example-robot-data, loaded by name, on :func:`~lcp_control.scenarios.arm_setup`.

Every figure is the median of ``--repeat`` runs. Timings only: nothing here is asserted.
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings

import numpy as np
import pinocchio as pin

from lcp_control import LcpError, load_robot
from lcp_control.robot import Robot
from lcp_control.scenarios import Setup, arm_setup, build_run

#: example-robot-data arms of the joint-count sweep.
OTHER_ROBOTS = ("ur5", "panda")


def step_cost(setup: Setup, robot: Robot, terms: int, repeat: int) -> tuple[float, np.ndarray]:
    """Median wall time per RK4 step [s] of the nominal scenario, and the run's configurations."""
    times, q = [], None
    for _ in range(repeat):
        run = build_run(setup, "nominal", terms=terms, robot=robot)
        result = run.simulate()
        steps = len(result.t) - 1
        times.append(result.wall_time / steps)
        q = result.q
    return statistics.median(times), q


def floor_cost(robot: Robot, q_samples: np.ndarray, repeat: int) -> float:
    """Median wall time [s] of 4 × (FK + frame placement + frame Jacobian + ABA), per step."""
    model = robot.model
    data = model.createData()
    tip = robot.tip_id
    rng = np.random.default_rng(0)
    qdot = rng.normal(scale=0.1, size=(len(q_samples), model.nv))
    tau = rng.normal(scale=0.1, size=(len(q_samples), model.nv))
    frame = pin.LOCAL_WORLD_ALIGNED
    fk, place, jacobian, aba = (pin.forwardKinematics, pin.updateFramePlacement,
                                pin.computeFrameJacobian, pin.aba)
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        for q, v, u in zip(q_samples, qdot, tau, strict=True):
            for _stage in range(4):
                fk(model, data, q)
                place(model, data, tip)
                jacobian(model, data, q, tip, frame)
                aba(model, data, q, v, u)
        times.append((time.perf_counter() - start) / len(q_samples))
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=2.0, help="simulated seconds per run")
    parser.add_argument("--repeat", type=int, default=5, help="runs per figure (median)")
    args = parser.parse_args()
    scara_setup = Setup(duration=args.duration)
    scara = load_robot("scara")
    print(f"pinocchio {pin.__version__}, numpy {np.__version__}; {args.duration:g} s runs at "
          f"dt = {scara_setup.dt:g} s; medians of {args.repeat}")
    print("floor per step = 4 stages × (forwardKinematics + updateFramePlacement + "
          "computeFrameJacobian(LOCAL_WORLD_ALIGNED) + aba); pin.integrate not counted\n")

    step, q = step_cost(scara_setup, scara, 11, args.repeat)
    floor = floor_cost(scara, q, args.repeat)
    print("1. SCARA, nominal, 11 terms")
    print(f"   closed-loop RK4 step   {step * 1e6:8.1f} µs")
    print(f"   Pinocchio floor        {floor * 1e6:8.1f} µs")
    print(f"   ratio                  {step / floor:8.2f}   (target ≤ 3)")
    print(f"   10 s of simulation     {step * 10 / scara_setup.dt:8.3f} s of integration loop\n")

    print("2. SCARA, nominal: cost per step vs number of terms")
    print(f"   {'terms':>5}  {'µs/step':>8}  {'× floor':>7}")
    for terms in (11, 25, 49, 75, 99):
        step_m, _ = step_cost(scara_setup, scara, terms, args.repeat)
        print(f"   {terms:5d}  {step_m * 1e6:8.1f}  {step_m / floor:7.2f}")

    print("\n3. nominal, 11 terms: cost per step vs number of joints")
    print(f"   {'robot':<6} {'nv':>3}  {'µs/step':>8}  {'floor µs':>8}  {'ratio':>5}")
    robots = [("scara", scara, scara_setup)]
    for name in OTHER_ROBOTS:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # Panda's mimic fingers are frozen, and says so
                robot = load_robot(name)
        except LcpError as exc:
            print(f"   {name:<6} not loaded: {exc}")
            continue
        robots.append((name, robot, arm_setup(robot, duration=args.duration)))
    for name, robot, setup in robots:
        step_r, q_r = step_cost(setup, robot, 11, args.repeat)
        floor_r = floor_cost(robot, q_r, args.repeat)
        print(f"   {name:<6} {robot.nv:3d}  {step_r * 1e6:8.1f}  {floor_r * 1e6:8.1f}  "
              f"{step_r / floor_r:5.2f}")


if __name__ == "__main__":
    main()

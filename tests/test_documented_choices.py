"""The choices the documentation's table states for the paper's study are what the code does: the
Legendre normalisation and recurrence, the damped inverse of Ĵ (δ, its threshold, and that no
run of the study reaches it), the start pose's inverse kinematics, g, and the motor of each
joint. Each number is read from the pages' text (``docs/model/choices.md``, the results of
``docs/reproduction/index.md``) and compared with the code's behaviour."""

from __future__ import annotations

import inspect
import math
import re

import numpy as np
import pytest
from docs_text import NUMBER, choices_table, number, page, section, stated
from numpy.polynomial import legendre as numpy_legendre

import lcp_control as lc
from lcp_control.control.bases import LegendreBasis
from lcp_control.core.linalg import damped_solve
from lcp_control.experiment import scenarios
from lcp_control.model.motors import PRISMATIC_GEAR

ROWS = choices_table()


def row(name: str) -> str:
    assert name in ROWS, f"the docs' choices table has no row {name!r}; rows: {sorted(ROWS)}"
    return ROWS[name]


@pytest.fixture(scope="module")
def paper_runs() -> dict[str, scenarios.Run]:
    experiment = lc.Experiment()
    robot = lc.load_robot(experiment.robot.source)
    return {scenario: scenarios.build_run(experiment.with_scenario(scenario), robot=robot)
            for scenario in ("nominal", "uncertain")}


# --- the basis --------------------------------------------------------------------------------
def test_legendre_normalisation_is_the_documented_one(paper_runs):
    text = row("Legendre basis")
    assert "P_k(1) = 1" in text
    assert "(k+1) P_{k+1} = (2k+1) τ P_k − k P_{k−1}" in text
    basis = paper_runs["nominal"].controller.basis
    assert isinstance(basis, LegendreBasis)
    m = basis.terms
    t_end = basis.window[1]
    # P_k(1) = 1 at the window's end for every k (the orthonormal basis gives √((2k+1)/2))
    np.testing.assert_allclose(basis.table(np.array([t_end]))[0], np.ones(m), rtol=0, atol=1e-12)
    # and P_k at any τ is NumPy's Legendre series with coefficient 1 on P_k (an independent
    # evaluation, Clenshaw's), so the recurrence is Bonnet's
    times = np.linspace(basis.window[0], t_end, 37)
    tau = 2.0 * (times - basis.window[0]) / (t_end - basis.window[0]) - 1.0
    expected = np.stack([numpy_legendre.legval(tau, np.eye(m)[k]) for k in range(m)], axis=1)
    np.testing.assert_allclose(basis.table(times), expected, rtol=0, atol=1e-12)
    # ∫₋₁¹ P_k² dτ = 2/(2k+1): the normalisation the page names, not the orthonormal one
    nodes, weights = numpy_legendre.leggauss(m + 1)
    square = LegendreBasis(m, (-1.0, 1.0)).table(nodes) ** 2
    np.testing.assert_allclose(weights @ square, 2.0 / (2 * np.arange(m) + 1), rtol=1e-12)


# --- the inverse of Ĵ ---------------------------------------------------------------------------
def documented_inverse() -> tuple[float, float]:
    text = row("inverse of Ĵ in eq. (9)")
    return stated(text, "δ = {n} m"), stated(text, "σ_min(Ĵ) ≥ {n} m")


def test_damped_inverse_constants_are_the_documented_ones(paper_runs):
    delta, threshold = documented_inverse()
    defaults = inspect.signature(lc.NominalModel).parameters
    assert defaults["damping"].default == delta
    assert defaults["singular_threshold"].default == threshold
    for run in paper_runs.values():  # the study's laws get them
        described = run.controller.describe()
        assert described["inverse_damping"] == delta
        assert described["singular_threshold"] == threshold


def test_damped_inverse_switches_where_documented():
    """Through the compiled solver the laws call: Ĵ = diag(1, 1, s) is inverted exactly for
    s at the threshold and above, and damped, s w / (s² + δ²), just below it."""
    delta, threshold = documented_inverse()
    w = np.array([0.3, -0.2, 0.5])
    for s, damped in ((threshold * (1 + 1e-9), False), (threshold * (1 - 1e-9), True)):
        x, near = damped_solve(np.diag([1.0, 1.0, s]), w, delta, threshold)
        assert near is damped
        expected = w[2] * s / (s * s + delta * delta) if damped else w[2] / s
        assert x[2] == pytest.approx(expected, rel=1e-12)
        assert x[:2] == pytest.approx(w[:2] / (1 + delta * delta) if damped else w[:2],
                                      rel=1e-12)


def test_no_run_of_the_study_reaches_the_threshold(paper_runs):
    """The page's smallest σ_min(Ĵ) of the exact and the uncertain Ĵ over every step, to
    its printed digits, and no sample damped."""
    _, threshold = documented_inverse()
    text = row("inverse of Ĵ in eq. (9)")
    for scenario, label in (("nominal", "exact Ĵ"), ("uncertain", "Ĵ = 0.5 J")):
        run = paper_runs[scenario]
        result = run.simulate()
        sigma = min(np.linalg.svd(run.controller.nominal.jacobian(q), compute_uv=False)[-1]
                    for q in result.q)
        printed = stated(text, "{n} m (" + label)
        assert sigma == pytest.approx(printed, abs=5e-4)
        assert sigma > threshold
        assert not np.any(result.near_singular)


# --- the start pose -------------------------------------------------------------------------------
def test_start_pose_is_the_documented_inverse_kinematics(paper_runs):
    text = row("start")
    defaults = inspect.signature(lc.Robot.inverse_kinematics).parameters
    assert defaults["tolerance"].default == stated(text, "‖e‖ < {n} m")
    assert defaults["damping"].default == stated(text, "δ² = {n} m²")
    assert defaults["iterations"].default == stated(text, "after {n} iterations")
    guess = [number(v) for v in stated_vector(text, "from the guess q = ")]
    assert tuple(guess) == lc.Experiment().start.guess
    run = paper_runs["nominal"]
    q0 = run.q0
    np.testing.assert_allclose(q0, stated_vector_values(text, "q0 = "), atol=5e-5)
    # the tip at q0 is the path's start within the stated tolerance, on the elbow-up branch
    # the guess is on (q2 > 0), and the other branch reaches the same point
    start = run.trajectory.sample(np.array([0.0]))[0][0]
    assert np.linalg.norm(run.robot.tip_position(q0) - start) < defaults["tolerance"].default
    assert q0[1] > 0
    other, residual = run.robot.inverse_kinematics(start, np.array(guess) * [1, -1, 1])
    assert residual < 1e-9 and other[1] < 0
    np.testing.assert_allclose(other, stated_vector_values(text, "the other, "), atol=5e-5)


def stated_vector(text: str, before: str) -> list[str]:
    found = re.findall(re.escape(before) + r"\(([^)]*)\)", text)
    assert len(found) == 1, f"docs: expected one {before!r}(…) in the start row"
    values = [v.strip() for v in found[0].split(",")]
    assert all(re.fullmatch(NUMBER, v) for v in values), values
    return values


def stated_vector_values(text: str, before: str) -> np.ndarray:
    return np.array([number(v) for v in stated_vector(text, before)])


# --- gravity --------------------------------------------------------------------------------------
def test_gravity_is_the_documented_value(paper_runs):
    g = stated(row("gravity"), "g = {n} m/s²")
    for run in paper_runs.values():
        np.testing.assert_array_equal(run.plant.robot.model.gravity.linear, [0.0, 0.0, -g])
        np.testing.assert_array_equal(run.controller.nominal.spec["gravity"], [0.0, 0.0, -g])


# --- the motors -----------------------------------------------------------------------------------
def test_every_joint_has_the_documented_motor(paper_runs):
    text = row("motors")
    expected = {"resistance": stated(text, "R = {n} Ω"),
                "inductance": 1e-3 * stated(text, "L = {n} mH"),
                "k_b": stated(text, "K_b = {n} V·s/rad"),
                "rotor_inertia": stated(text, "J_m = {n} kg·m²"),
                "damping": stated(text, "B_m = {n} N·m·s/rad"),
                "v_max": stated(text, "{n} V on every joint")}
    revolute_gear = stated(text, "revolute joints through r = {n}")
    lead = stated(row("prismatic gear"), "ball screw {n} mm/turn") * 1e-3
    for run in paper_runs.values():
        motors = run.plant.motors
        assert len(motors) == 3
        for field, value in expected.items():
            np.testing.assert_array_equal(getattr(motors, field), np.full(3, value))
        np.testing.assert_array_equal(motors.gear, [revolute_gear, revolute_gear, PRISMATIC_GEAR])
        assert PRISMATIC_GEAR == pytest.approx(lead / (2 * math.pi), rel=1e-15)
        np.testing.assert_array_equal(run.robot.prismatic, [False, False, True])


# --- the ratios of the robust term ----------------------------------------------------------------
def test_robust_term_ratios_are_what_the_results_page_says_they_compare(paper_runs):
    """"‖u_r‖ never exceeds 0.042 V …, 3.7 % of η̂'s peak of 1.14 V, and at every instant it is
    at most 7.0 % of that instant's η̂": the first against max |η̂|, the second the largest
    ‖u_r(t)‖/|η̂(t)|, from the nominal run's own samples."""
    body = " ".join(section("Results (SCARA)", page("reproduction/index.md")).split())
    result = paper_runs["nominal"].simulate()
    peak_robust, peak_bound = np.max(result.robust_voltage), np.max(np.abs(result.bound))
    assert peak_robust == pytest.approx(stated(body, "‖u_r‖ never exceeds {n} V"), abs=5e-4)
    assert peak_bound == pytest.approx(stated(body, "of η̂'s peak of {n} V"), abs=5e-3)
    assert 100 * peak_robust / peak_bound == pytest.approx(
        stated(body, "{n} % of η̂'s peak"), abs=0.05)
    same_instant = np.max(result.robust_voltage / np.abs(result.bound))
    assert 100 * same_instant == pytest.approx(
        stated(body, "at most {n} % of that instant's η̂"), abs=0.05)
    assert same_instant == pytest.approx(result.summary()["max_robust_to_bound_ratio"])

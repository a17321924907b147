"""Kinematics and rigid-body dynamics against independent computations."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
from conftest import random_configuration

import lcp_control as lc
from lcp_control.model.robot import scara_urdf


def test_jacobian_matches_finite_differences_of_tip_position(scara, rng):
    for _ in range(5):
        q = random_configuration(scara, rng)
        jac = scara.task_jacobian(q)
        h = 1e-6
        fd = np.column_stack([
            (scara.tip_position(q + h * e) - scara.tip_position(q - h * e)) / (2 * h)
            for e in np.eye(scara.nv)
        ])
        np.testing.assert_allclose(jac, fd, atol=1e-8)


def test_scara_forward_kinematics_closed_form(scara, rng):
    # x = a1 cos q1 + a2 cos(q1+q2), y = a1 sin q1 + a2 sin(q1+q2), z = h - q3 (axis points down)
    a1, a2, h = 0.4, 0.3, 0.6 + 0.045 - 0.175
    for _ in range(5):
        q = random_configuration(scara, rng)
        expected = [a1 * np.cos(q[0]) + a2 * np.cos(q[0] + q[1]),
                    a1 * np.sin(q[0]) + a2 * np.sin(q[0] + q[1]), h - q[2]]
        np.testing.assert_allclose(scara.tip_position(q), expected, atol=1e-12)


def test_aba_agrees_with_crba_solve(scara_plant, rng):
    plant = scara_plant
    for _ in range(5):
        q = random_configuration(plant.robot, rng)
        v, tau = rng.normal(size=plant.nv), rng.normal(size=plant.nv)
        mass = pin.crba(plant.model, plant.data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T
        bias = pin.rnea(plant.model, plant.data, q, v, np.zeros(plant.nv))
        expected = np.linalg.solve(mass, tau - bias)
        np.testing.assert_allclose(
            pin.aba(plant.model, plant.data, q, v, tau), expected, rtol=1e-9, atol=1e-9
        )


def test_plant_mass_matrix_adds_reflected_rotor_inertia(scara, scara_plant, scara_motors, rng):
    q = random_configuration(scara, rng)
    rigid = scara.mass_matrix(q)
    mass = pin.crba(scara_plant.model, scara_plant.data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    expected = rigid + np.diag(scara_motors.rotor_inertia / scara_motors.gear**2)
    np.testing.assert_allclose(mass, expected, rtol=1e-12)


def _primitive_inertia(geometry: ET.Element, mass: float) -> np.ndarray:
    box = geometry.find("box")
    if box is not None:
        x, y, z = (float(s) for s in box.get("size").split())
        return mass / 12 * np.array([y * y + z * z, x * x + z * z, x * x + y * y])
    cyl = geometry.find("cylinder")
    r, h = float(cyl.get("radius")), float(cyl.get("length"))
    return np.array([mass / 12 * (3 * r * r + h * h)] * 2 + [mass * r * r / 2])


def test_scara_inertias_are_those_of_the_drawn_primitives():
    densities = {"link1": 2700.0, "link2": 2700.0, "quill": 7850.0}
    root = ET.parse(scara_urdf()).getroot()
    for link in root.findall("link"):
        if link.get("name") not in densities:
            continue
        geometry = link.find("visual/geometry")
        mass = float(link.find("inertial/mass").get("value"))
        box, cyl = geometry.find("box"), geometry.find("cylinder")
        if box is not None:
            volume = np.prod([float(s) for s in box.get("size").split()])
        else:
            volume = np.pi * float(cyl.get("radius")) ** 2 * float(cyl.get("length"))
        assert mass == pytest.approx(densities[link.get("name")] * volume, rel=1e-6)
        inertia = link.find("inertial/inertia")
        diag = [float(inertia.get(k)) for k in ("ixx", "iyy", "izz")]
        np.testing.assert_allclose(diag, _primitive_inertia(geometry, mass), rtol=1e-6)
        # centre of mass at the centre of the drawn shape
        assert link.find("inertial/origin").get("xyz") == link.find("visual/origin").get("xyz")


def test_inverse_kinematics_reaches_and_reports_unreachable(scara):
    target = np.array([0.45, 0.25, 0.37])
    q, residual = scara.inverse_kinematics(target, np.array([0.3, 1.2, 0.1]))
    assert residual < 1e-9
    np.testing.assert_allclose(scara.tip_position(q), target, atol=1e-9)
    _, residual = scara.inverse_kinematics(np.array([1.0, 0.0, 0.37]))
    assert residual == pytest.approx(0.3, abs=1e-3)  # reach is 0.7 m


def test_unknown_tip_frame_lists_available_frames():
    with pytest.raises(lc.FrameNotFoundError, match=r"Frame 'gripper' does not exist.*'tool'"):
        lc.load_robot("scara", tip="gripper")

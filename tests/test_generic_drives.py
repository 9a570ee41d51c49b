"""flexjoint.model.generic_drives: the one rule for an arm without drives."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import flexjoint as fj
from flexjoint.model.generic_drives import GENERIC, SPRING_FRACTION, generic_drives, reference_pose
from flexjoint.model.robot import default_drive


def _spring_omega(drive: fj.JointDrive, link_inertia: float) -> float:
    assert drive.stiffness is not None
    return math.sqrt(drive.stiffness * (1 / link_inertia + 1 / drive.inertia))


@pytest.mark.parametrize("period", [1e-3, 5e-4, 4e-3])
def test_every_spring_mode_below_the_nyquist_rate(period):
    robot = fj.load_example_robot("so100")  # light wrist links: 5000 N m/rad rings at kHz
    drives, notes = generic_drives(robot.model, period)
    M = np.diag(pin.crba(robot.model, robot.model.createData(), reference_pose(robot.model)))
    for i, note in enumerate(notes):
        omega = _spring_omega(drives[note.joint], M[i])
        assert omega <= SPRING_FRACTION * math.pi / period * (1 + 1e-9)
        assert note.spring_hz == pytest.approx(omega / (2 * math.pi))
        # only lowered where the generic spring is too stiff, and then exactly to the bound
        generic = _spring_omega(GENERIC, M[i])
        assert note.scaled == (generic > SPRING_FRACTION * math.pi / period)
        if note.scaled:
            assert omega == pytest.approx(SPRING_FRACTION * math.pi / period)
        else:
            assert drives[note.joint] == default_drive()
    assert any(n.scaled for n in notes)


def test_gravity_deflection_is_reported():
    robot = fj.load_example_robot("ur5")
    _, notes = generic_drives(robot.model)
    shoulder = next(n for n in notes if n.joint == "shoulder_lift_joint")
    g = np.abs(
        pin.computeGeneralizedGravity(
            robot.model, robot.model.createData(), reference_pose(robot.model)
        )
    )
    assert shoulder.deflection >= g[1] / 5000.0 > 0


def test_bad_period():
    robot = fj.load_example_robot("ur5")
    with pytest.raises(fj.DriveError, match="period must be finite and > 0.*-1"):
        generic_drives(robot.model, -1)


def test_a_joint_that_moves_no_inertia_is_named():
    # a link with no mass on the last joint: its spring mode has no bound (M_ii = 0)
    model = pin.Model()
    j1 = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "shoulder")
    body = pin.Inertia(1.0, np.array([0.2, 0.0, 0.0]), np.eye(3) * 1e-2)
    model.appendBodyToJoint(j1, body, pin.SE3.Identity())
    offset = pin.SE3(np.eye(3), np.array([0.4, 0.0, 0.0]))
    j2 = model.addJoint(j1, pin.JointModelRZ(), offset, "wrist")
    model.appendBodyToJoint(j2, pin.Inertia.Zero(), pin.SE3.Identity())
    with pytest.raises(fj.DriveError, match=r"joint 'wrist' moves no inertia.*lock the joint"):
        generic_drives(model, 1e-3)

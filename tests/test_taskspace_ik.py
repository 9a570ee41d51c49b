"""task_space_reference against forward kinematics: Panda, UR5 and a hand-written planar arm.

The reference's tool point, by Pinocchio's forward kinematics of
``q_d = [q_d^1; sigma(q_d^1)]`` (not of the IK samples), lies on the path and on
the surface to 1e-9 at the sample times; between them (10 points per sample
interval) the measured error is ~1e-12 m on these paths, asserted below 1e-9.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import SLOW_ON_PYTHON

import flexjoint as fj
from flexjoint.benchmarking.cases import ARMS
from flexjoint.scenarios.table import frame_position, table_under

#: A 3-link planar arm in the xz-plane (joints about y), links 0.3, 0.25, 0.2 m along x.
PLANAR_URDF = """<robot name="planar3">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.15 0 0"/><mass value="1.0"/>
    <inertia ixx="1e-3" iyy="8e-3" izz="8e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.125 0 0"/><mass value="0.8"/>
    <inertia ixx="1e-3" iyy="5e-3" izz="5e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
    <inertia ixx="1e-3" iyy="2e-3" izz="2e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.25 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <joint name="tool" type="fixed"><parent link="l3"/><child link="tip"/>
    <origin xyz="0.2 0 0"/></joint>
</robot>"""
PLANAR_Q = np.array([0.4, -0.9, -0.6])
TOL = 1e-9


def _sigma_backend(backend: str) -> str:
    """The system's sigma backend for conftest's backend ("native" -> the kernel where it can)."""
    return "auto" if backend == "native" else backend


def planar_system(backend: str = "auto") -> tuple[fj.ConstrainedRobot, np.ndarray]:
    robot = fj.load_urdf(PLANAR_URDF, default_drives=True)
    plane, p = table_under(robot, "tip", PLANAR_Q)
    return fj.ConstrainedRobot(robot, plane, q_ref=PLANAR_Q, backend=_sigma_backend(backend)), p


def arm_system(arm: str, backend: str = "auto") -> tuple[fj.ConstrainedRobot, np.ndarray, str]:
    frame, q = ARMS[arm]
    robot = fj.load_example_robot(arm)
    plane, p = table_under(robot, frame, np.array(q))
    system = fj.ConstrainedRobot(robot, plane, q_ref=np.array(q), backend=_sigma_backend(backend))
    return system, p, frame


def rotations(ref: fj.taskspace.TaskSpaceReference, times: np.ndarray) -> list[np.ndarray]:
    robot = ref.system.robot
    data = robot.model.createData()
    fid = robot.frame_id(ref.frame)
    out = []
    for q in ref.full_configurations(times):
        pin.framesForwardKinematics(robot.model, data, q)
        out.append(np.array(data.oMf[fid].rotation))
    ref.reset()
    return out


def check_on_path(ref: fj.taskspace.TaskSpaceReference) -> dict[str, float]:
    """Tool point vs path and surface at the samples and between them; the errors [m]."""
    surface = ref.system.constraints[0]
    fine = np.linspace(0.0, ref.path.duration, 10 * (len(ref.times) - 1) + 1)
    errors = {}
    for name, times in (("samples", ref.times), ("between", fine)):
        X = ref.tool_positions(times)
        errors[name] = float(np.max(np.linalg.norm(X - ref.path.positions(times), axis=1)))
        phi = max(abs(float(surface.residual(x)[0])) for x in X)
        assert phi < TOL, (name, phi)
        assert errors[name] < TOL, (name, errors[name], ref.path)
    return errors


@pytest.mark.parametrize("arm", ["panda", "ur5"])
def test_arms_trace_a_circle_and_a_line_with_orientation_held(arm: str, backend: str) -> None:
    system, p, frame = arm_system(arm, backend)
    q0 = np.array(ARMS[arm][1])
    paths = [
        fj.CirclePath(p + [0.03, 0.0, 0.0], 0.03, start_angle=np.pi, duration=2.0),
        fj.LinePath(p, p + [0.04, -0.03, 0.0], speed=0.05),
    ]
    for path in paths:
        ref = fj.task_space_reference(system, path, 10.0, q_start=q0, rate=100.0)
        assert isinstance(ref, fj.ConstrainedReference) and ref.frame == frame
        assert ref.path is path and ref.q_samples.shape == (len(ref.times), system.n)
        check_on_path(ref)
        R0 = rotations(ref, np.array([0.0]))[0]
        for R in rotations(ref, ref.times):
            assert np.max(np.abs(pin.log3(R @ R0.T))) < TOL
        assert np.array_equal(ref.force(0.7), [10.0])


def test_panda_redundancy_stays_near_q_start() -> None:
    """The secondary objective: no self-motion drift away from q_start along the path."""
    system, p, _ = arm_system("panda")
    q0 = np.array(ARMS["panda"][1])
    path = fj.CirclePath(p + [0.03, 0.0, 0.0], 0.03, start_angle=np.pi, turns=2.0, duration=4.0)
    ref = fj.task_space_reference(system, path, 10.0, q_start=q0, rate=50.0)
    # after whole turns the tool is back where it started, and so is the arm
    np.testing.assert_allclose(ref.q_samples[-1], ref.q_samples[0], atol=1e-9)
    half = len(ref.times) // 2  # after one turn
    np.testing.assert_allclose(ref.q_samples[half], ref.q_samples[0], atol=1e-9)


@SLOW_ON_PYTHON
def test_planar_arm_free_and_held_orientation(backend: str) -> None:
    system, p = planar_system(backend)
    path = fj.LinePath(p, p + [0.04, 0.0, 0.0], duration=1.0)
    free = fj.task_space_reference(system, path, 5.0, orientation="free", q_start=PLANAR_Q)
    check_on_path(free)
    held = fj.task_space_reference(system, path, 5.0, q_start=PLANAR_Q)
    check_on_path(held)
    waypoints = p + np.array([[0, 0, 0], [0.01, 0, 0], [0.025, 0, 0], [0.04, 0, 0]])
    check_on_path(
        fj.task_space_reference(
            system, fj.taskspace.WaypointPath(waypoints, speed=0.05), q_start=PLANAR_Q
        )
    )
    R0 = rotations(held, np.array([0.0]))[0]
    for R in rotations(held, held.times):
        assert np.max(np.abs(pin.log3(R @ R0.T))) < TOL
    # "free" let the hand turn (3 joints, 2 position directions: the posture decides)
    turned = [np.max(np.abs(pin.log3(R @ R0.T))) for R in rotations(free, free.times)]
    assert max(turned) > 1e-3
    # a given orientation (a callable t -> R, rest to rest like the path): 0.1 rad about y
    angle = fj.Polynomial([0.0], [0.1], 1.0, order=9)

    def tilt(t: float) -> np.ndarray:
        return R0 @ pin.utils.rotate("y", float(angle.evaluate(t)[0, 0]))

    tilted = fj.task_space_reference(system, path, 5.0, orientation=tilt, q_start=PLANAR_Q)
    check_on_path(tilted)
    for t, R in zip(tilted.times, rotations(tilted, tilted.times), strict=True):
        assert np.max(np.abs(pin.log3(R @ tilt(t).T))) < TOL


def test_joint_reference_is_c4_across_knots() -> None:
    """4th derivative continuous at every knot; derivatives 1..4 vanish at both ends."""
    system, p, _ = arm_system("ur5")
    path = fj.CirclePath(p + [0.03, 0, 0], 0.03, start_angle=np.pi, duration=1.0)
    ref = fj.task_space_reference(system, path, 10.0, q_start=np.array(ARMS["ur5"][1]))
    spline = ref.trajectory
    breaks, taylor = spline.pieces()
    h = 1e-7
    d5 = np.max(np.abs(taylor[:, 5:, :]))  # bounds |q^(5)| over a piece's start
    for i, b in enumerate(breaks[1:], start=1):
        left, right = spline.evaluate(b - h)[4], spline.evaluate(b + h)[4]
        # a jump of the 4th derivative would stay O(1) as h -> 0; continuity leaves O(h q^(5))
        assert np.max(np.abs(right - left)) <= 4 * h * max(d5, 1.0), i
    # the 4th-derivative row is the finite difference of the 3rd, across knots too
    for b in breaks[5:-5:7]:
        fd = (spline.evaluate(b + 1e-5)[3] - spline.evaluate(b - 1e-5)[3]) / 2e-5
        np.testing.assert_allclose(fd, spline.evaluate(b)[4], rtol=1e-4, atol=1e-6 * d5)
    for t in (0.0, 1.0):
        inside = spline.evaluate(t + (h if t == 0.0 else -h))
        # derivatives 1..4 -> 0 at the ends: O(h^(5-k)) for the k-th
        assert np.max(np.abs(inside[1:4])) < 1e-5
        assert np.max(np.abs(inside[4])) <= 2 * h * max(d5, 1.0)
        np.testing.assert_array_equal(spline.evaluate(t - h if t == 0.0 else t + h)[1:], 0.0)


def test_refused_off_the_surface() -> None:
    system, p, _ = arm_system("ur5")
    above = fj.CirclePath(p + [0.03, 0, 0.01], 0.03, start_angle=np.pi, duration=1.0)
    with pytest.raises(
        fj.controllers.TrajectoryError, match=r"leaves the surface at t = 0\.0000 s: point"
    ):
        fj.task_space_reference(system, above, 10.0)
    tilted = fj.CirclePath(
        p + [0.03, 0, 0], 0.03, normal=(0, 1, 1), start_angle=np.pi, duration=1.0
    )
    with pytest.raises(
        fj.controllers.TrajectoryError, match=r"leaves the surface at t = 0\.0\d+ s"
    ) as info:
        fj.task_space_reference(system, tilted, 10.0)
    assert "Phi = " in str(info.value) and "put the path on the constraint" in str(info.value)


def test_refused_out_of_reach() -> None:
    system, p, _ = arm_system("ur5")
    far = fj.LinePath(p, p + [2.0, 0.0, 0.0], duration=2.0)
    with pytest.raises(
        fj.system.UnreachableConstraintError, match=r"cannot reach the path at t = "
    ) as e:
        fj.task_space_reference(system, far, 10.0, q_start=np.array(ARMS["ur5"][1]), rate=50.0)
    message = str(e.value)
    t = float(message.split("t = ")[1].split(" s")[0])
    assert 0.0 < t < 2.0 and "point [" in message
    point = np.array([float(x) for x in message.split("point [")[1].split("]")[0].split(",")])
    np.testing.assert_allclose(point, far.position(t), atol=2e-4)  # the point named is the path's


def test_refused_at_a_singularity() -> None:
    """The planar arm, hand held: the path ends where links 1 and 2 stretch out straight."""
    system, p = planar_system()
    robot = system.robot
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, PLANAR_Q)
    shoulder = np.array(data.oMi[1].translation)
    hand = np.array(data.oMf[robot.frame_id("tip")].rotation) @ [0.2, 0.0, 0.0]
    wrist_z = p[2] - hand[2] - shoulder[2]
    reach = 0.3 + 0.25
    x_end = shoulder[0] + np.sqrt(reach**2 - wrist_z**2) + hand[0]
    path = fj.LinePath(p, [x_end, p[1], p[2]], duration=1.0)
    with pytest.raises(fj.controllers.TrajectoryError, match=r"meets a singularity at t = ") as e:
        fj.task_space_reference(system, path, 5.0, q_start=PLANAR_Q)
    message = str(e.value)
    t = float(message.split("t = ")[1].split(" s")[0])
    assert 0.5 < t <= 1.0 and "point [" in message and "singular_tol" in message


def test_bad_arguments_are_named() -> None:
    system, p, _ = arm_system("ur5")
    line = fj.LinePath(p, p + [0.01, 0, 0], duration=0.5)
    with pytest.raises(fj.controllers.TrajectoryError, match="orientation must be"):
        fj.task_space_reference(system, line, orientation="level")
    with pytest.raises(fj.controllers.TrajectoryError, match="rotation matrix"):
        fj.task_space_reference(system, line, orientation=np.ones((3, 3)))
    with pytest.raises(fj.controllers.TrajectoryError, match="path must be"):
        fj.task_space_reference(system, [p, p])  # type: ignore[arg-type]
    with pytest.raises(fj.controllers.TrajectoryError, match=r"rate must be finite and > 0 \[Hz\]"):
        fj.task_space_reference(system, line, rate=0.0)
    with pytest.raises(fj.RobotModelError, match="q_start"):
        fj.task_space_reference(system, line, q_start=np.zeros(2))
    free_robot = fj.ConstrainedRobot(fj.load_example_robot("ur5"), [])
    with pytest.raises(fj.controllers.TrajectoryError, match="no constraint: pass frame="):
        fj.task_space_reference(free_robot, line)
    frame = ARMS["ur5"][0]
    point = frame_position(system.robot, frame, np.array(ARMS["ur5"][1]))
    assert np.allclose(point, p)

"""Continuous joints: the same dynamics as their revolute twins, on both backends.

A URDF ``continuous`` joint is Pinocchio's unbounded revolute joint (q = (cos, sin));
flexjoint rebuilds it as a revolute joint without a limit (q = the angle). The twins
compared here differ only in the joint type, so every quantity must agree to rounding;
the references are Pinocchio's own unbounded model (at (cos, sin) of the same angles)
and the revolute URDF.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import flexjoint as fj
from flexjoint.model.joints import continuous_joints, revolute_model
from flexjoint.model.loading import load_example_robot, load_urdf

DRIVE = fj.JointDrive(inertia=0.02, damping=0.0, stiffness=800.0)


def three_link_urdf(continuous: bool) -> str:
    """A 3-link arm; joint j2 (about z) and j3 (about a tilted axis) continuous or revolute."""
    kind = "continuous" if continuous else "revolute"
    limit = "" if continuous else '<limit lower="-1000" upper="1000" effort="50" velocity="10"/>'

    def link(name: str, mass: float, length: float) -> str:
        return (
            f'<link name="{name}"><inertial><origin xyz="{length / 2} 0 0"/>'
            f'<mass value="{mass}"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="{0.01 * mass}" '
            f'iyz="0" izz="{0.01 * mass}"/></inertial></link>'
        )

    return f"""<robot name="three_{kind}">
  <link name="base"/>
  {link("l1", 2.0, 0.4)}{link("l2", 1.5, 0.3)}{link("l3", 0.8, 0.2)}
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="50" velocity="10"/></joint>
  <joint name="j2" type="{kind}"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.4 0 0" rpy="0.1 0 0.2"/><axis xyz="0 0 1"/>{limit}</joint>
  <joint name="j3" type="{kind}"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.3 0 0"/><axis xyz="0.6 0 0.8"/>{limit}</joint>
  <joint name="tool_joint" type="fixed"><parent link="l3"/><child link="tool"/>
    <origin xyz="0.2 0 0"/></joint>
</robot>"""


def twins(name: str) -> tuple[fj.FlexibleJointRobot, fj.FlexibleJointRobot]:
    """(continuous, revolute) robots with the same drives."""
    if name == "double_pendulum":
        cont = load_example_robot("double_pendulum_continuous", DRIVE)
        rev = load_example_robot("double_pendulum", DRIVE)
    else:
        cont = load_urdf(three_link_urdf(True), DRIVE)
        rev = load_urdf(three_link_urdf(False), DRIVE)
    return cont, rev


def _cos_sin(model: pin.Model, angles: np.ndarray) -> np.ndarray:
    """The configuration of Pinocchio's own model (unbounded joints as cos, sin) at ``angles``."""
    q: list[float] = []
    for j in range(1, model.njoints):
        a = angles[model.joints[j].idx_v]
        q.extend([np.cos(a), np.sin(a)] if model.joints[j].nq == 2 else [a])
    return np.array(q)


@pytest.mark.parametrize("name", ["double_pendulum", "three_link"])
def test_dynamics_equal_the_revolute_twin_and_pinocchios_unbounded_joint(name) -> None:
    cont, rev = twins(name)
    assert cont.n == rev.n and cont.joint_names == rev.joint_names
    assert cont.model.nq == cont.n  # one coordinate per joint: the angle
    assert not continuous_joints(cont.model)
    source = fj.model.loading.example_robot_urdf("double_pendulum_continuous")[0].read_text()
    original = pin.buildModelFromXML(source if name == "double_pendulum" else three_link_urdf(True))
    assert len(continuous_joints(original)) == 2 and original.nq == cont.n + 2
    data = original.createData()
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(-7.0, 7.0, cont.n)  # beyond +-2 pi: no limit, no wrap
        v = rng.uniform(-2.0, 2.0, cont.n)
        for a, b in ((cont, rev),):
            np.testing.assert_allclose(a.mass_matrix(q), b.mass_matrix(q), rtol=0, atol=1e-14)
            np.testing.assert_allclose(
                a.coriolis_matrix(q, v), b.coriolis_matrix(q, v), rtol=0, atol=1e-14
            )
            np.testing.assert_allclose(a.gravity(q), b.gravity(q), rtol=0, atol=1e-13)
        qo = _cos_sin(original, q)
        np.testing.assert_allclose(
            cont.mass_matrix(q), pin.crba(original, data, qo), rtol=0, atol=1e-14
        )
        np.testing.assert_allclose(
            cont.gravity(q), pin.computeGeneralizedGravity(original, data, qo), rtol=0, atol=1e-13
        )
        pin.framesForwardKinematics(original, data, qo)
        cdata = cont.model.createData()
        pin.framesForwardKinematics(cont.model, cdata, q)
        assert [f.name for f in cont.model.frames] == [f.name for f in original.frames]
        for i in range(len(original.frames)):
            np.testing.assert_allclose(
                cdata.oMf[i].homogeneous, data.oMf[i].homogeneous, rtol=0, atol=1e-14
            )


@pytest.mark.parametrize("name", ["double_pendulum", "three_link"])
def test_free_motion_equals_the_revolute_twin(name, backend) -> None:
    """0.5 s of free, undamped motion from the same state gives the same states."""
    cont, rev = twins(name)
    out = []
    for robot in (cont, rev):
        plant = fj.Plant(fj.ConstrainedRobot(robot, []), backend=backend)
        assert plant.backend == backend
        q0 = np.linspace(0.4, -0.9, robot.n)
        x = plant.state(q0, np.linspace(1.0, -0.5, robot.n))
        x[2 * robot.n : 3 * robot.n] += 0.02  # spring deflection
        out.append(plant.advance(x, np.zeros(robot.n), 0.5, max_step=1e-4))
    assert np.ptp(out[0][: cont.n] - np.linspace(0.4, -0.9, cont.n)) > 0.05  # it moved
    np.testing.assert_allclose(out[0], out[1], rtol=0, atol=1e-10)


#: A bent Kinova posture whose end effector is well clear of the base.
KINOVA_Q0 = np.array([0.0, 2.9, 1.3, -2.07, 1.4, 0.0])


def kinova_on_a_table(backend: str) -> tuple[fj.ConstrainedRobot, fj.Plant]:
    """Kinova (3 continuous joints) with its end effector on a table at :data:`KINOVA_Q0`."""
    kinova = load_example_robot("kinova")
    table, _ = fj.table_under(kinova, "j2s6s200_end_effector", KINOVA_Q0)
    system = fj.ConstrainedRobot(kinova, table, q_ref=KINOVA_Q0)
    return system, fj.Plant(system, backend=backend)


def test_kinova_loads_with_angles_and_runs_on_a_plane(backend) -> None:
    system, plant = kinova_on_a_table(backend)
    kinova, q0 = system.robot, KINOVA_Q0
    assert kinova.n == kinova.model.nq == 6
    kinds = [kinova.model.joints[j].shortname() for j in range(1, 7)]
    assert kinds[0] == kinds[3] == kinds[5] == "JointModelRZ"  # were RUBZ (continuous)
    assert np.all(kinova.model.upperPositionLimit[[0, 3, 5]] > 1e300)  # no limit
    assert plant.backend == backend
    x = plant.advance(plant.state(q0), np.zeros(6), 0.05, max_step=1e-4)
    assert np.all(np.isfinite(x)) and np.max(np.abs(plant.psi(x[:6]))) < 1e-6


def test_lock_configuration_takes_angles_of_continuous_joints() -> None:
    """Locking a continuous joint at an angle: the same as locking its revolute twin there."""
    q_lock = np.array([0.3, 1.1, -0.4])
    cont = load_urdf(three_link_urdf(True), DRIVE, locked_joints=["j3"], lock_configuration=q_lock)
    rev = load_urdf(three_link_urdf(False), DRIVE, locked_joints=["j3"], lock_configuration=q_lock)
    assert cont.joint_names == ("j1", "j2")
    q = np.array([0.2, -0.6])
    np.testing.assert_allclose(cont.mass_matrix(q), rev.mass_matrix(q), rtol=0, atol=1e-14)
    np.testing.assert_allclose(cont.gravity(q), rev.gravity(q), rtol=0, atol=1e-13)
    with pytest.raises(fj.RobotModelError, match=r"shape \(3,\)"):
        load_urdf(three_link_urdf(True), DRIVE, locked_joints=["j3"], lock_configuration=np.ones(5))


def test_a_robot_built_from_a_pinocchio_model_with_continuous_joints() -> None:
    """FlexibleJointRobot converts too (it copies the model; the given one is unchanged)."""
    original = pin.buildModelFromXML(three_link_urdf(True))
    robot = fj.FlexibleJointRobot(original, fj.Drives.uniform(["j1", "j2", "j3"], DRIVE))
    assert robot.n == robot.model.nq == 3 and original.nq == 5
    assert revolute_model(robot.model).nq == 3  # nothing left to convert


def test_other_multi_dof_joints_are_refused_with_the_fix() -> None:
    model = pin.Model()
    jid = model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    model.appendBodyToJoint(jid, pin.Inertia.Random(), pin.SE3.Identity())
    with pytest.raises(fj.RobotModelError, match="'ball'.*lock it"):
        fj.FlexibleJointRobot(model, fj.Drives.uniform(["ball"], DRIVE))


@pytest.fixture(scope="module")
def kinova_runs() -> dict[str, object]:
    """Kinova (3 continuous joints) pressing 10 N on a plane while its free joints move 0.05 rad."""
    from flexjoint.controllers.gains import Gains
    from flexjoint.controllers.recipe import two_stage

    logs = {}
    for backend in ("python", "native"):
        if backend == "native" and not fj.native.available():
            continue
        system, plant = kinova_on_a_table(backend)
        q0 = KINOVA_Q0
        free = list(system.independent)
        path = fj.Polynomial(list(q0[free]), list(q0[free] + 0.05), 1.0)
        reference = fj.ConstrainedReference(system, path, 10.0, q_guess=q0)
        gains = Gains.make(6, 1, K_lD=0.5, Lambda_l=10.0, k_I=5.0, K_tD=0.002, Lambda_t=30.0)
        controller = two_stage(system, reference, gains, backend=backend)
        log = fj.simulate(plant, controller, plant.state(q0), 2.0, progress=False)
        logs[backend] = (plant.backend, controller.backend, log)
    return logs


@pytest.mark.slow  # kinova_runs: 2 s of Kinova on each backend
def test_kinova_tracks_on_a_plane_alike_on_both_backends(kinova_runs, backend) -> None:
    from flexjoint.analysis.metrics import run_metrics

    plant_backend, controller_backend, log = kinova_runs[backend]
    assert plant_backend == controller_backend == backend
    m = run_metrics(log, settle=1.5)
    assert m.status == "stable", m.reason
    assert m.max_tracking_error < 1e-3 and m.max_force_error < 0.1  # 1 % of 10 N
    if backend == "native":
        python = kinova_runs["python"][2]
        np.testing.assert_allclose(log.q, python.q, rtol=0, atol=1e-8)
        np.testing.assert_allclose(log.lam, python.lam, rtol=0, atol=1e-6)

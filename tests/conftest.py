"""Shared fixtures: the backend, the IRIS arm on its circle, Panda (fingers locked) and UR5.

Every robot loads offline (the IRIS files ship with flexjoint; Panda and UR5
come from ``example-robot-data``). A test that takes the ``backend`` fixture runs
once on the Python path and once on the compiled kernels.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

# The editable install maps ``flexjoint`` through a finder that Python's path
# finder can shadow with a namespace package when the repository root is not on
# sys.path (``pytest`` run as a console script). Put the source tree first.
ROOT = str(Path(__file__).resolve().parents[1])
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

import flexjoint as fj  # noqa: E402

# docs/iris.md: the IRIS arm and its circle (independent of the code under test)
L1 = 0.18245341614906832  # a3 / a5 [m]
L2 = 0.2  # joint 2 to the tool point [m]
Q2_STAR = np.pi / 3  # elbow angle on the circle [rad]
IRIS_RADIUS = 0.3313305483867716  # sqrt(l1^2 + l2^2 + 2 l1 l2 cos q2*) [m]
PANDA_Q0 = np.array([0.1, -0.6, 0.2, -2.2, 0.1, 1.7, 0.6])
UR5_Q0 = np.array([0.3, -1.2, 1.4, -1.6, -1.4, 0.4])


@pytest.fixture(scope="session")
def iris() -> fj.FlexibleJointRobot:
    """The IRIS arm with the paper's drives (``gamma (gamma + 1) J_m``)."""
    return fj.load_iris()


@pytest.fixture(scope="session")
def iris_system(iris: fj.FlexibleJointRobot) -> fj.ConstrainedRobot:
    """IRIS with its tool on its circle (docs/iris.md), ``q^1 = q1``."""
    return fj.ConstrainedRobot(
        iris, fj.Sphere("tool", center=(0.0, 0.0, 0.0), radius=IRIS_RADIUS), independent=["joint1"]
    )


@pytest.fixture(scope="session")
def panda() -> fj.FlexibleJointRobot:
    """Panda with both finger joints locked (7 joints, generic drives)."""
    return fj.load_example_robot("panda")


@pytest.fixture(scope="session")
def ur5() -> fj.FlexibleJointRobot:
    """UR5 (6 joints, generic drives)."""
    return fj.load_example_robot("ur5")


def point(robot: fj.FlexibleJointRobot, frame: str, q: np.ndarray) -> np.ndarray:
    """World position of a frame origin, computed here with Pinocchio directly."""
    import pinocchio as pin

    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return np.array(data.oMf[robot.model.getFrameId(frame)].translation)


def zero_damping(robot: fj.FlexibleJointRobot) -> fj.FlexibleJointRobot:
    """A copy of ``robot`` without damping: none on the rotors, no URDF link friction."""
    drives = fj.Drives(
        tuple((name, fj.JointDrive(d.inertia, 0.0, d.stiffness)) for name, d in robot.drives.joints)
    )
    return robot.with_drives(drives).with_urdf_friction(False)


def require_native() -> None:
    """Skip (with the reason) when the compiled kernels are not built; fail under CI=true."""
    from flexjoint import native

    if not native.available():
        reason = f"flexjoint's native kernels are not built: {native.unavailable_reason()}"
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(reason)
        pytest.skip(reason)


#: The values of the ``backend`` fixture.
BACKENDS = ("python", "native")


@pytest.fixture(scope="session", params=BACKENDS)
def backend(request: pytest.FixtureRequest) -> str:
    """``"python"`` or ``"native"``: pass it as ``backend=`` and check it is what ran.

    The native run skips with the reason where the kernels did not build, and fails
    under ``CI=true`` (:func:`require_native`).
    """
    if request.param == "native":
        require_native()
    return str(request.param)

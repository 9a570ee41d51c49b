"""Shared fixtures: the backend, the IRIS arm on its circle, Panda (fingers locked) and UR5.

Every robot loads offline (the IRIS files ship with flexjoint; Panda and UR5
come from ``example-robot-data``). A test that takes the ``backend`` fixture runs
once on the Python path and once on the compiled kernels.
"""

from __future__ import annotations

import functools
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


#: ``backend`` on both values with the Python run in the slow tier (README, Tests):
#: for tests whose Python run simulates seconds of the arm (10-50 CPU-s each). The
#: native run of the same test stays in the quick tier; CI runs both tiers.
SLOW_ON_PYTHON = pytest.mark.parametrize(
    "backend", [pytest.param("python", marks=pytest.mark.slow), "native"], indirect=True
)


@functools.cache
def _scenario_run(name: str, duration: float, backend: str, options: tuple) -> tuple:
    from flexjoint.scenarios import build

    b = build(name, duration, backend=backend, **dict(options))
    assert b.plant.backend == backend
    assert b.controller.native == (backend == "native")
    log = fj.simulate(
        b.plant, b.controller, b.x0, b.duration, metadata=b.metadata, raise_on_divergence=False
    )
    assert log.metadata["plant_backend"] == log.metadata["controller_backend"] == backend
    return b, log


@pytest.fixture(scope="session")
def scenario_run():
    """``run(name, duration, backend, **options) -> (built, log)``: one closed-loop run.

    Several tests (and files) read the same long runs; each is simulated once per
    worker (the tests that share one carry ``@pytest.mark.xdist_group("iris-runs")``
    so that ``--dist loadgroup`` keeps them on one worker). The built scenario and
    its log are shared: read them, never change them.
    """

    def run(name: str, duration: float, backend: str, **options):
        return _scenario_run(name, duration, backend, tuple(sorted(options.items())))

    return run


@pytest.fixture(scope="session", autouse=True)
def design_cache_folder(tmp_path_factory):
    """Designed gains kept on disk for the session (``FLEXJOINT_CACHE``), shared by workers.

    A design depends only on what its key covers, so a design one xdist worker made
    is read by the others instead of being searched again. Tests of the cache itself
    unset it (tests/test_design_cache.py).
    """
    from flexjoint.controllers.tuning import cache

    # under xdist every worker's basetemp sits in one shared folder
    root = tmp_path_factory.getbasetemp()
    shared = root.parent if os.environ.get("PYTEST_XDIST_WORKER") else root
    folder = shared / "flexjoint-design-cache"
    old = os.environ.get(cache.ENV)
    os.environ[cache.ENV] = str(folder)
    yield folder
    if old is None:
        os.environ.pop(cache.ENV, None)
    else:
        os.environ[cache.ENV] = old


#: Files whose module-scoped fixtures cost seconds (a Dask cluster, Chromium, long runs,
#: a benchmark table): under ``-n`` each goes to one worker, so the fixture is built once
#: instead of once per worker that happens to take one of its tests.
ONE_WORKER_FILES = frozenset(
    {
        "test_bench.py",
        "test_continuous.py",
        "test_gain_design.py",
        "test_hostile_cli.py",
        "test_hostile_sweeps.py",
        "test_native_plant.py",
        "test_plant.py",
        "test_plot_runs.py",
        "test_properties_runlog.py",
        "test_replay_frames.py",
        "test_replay_scene.py",
        "test_run_summary.py",
        "test_simulation.py",
        "test_status.py",
        "test_sweeps_runner.py",
        "test_viewer.py",
        "test_viewer_browser.py",
    }
)


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Put each test of :data:`ONE_WORKER_FILES` in its file's xdist group (``--dist loadgroup``).

    Runs before pytest-xdist reads the marks; an explicit ``xdist_group`` mark wins.
    """
    for item in items:
        if item.path.name in ONE_WORKER_FILES and item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(item.path.stem))

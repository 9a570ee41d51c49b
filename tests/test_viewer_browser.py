"""The viewer in a real browser: Debian's Chromium, headless WebGL, driven by Playwright.

Screenshots are kept under ``$FLEXJOINT_ARTIFACTS`` (default
``artifacts/screenshots`` in the repository root); the folder is printed.
Without ``/usr/bin/chromium`` the tests skip, unless ``CI`` is set (then they fail).
Pixels are checked where the arm must be: its points are projected with the
camera the viewer set (meshcat's perspective camera, 75 deg vertical field).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import flexjoint as fj

#: The slow tier (README, Tests): one Chromium per file, seconds of WebGL per page.
pytestmark = pytest.mark.slow

CHROMIUM = os.environ.get("FLEXJOINT_CHROMIUM", "/usr/bin/chromium")  # Debian's package
FLAGS = [  # docs/dependencies.md, Chromium (Playwright passes --user-data-dir itself)
    "--headless",
    "--no-sandbox",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
W, H = 800, 600
RADIUS = 0.3313305483867716
Q0 = np.array([-np.pi / 2, np.pi / 3])
ROBOT = ["meshcat", "flexjoint", "robot", "visuals"]


def _unavailable(reason: str) -> None:
    if os.environ.get("CI"):
        pytest.fail(f"{reason}; CI must install it (.ci/run: apt-get install -y chromium)")
    pytest.skip(f"{reason}; install it with apt-get install -y chromium to run browser tests")


@pytest.fixture(scope="module")
def artifacts(request: pytest.FixtureRequest) -> Path:
    root = Path(__file__).resolve().parents[1]
    folder = Path(os.environ.get("FLEXJOINT_ARTIFACTS") or root / "artifacts" / "screenshots")
    folder.mkdir(parents=True, exist_ok=True)
    capture = request.config.pluginmanager.getplugin("capturemanager")
    if capture is not None:
        with capture.global_and_fixture_disabled():  # shown even when the tests pass
            print(f"\nviewer screenshots: {folder.resolve()}")
    else:
        print(f"viewer screenshots: {folder.resolve()}")
    return folder


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    if not Path(CHROMIUM).exists():
        _unavailable(f"Chromium is not installed at {CHROMIUM}")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _unavailable("the playwright Python package is missing (pip install playwright)")
    profile = tempfile.mkdtemp(prefix="flexjoint-chromium-")
    pw = sync_playwright().start()
    try:
        context = pw.chromium.launch_persistent_context(
            profile,
            executable_path=CHROMIUM,
            args=FLAGS,
            headless=True,
            viewport={"width": W, "height": H},
        )
        yield context
        context.close()
    finally:
        pw.stop()
        shutil.rmtree(profile, ignore_errors=True)


@pytest.fixture()
def page(browser: Any) -> Iterator[Any]:
    p = browser.new_page()
    yield p
    p.close()


@pytest.fixture(scope="module")
def system() -> fj.ConstrainedRobot:
    return fj.ConstrainedRobot(fj.load_iris(), fj.Sphere("tool", (0, 0, 0), RADIUS), q_ref=Q0)


# ------------------------------------------------------------------ helpers
def shot(page: Any, folder: Path, name: str) -> np.ndarray:
    """Screenshot (H, W, 3) uint8, also saved as ``folder/name.png``."""
    from PIL import Image

    path = folder / f"{name}.png"
    page.screenshot(path=str(path))
    return np.asarray(Image.open(path).convert("RGB")).astype(int)


def project(camera: tuple[np.ndarray, np.ndarray], X: np.ndarray) -> tuple[int, int]:
    """Pixel (column, row) of world point X for the viewer's camera (target, position)."""
    target, position = camera
    f = (target - position) / np.linalg.norm(target - position)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    rel = np.asarray(X) - position
    t = np.tan(np.radians(75.0) / 2)
    x = (rel @ r) / ((rel @ f) * t * W / H)
    y = (rel @ u) / ((rel @ f) * t)
    return int(round((x + 1) / 2 * W)), int(round((1 - y) / 2 * H))


def color(img: np.ndarray, px: tuple[int, int]) -> np.ndarray:
    """Median colour of the 5 x 5 patch around pixel ``px``."""
    c, r = px
    return np.median(img[r - 2 : r + 3, c - 2 : c + 3].reshape(-1, 3), axis=0)


def settle(page: Any, path: list[str], xyz: np.ndarray) -> None:
    """Wait until node ``path`` has its geometry and sits at ``xyz``, then for two frames."""
    page.wait_for_function(
        """([path, xyz]) => {
            const node = viewer.scene_tree.find(path), p = node.object.position;
            return "<object>" in node.children && Math.abs(p.x - xyz[0])
                + Math.abs(p.y - xyz[1]) + Math.abs(p.z - xyz[2]) < 1e-6;
        }""",
        arg=[path, [float(v) for v in xyz]],
        timeout=30_000,
    )
    frames(page)


def wait_camera(page: Any, camera: tuple[np.ndarray, np.ndarray]) -> None:
    """Wait until the page's camera stands where the viewer put it."""
    from flexjoint.viewer._geometry import meshcat_camera_position

    page.wait_for_function(
        """(p) => viewer.camera.position.distanceTo({x: p[0], y: p[1], z: p[2]}) < 1e-6""",
        arg=meshcat_camera_position(*camera),
        timeout=30_000,
    )


def wait_hidden(page: Any) -> None:
    """Wait until the robot group is hidden in the page, then for two frames."""
    page.wait_for_function(
        "() => !viewer.scene_tree.find(['meshcat', 'flexjoint', 'robot']).object.visible"
    )
    frames(page)


def frames(page: Any) -> None:
    """Wait for two rendered frames."""
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def link_points(robot: fj.FlexibleJointRobot, q: np.ndarray) -> dict[str, np.ndarray]:
    """Middles of IRIS's links and its tool point [m] at ``q``."""
    import pinocchio as pin

    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    j1, j2 = data.oMi[1].translation, data.oMi[2].translation
    tool = data.oMf[robot.model.getFrameId("tool")].translation
    return {"link1": (j1 + j2) / 2, "link2": (2 * j2 + 3 * tool) / 5, "tool": tool.copy()}


def assert_iris_drawn(img: np.ndarray, empty: np.ndarray, camera: Any, pts: dict) -> None:
    """IRIS's links are where they must be, in their URDF colours, unlike the empty background."""
    for name, X in pts.items():
        px = project(camera, X)
        assert 0 <= px[0] < W and 0 <= px[1] < H, f"{name} projects outside the page: {px}"
        c, bg = color(img, px), color(empty, px)
        assert np.abs(c - bg).sum() > 60, f"{name} at {px}: {c} looks like the background {bg}"
        if name == "link2":  # orange (0.95, 0.55, 0.15)
            assert c[0] > c[2] + 60, f"link2 at {px} is {c}, not orange"
        elif name == "link1":  # blue (0.2, 0.45, 0.85)
            assert c[2] > c[0] + 40, f"link1 at {px} is {c}, not blue"
        else:  # red tool (0.85, 0.15, 0.15)
            assert c[0] > c[1] + 60, f"tool at {px} is {c}, not red"


def hide(viewer: Any, hidden: bool) -> None:
    for node in ("flexjoint/robot", "flexjoint/ghost", "flexjoint/force", "flexjoint/paths"):
        viewer.vis[node].set_property("visible", not hidden)


# ------------------------------------------------------------------- tests
def test_live_page_renders_iris_and_follows_the_configuration(
    page: Any, artifacts: Path, system: fj.ConstrainedRobot
) -> None:
    from flexjoint.viewer import LiveView, Viewer

    robot = system.robot
    with Viewer(system, open_browser=False, quiet=True) as viewer:
        viewer.show_ghost(False)
        viewer.display(Q0, lam=np.array([10.0]))
        page.goto(viewer.url)
        link2 = ROBOT + ["link2_0"]
        settle(page, link2, viewer.placements(Q0)["flexjoint/robot/visuals/link2_0"][:3, 3])
        wait_camera(page, viewer.camera)
        first = shot(page, artifacts, "live_iris_q0")
        hide(viewer, True)
        wait_hidden(page)
        empty = shot(page, artifacts, "live_iris_empty")
        hide(viewer, False)
        assert_iris_drawn(first, empty, viewer.camera, link_points(robot, Q0))

        q1 = system.project(Q0 + np.array([1.2, 0.0]))
        viewer.show_ghost(True)
        viewer.display(q1, q1 + np.array([0.25, 0.0]), np.array([-10.0]))
        settle(page, link2, viewer.placements(q1)["flexjoint/robot/visuals/link2_0"][:3, 3])
        moved = shot(page, artifacts, "live_iris_q1_with_ghost")
        assert_iris_drawn(moved, empty, viewer.camera, link_points(robot, q1))
        old = project(viewer.camera, link_points(robot, Q0)["link2"])
        assert np.abs(color(moved, old) - color(first, old)).sum() > 60, "old pose still drawn"

        # the same page as a simulate(on_tick=...) callback: it ends on the run's last state
        plant = fj.Plant(system)
        live = LiveView(plant, viewer=viewer, speed=0)
        torque = fj.ConstantTorque(np.array([30.0, 0.0]), kappa=1)
        log = fj.simulate(plant, torque, plant.state(Q0), 0.3, on_tick=live)
        live.finish()
        last = viewer.placements(log.q[-1])["flexjoint/robot/visuals/link2_0"][:3, 3]
        settle(page, link2, last)
        after = shot(page, artifacts, "live_iris_after_run")
        assert_iris_drawn(after, empty, viewer.camera, link_points(robot, log.q[-1]))


def test_html_replay_opens_from_file_and_plays(
    page: Any, artifacts: Path, system: fj.ConstrainedRobot
) -> None:
    from flexjoint.viewer import animate, viewer_for_log, write_replay_html

    plant = fj.Plant(system)
    log = fj.simulate(
        plant, fj.ConstantTorque(np.array([30.0, 0.0]), kappa=1), plant.state(Q0), 0.3
    )
    html = write_replay_html(log, artifacts / "iris_replay.html", fps=30, speed=0.1)
    reference = viewer_for_log(log, server=False)
    animate(reference, log, speed=0.1)
    camera = reference.camera
    page.goto(html.resolve().as_uri())
    page.wait_for_function("() => viewer.animator.duration > 0", timeout=30_000)
    assert page.evaluate("() => viewer.animator.duration") == pytest.approx(3.0, abs=0.05)
    page.wait_for_function("() => viewer.animator.playing && viewer.animator.time > 0")
    t_a = page.evaluate("() => viewer.animator.time")
    a = shot(page, artifacts, "html_replay_playing_a")
    page.wait_for_timeout(500)
    t_b = page.evaluate("() => viewer.animator.time")
    b = shot(page, artifacts, "html_replay_playing_b")
    assert t_b > t_a, f"the animation does not play (time {t_a} -> {t_b})"
    pts = [
        project(camera, X) for q in log.q[[0, -1]] for X in link_points(system.robot, q).values()
    ]
    cols, rows = zip(*pts, strict=True)
    box = (
        slice(max(min(rows) - 20, 0), max(rows) + 20),
        slice(max(min(cols) - 20, 0), max(cols) + 20),
    )
    assert np.abs(a[box] - b[box]).sum(axis=2).max() > 100, "the arm's region did not change"

    page.evaluate("() => { viewer.animator.pause(); viewer.animator.seek(0); }")
    wait_camera(page, camera)
    settle(
        page,
        ROBOT + ["link2_0"],
        reference.placements(log.q[0])["flexjoint/robot/visuals/link2_0"][:3, 3],
    )
    start = shot(page, artifacts, "html_replay_start")
    page.evaluate("() => viewer.animator.seek(viewer.animator.duration)")
    settle(
        page,
        ROBOT + ["link2_0"],
        reference.placements(log.q[-1])["flexjoint/robot/visuals/link2_0"][:3, 3],
    )
    end = shot(page, artifacts, "html_replay_end")
    page.evaluate(  # the file has no server: hide the arm in the page itself
        "() => { viewer.scene_tree.find(['meshcat', 'flexjoint', 'robot']).object.visible = false;"
        " viewer.scene_tree.find(['meshcat', 'flexjoint', 'ghost']).object.visible = false;"
        " viewer.set_dirty(); }"
    )
    wait_hidden(page)
    empty = shot(page, artifacts, "html_replay_empty")
    assert_iris_drawn(start, empty, camera, link_points(system.robot, log.q[0]))
    assert_iris_drawn(end, empty, camera, link_points(system.robot, log.q[-1]))


def test_panda_replay_renders_its_meshes(page: Any, artifacts: Path) -> None:
    import pinocchio as pin

    from flexjoint.viewer import replay

    robot = fj.load_example_robot("panda")
    q0 = np.array([0.1, -0.6, 0.2, -2.2, 0.1, 1.7, 0.6])
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q0)
    tcp = data.oMf[robot.frame_id("panda_hand_tcp")].translation.copy()
    system = fj.ConstrainedRobot(robot, fj.Plane("panda_hand_tcp", tcp, (0, 0, 1)), q_ref=q0)
    plant = fj.Plant(system)
    log = fj.simulate(plant, fj.ConstantTorque(robot.gravity(q0), kappa=1), plant.state(q0), 0.05)
    viewer = replay(log, open_browser=False, quiet=True)
    try:
        page.goto(viewer.url)
        names = [n.rsplit("/", 1)[1] for n in viewer.visual_nodes]
        page.wait_for_function(  # every mesh arrived (about 10 MB of Collada over the socket)
            """(names) => viewer.animator.duration > 0 && names.every(n =>
                "<object>" in viewer.scene_tree.find(["meshcat", "flexjoint", "robot",
                                                      "visuals", n]).children)
                && "<object>" in viewer.scene_tree.find(["meshcat", "flexjoint",
                                                         "paths", "desired_0"]).children""",
            arg=names,
            timeout=45_000,
        )
        page.evaluate("() => { viewer.animator.pause(); viewer.animator.seek(0); }")
        link4 = viewer.placements(log.q[0])["flexjoint/robot/visuals/panda_link4_0"][:3, 3]
        settle(page, ROBOT + ["panda_link4_0"], link4)
        wait_camera(page, viewer.camera)
        img = shot(page, artifacts, "panda_replay")
        hide(viewer, True)
        wait_hidden(page)
        empty = shot(page, artifacts, "panda_replay_empty")
        pin.forwardKinematics(robot.model, data, log.q[0])
        origins = [data.oMi[j].translation for j in range(1, robot.model.njoints)]
        middles = [(a + b) / 2 for a, b in zip(origins[:-1], origins[1:], strict=True)]
        drawn = []
        for X in middles:
            px = project(viewer.camera, X)
            c, bg = color(img, px), color(empty, px)
            # the links are white-grey meshes; the background is a blue gradient
            drawn.append(bool(np.abs(c - bg).sum() > 60 and np.ptp(c) < 60))
        assert sum(drawn) >= len(middles) - 1, f"link middles showing a mesh: {drawn}"
    finally:
        viewer.close()


def test_panda_html_replay_is_small_loads_fast_and_draws_arm_and_ghost(
    page: Any, artifacts: Path
) -> None:
    import time

    from flexjoint.viewer import animate, viewer_for_log, write_replay_html

    log = fj.scenarios.build("panda-table", duration=2.5).simulate()
    html = write_replay_html(log, artifacts / "panda_replay_low.html", detail="low")
    size = html.stat().st_size
    assert size <= 8e6, f"the 2.5 s Panda replay is {size / 1e6:.1f} MB"
    reference = viewer_for_log(log, server=False, detail="low")
    animate(reference, log)
    names = [n.rsplit("/", 1)[1] for n in reference.visual_nodes]
    start = time.perf_counter()
    page.goto(html.resolve().as_uri())
    page.wait_for_function(  # every link mesh and every ghost clone in, the animation loaded
        """(names) => typeof flexjoint_ready !== "undefined" && flexjoint_ready
            && viewer.animator.duration > 0 && names.every(n => ["robot", "ghost"].every(g =>
                "<object>" in viewer.scene_tree.find(["meshcat", "flexjoint", g, "visuals", n])
                    .children))""",
        arg=names,
        timeout=30_000,
        polling=20,
    )
    frames(page)
    loaded = time.perf_counter() - start
    print(
        f"\nPanda 2.5 s HTML replay (detail='low'): {size / 1e6:.2f} MB, loaded in {loaded:.2f} s"
    )
    assert loaded <= 5.0, f"the replay took {loaded:.1f} s to load"
    meshes = page.evaluate(
        """(names) => names.map(n => {
            const of = g => viewer.scene_tree.find(["meshcat", "flexjoint", g, "visuals", n,
                                                    "<object>"]).object;
            const arm = of("robot"), ghost = of("ghost");
            return [arm.isMesh, ghost.isMesh, ghost.geometry === arm.geometry,
                    ghost.material.transparent, arm.geometry.attributes.position.count];
        })""",
        names,
    )
    for name, (arm, ghost, shared, translucent, vertices) in zip(names, meshes, strict=True):
        assert arm and ghost and shared and translucent and vertices > 100, (name, meshes)
    # software WebGL (headless Chromium: SwiftShader) draws without multisampling
    software, antialias, renderer = page.evaluate(
        """() => { const gl = viewer.renderer.getContext();
            const info = gl.getExtension("WEBGL_debug_renderer_info");
            return [flexjoint_software, viewer.renderer.getContextAttributes().antialias,
                    info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : ""]; }"""
    )
    assert "SwiftShader" in renderer, renderer
    assert software is True and antialias is False, (software, antialias, renderer)

    page.evaluate("() => { viewer.animator.pause(); viewer.animator.seek(0); }")
    wait_camera(page, reference.camera)
    link4 = reference.placements(log.q[0])["flexjoint/robot/visuals/panda_link4_0"][:3, 3]
    settle(page, ROBOT + ["panda_link4_0"], link4)
    both = shot(page, artifacts, "panda_replay_low_start")

    def show(group: str, visible: bool) -> None:
        page.evaluate(
            "([g, v]) => { viewer.scene_tree.find(['meshcat', 'flexjoint', g]).object.visible = v;"
            " viewer.set_dirty(); }",
            [group, visible],
        )
        frames(page)

    show("robot", False)
    ghost_only = shot(page, artifacts, "panda_replay_low_ghost_only")
    show("ghost", False)
    empty = shot(page, artifacts, "panda_replay_low_empty")
    import pinocchio as pin

    robot = reference.robot
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, log.q[0])
    origins = [data.oMi[j].translation for j in range(1, robot.model.njoints)]
    middles = [(a + b) / 2 for a, b in zip(origins[:-1], origins[1:], strict=True)]
    arm_drawn, ghost_drawn = [], []
    for X in middles:
        px = project(reference.camera, X)
        bg = color(empty, px)
        arm_drawn.append(bool(np.abs(color(both, px) - bg).sum() > 60))
        ghost_drawn.append(bool(np.abs(color(ghost_only, px) - bg).sum() > 30))
    assert sum(arm_drawn) >= len(middles) - 1, f"link middles showing the arm: {arm_drawn}"
    assert sum(ghost_drawn) >= len(middles) - 1, f"link middles showing the ghost: {ghost_drawn}"

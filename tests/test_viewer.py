"""The viewer's scene logic, without a browser: forces and arrows, ghost, paths, ports, imports.

Browser tests (real Chromium) are in ``test_viewer_browser.py``.
"""

from __future__ import annotations

import argparse
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import flexjoint as fj

pytest.importorskip("meshcat")

from flexjoint.viewer import LiveView, Viewer, animate, viewer_for_log, write_replay_html  # noqa: E402
from flexjoint.viewer import _geometry as geo  # noqa: E402
from flexjoint.viewer._server import DEFAULT_PORT, start_server  # noqa: E402
from flexjoint.viewer._window import RecordingWindow  # noqa: E402
from flexjoint.viewer.cli import (  # noqa: E402
    add_replay_parser,
    add_viz_arguments,
    make_live_callback,
    run_replay,
)

RADIUS = 0.3313305483867716
Q0 = np.array([-np.pi / 2, np.pi / 3])
FORCE = "/meshcat/flexjoint/force/0"
GHOST = "/meshcat/flexjoint/ghost"


@pytest.fixture(scope="module")
def system() -> fj.ConstrainedRobot:
    return fj.ConstrainedRobot(fj.load_iris(), fj.Sphere("tool", (0, 0, 0), RADIUS), q_ref=Q0)


@pytest.fixture(scope="module")
def plant(system: fj.ConstrainedRobot) -> fj.Plant:
    return fj.Plant(system)


@pytest.fixture(scope="module")
def run(plant: fj.Plant) -> fj.RunLog:
    x0 = plant.state(Q0)
    return fj.simulate(plant, fj.ConstantTorque(np.array([30.0, 0.0]), kappa=1), x0, 0.3)


@pytest.fixture()
def offline(system: fj.ConstrainedRobot) -> Viewer:
    return Viewer(system, server=False)


def ghost_at(viewer: Viewer, q: np.ndarray, name: str = "link2_0") -> np.ndarray:
    """Where the ghost of visual ``name`` must be for rotor angles ``q``."""
    T = viewer.placements(q)[f"flexjoint/robot/visuals/{name}"].copy()
    T[:3, 3] += viewer.ghost_offset
    return T


def matrix(window: RecordingWindow, path: str) -> np.ndarray:
    """The 4x4 transform last sent to ``path`` (meshcat stores it column-major)."""
    return np.array(window.decoded(path)["matrix"]).reshape(4, 4).T


# ------------------------------------------------------------------ imports
def test_import_flexjoint_does_not_import_meshcat() -> None:
    code = (
        "import sys, flexjoint, flexjoint.viewer, flexjoint.viewer.cli\n"
        "bad = [m for m in sys.modules if m.split('.')[0] in ('meshcat', 'zmq', 'tornado')]\n"
        "assert not bad, bad\n"
    )
    root = str(Path(__file__).resolve().parents[1])
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


# ------------------------------------------------------------- forces, arrows
def test_force_vectors_follow_the_constraint_gradients() -> None:
    X = np.array([[0.1, 0.0, -0.3], [0.2, 0.1, 0.5], [1.0, 2.0, 3.0]])
    sphere = fj.Sphere("a", (0.0, 0.0, 0.1), 0.5)
    plane = fj.Plane("b", (0, 0, 0.5), (0, 0, 2))
    line = fj.Line("c", (0, 0, 0), (1, 0, 0))
    lam = np.array([10.0, -3.0, 1.0, 2.0])
    f = geo.force_vectors([sphere, plane, line], [1, 1, 2], X, lam)
    np.testing.assert_allclose(f[0], 2 * (X[0] - sphere.center) * 10.0)
    np.testing.assert_allclose(f[1], [0, 0, -3.0])
    np.testing.assert_allclose(f[2], line.gradient(X[2]).T @ [1.0, 2.0])
    assert geo.force_vectors([None, plane], [1, 1], X[:2], lam[:2]) == [None, pytest.approx(f[1])]


@pytest.mark.parametrize("lam", [0.0, 2.5, 10.0, -7.0])
def test_arrow_length_follows_lambda_on_the_circle(
    offline: Viewer, system: fj.ConstrainedRobot, lam: float
) -> None:
    offline.display(Q0, lam=np.array([lam]))
    T = matrix(offline.window, FORCE)
    X = system.points(Q0)[0]
    np.testing.assert_allclose(T[:3, 3], X, atol=1e-12)  # the arrow starts at the tool
    expected = offline.force_scale * 2 * RADIUS * abs(lam)  # |2 (X - c) lambda|
    assert geo.arrow_length(T) == pytest.approx(max(expected, geo.MIN_ARROW), rel=1e-9)
    if lam:  # the force on the surface: minus the force (2 (X - c) lambda) on the tool
        direction = T[:3, 1] / np.linalg.norm(T[:3, 1])
        np.testing.assert_allclose(direction, -np.sign(lam) * X / np.linalg.norm(X), atol=1e-9)


def test_arrow_on_a_plane_is_normal_times_lambda() -> None:
    robot = fj.load_example_robot("panda")
    q0 = np.array([0.1, -0.6, 0.2, -2.2, 0.1, 1.7, 0.6])
    system = fj.ConstrainedRobot(robot, fj.Plane("panda_hand_tcp", (0, 0, 0.3), (0, 0, 1)))
    viewer = Viewer(system, server=False, force_scale=0.02, ghost=False)
    viewer.display(q0, lam=np.array([4.0]))  # the table pushes the tool up with 4 N ...
    T = matrix(viewer.window, FORCE)
    assert geo.arrow_length(T) == pytest.approx(0.08)
    np.testing.assert_allclose(T[:3, 1] / 0.08, [0, 0, -1], atol=1e-12)  # ... drawn into it
    slab = viewer.window.decoded("/meshcat/flexjoint/constraints/0", "object")
    assert slab["object"]["geometries"][0]["type"] == "BoxGeometry"


def test_planar_arm_gets_a_ring_and_a_side_view(offline: Viewer) -> None:
    n = offline.plane_normal
    assert n is not None and abs(abs(n[1]) - 1) < 1e-9  # IRIS moves in the x-z plane
    ring = offline.window.decoded("/meshcat/flexjoint/constraints/0", "object")
    assert ring["object"]["geometries"][0]["type"] == "BufferGeometry"
    target, position = offline.camera
    view = (target - position) / np.linalg.norm(target - position)
    assert abs(abs(view[1]) - 1) < 1e-9


# ---------------------------------------------------------------------- ghost
def test_ghost_follows_rotor_angles_and_switches(offline: Viewer) -> None:
    w = offline.window
    qm = Q0 + np.array([0.3, -0.2])
    offline.display(Q0, qm)
    node = f"{GHOST}/visuals/link2_0"
    np.testing.assert_allclose(matrix(w, node), ghost_at(offline, qm), atol=1e-12)
    offline.show_ghost(False)
    assert w.decoded(GHOST, "properties")[-1]["value"] is False
    offline.display(Q0, Q0 + 0.5)  # hidden: the ghost is not moved
    np.testing.assert_allclose(matrix(w, node), ghost_at(offline, qm), atol=1e-12)
    offline.show_ghost(True)
    assert w.decoded(GHOST, "properties")[-1]["value"] is True
    np.testing.assert_allclose(matrix(w, node), ghost_at(offline, Q0 + 0.5))


def test_ghost_exaggeration(system: fj.ConstrainedRobot) -> None:
    viewer = Viewer(system, server=False, ghost_exaggeration=10.0)
    qm = Q0 + np.array([0.01, 0.0])
    viewer.display(Q0, qm)
    expected = ghost_at(viewer, Q0 + 10 * (qm - Q0))
    np.testing.assert_allclose(matrix(viewer.window, f"{GHOST}/visuals/link2_0"), expected)


# ---------------------------------------------------------------------- paths
class FakeClock:
    def __init__(self) -> None:
        self.now = 0.0
        self.slept: list[float] = []

    def __call__(self) -> float:
        return self.now

    def sleep(self, dt: float) -> None:
        self.slept.append(dt)
        self.now += dt


def test_live_view_paths_pacing_and_final_state(
    plant: fj.Plant, system: fj.ConstrainedRobot, offline: Viewer
) -> None:
    clock = FakeClock()
    live = LiveView(plant, viewer=offline, clock=clock, sleep=clock.sleep, path_interval=0.01)
    x0 = plant.state(Q0)
    log = fj.simulate(
        plant, fj.ConstantTorque(np.array([30.0, 0.0]), kappa=1), x0, 0.3, on_tick=live
    )
    live.finish()
    assert sum(clock.slept) == pytest.approx(0.3)  # paced to real time
    assert 0 < live.frames_drawn <= 0.3 * 30 + 2
    actual = np.array(live.actual)[:, 0]
    np.testing.assert_allclose(actual, [system.points(q)[0] for q in log.q[::10]], atol=1e-12)
    line = offline.window.decoded("/meshcat/flexjoint/paths/actual_0", "object")
    assert line["object"]["object"]["type"] == "Line"
    assert len(live.desired) == len(live.actual)  # ConstantTorque's q_des is q
    np.testing.assert_allclose(
        matrix(offline.window, "/meshcat/flexjoint/robot/visuals/link2_0"),
        offline.placements(log.q[-1])["flexjoint/robot/visuals/link2_0"],
    )
    lam_end = plant.constraint_force(
        np.concatenate([log.q[-1], log.dq[-1], log.qm[-1], log.dqm[-1]])
    )
    assert geo.arrow_length(matrix(offline.window, FORCE)) == pytest.approx(
        offline.force_scale * 2 * RADIUS * abs(lam_end[0]), rel=1e-6
    )


def test_live_view_as_fast_as_possible(plant: fj.Plant, offline: Viewer) -> None:
    clock = FakeClock()
    live = LiveView(plant, viewer=offline, speed=0, clock=clock, sleep=clock.sleep)
    fj.simulate(plant, fj.ConstantTorque(np.zeros(2), kappa=1), plant.state(Q0), 0.05, on_tick=live)
    assert clock.slept == []
    assert live.frames_drawn == 1  # the fake clock never advances: one frame, the rest queued
    with pytest.raises(fj.viewer.ViewerError, match="speed"):
        LiveView(plant, viewer=offline, speed=-1)


def test_replay_animation_covers_the_run(run: fj.RunLog, system: fj.ConstrainedRobot) -> None:
    viewer = viewer_for_log(run, server=False)
    anim = animate(viewer, run, fps=30, speed=0.5)
    clips = {p.lower(): c for p, c in anim.clips.items()}
    clip = clips["/meshcat/flexjoint/robot/visuals/link2_0"]
    keys = clip.tracks["position"].frames
    assert keys == list(range(19))  # 0.3 s at half speed, 30 fps: frames 0..18
    pos = clip.tracks["position"].values[-1]
    np.testing.assert_allclose(
        pos, viewer.placements(run.q[-1])["flexjoint/robot/visuals/link2_0"][:3, 3]
    )
    assert "scale" in clips[FORCE].tracks  # the arrow's length is animated
    ghost = clips[f"{GHOST}/visuals/link2_0"].tracks["position"].values[-1]
    np.testing.assert_allclose(ghost, ghost_at(viewer, run.qm[-1])[:3, 3])
    path = viewer.window.decoded("/meshcat/flexjoint/paths/actual_0", "object")
    data = path["object"]["geometries"][0]["data"]["attributes"]["position"]
    assert data["itemSize"] == 3
    tree = viewer.window.tree
    assert list(tree)[-1] == "flexjoint_animation"  # walked (sent to a browser) last
    assert tree["flexjoint_animation"].animation is not None


def test_write_replay_html(run: fj.RunLog, tmp_path: Path) -> None:
    out = write_replay_html(run, tmp_path / "sub" / "replay.html", fps=20)
    text = out.read_text()
    assert text.lstrip().startswith("<!DOCTYPE html>")
    assert "new MeshCat.Viewer" in text and "http://" not in text.split("<script>")[0]
    with pytest.raises(fj.viewer.ViewerError, match="speed"):
        write_replay_html(run, tmp_path / "x.html", speed=0)


def test_replay_needs_a_robot_source(run: fj.RunLog) -> None:
    bad = fj.RunLog(dict(run.signals), {}, {**run.metadata, "robot": {"kind": "unknown"}})
    with pytest.raises(fj.viewer.ViewerError, match="robot source"):
        viewer_for_log(bad, server=False)


def test_frame_rows_end_on_the_last_state() -> None:
    from flexjoint.viewer.replay import _frame_rows

    t = np.arange(0, 1.0005, 0.001)
    rows = _frame_rows(t, 30.0, 1.0)
    assert rows[0] == 0 and rows[-1] == len(t) - 1 and len(rows) == 31


# ---------------------------------------------------------------- server, ports
def _listening_addresses(port: int) -> set[str]:
    """Local addresses listening on TCP ``port`` (from /proc/net/tcp)."""
    found = set()
    for line in Path("/proc/net/tcp").read_text().splitlines()[1:]:
        local, state = line.split()[1], line.split()[3]
        addr, p = local.split(":")
        if state == "0A" and int(p, 16) == port:
            found.add(socket.inet_ntoa(bytes.fromhex(addr)[::-1]))
    return found


def test_busy_port_error_and_next_free_port() -> None:
    blocker = socket.socket()
    blocker.bind(("127.0.0.1", 0))
    blocker.listen()
    busy = blocker.getsockname()[1]
    try:
        with pytest.raises(
            fj.viewer.ViewerError, match=rf"port {busy} on 127\.0\.0\.1 is busy.*port=None"
        ):
            start_server(busy)
    finally:
        blocker.close()
    default = socket.socket()
    default.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # bind despite TIME_WAIT
    try:
        default.bind(("127.0.0.1", DEFAULT_PORT))
        default.listen()
        held = True
    except OSError:  # taken by a listening program (then busy as well) or unusable
        held = bool(_listening_addresses(DEFAULT_PORT))
    try:
        server = start_server(None)
        try:
            if held:
                assert server.port != DEFAULT_PORT
            if Path("/proc/net/tcp").exists():
                assert _listening_addresses(server.port) == {"127.0.0.1"}
        finally:
            server.stop()
    finally:
        default.close()
    with pytest.raises(fj.viewer.ViewerError, match="port must be"):
        start_server(70000)


def test_server_viewer_round_trip(system: fj.ConstrainedRobot) -> None:
    with Viewer(system, open_browser=False, quiet=True) as viewer:
        assert viewer.url is not None and viewer.url.startswith("http://127.0.0.1:")
        viewer.display(Q0 + np.array([0.1, 0.0]))
        assert "new MeshCat.Viewer" in viewer.static_html()
    assert viewer.window.server_proc is None


def test_offline_page_is_meshcats_page() -> None:
    server = start_server(None)
    try:
        from flexjoint.viewer._window import server_window

        window = server_window(server)
        assert window.get_scene() == RecordingWindow().get_scene()
        window.close()
    finally:
        server.stop()


# ------------------------------------------------------------------------ CLI
def test_cli_glue(run: fj.RunLog, tmp_path: Path, plant: fj.Plant) -> None:
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest="command")
    add_replay_parser(sub)
    sim = sub.add_parser("simulate")
    add_viz_arguments(sim)
    args = parser.parse_args(["simulate"])
    assert (args.viz, args.speed, args.no_browser) == (False, 1.0, False)
    assert make_live_callback(args, plant) is None
    args = parser.parse_args(["simulate", "--viz", "--speed", "0", "--no-browser"])
    assert (args.viz, args.speed, args.no_browser) == (True, 0.0, True)
    with pytest.raises(SystemExit):
        parser.parse_args(["simulate", "--speed", "-2"])
    npz = run.save(tmp_path / "run.npz")
    html = tmp_path / "out.html"
    args = parser.parse_args(["replay", str(npz), "--html", str(html), "--speed", "2"])
    assert args.func(args) == 0 and html.stat().st_size > 100_000
    args = parser.parse_args(["replay", str(npz), "--no-browser"])
    assert run_replay(args, wait=False) == 0


def test_bad_arguments(system: fj.ConstrainedRobot) -> None:
    with pytest.raises(fj.viewer.ViewerError, match="ConstrainedRobot"):
        Viewer("iris", server=False)  # type: ignore[arg-type]
    with pytest.raises(fj.viewer.ViewerError, match="force_scale"):
        Viewer(system, server=False, force_scale=0)
    bare = fj.FlexibleJointRobot(system.robot.model, system.robot.drives, name="bare")
    with pytest.raises(fj.viewer.ViewerError, match="cannot show robot 'bare'.*load_urdf"):
        Viewer(bare, server=False)
    with pytest.raises(fj.viewer.ViewerError, match="lacks 'type'"):
        geo.constraint_from_description({"frame": "tool"})


def test_planar_ghost_sits_behind_the_plane_of_motion(offline: Viewer) -> None:
    target, position = offline.camera
    view = (target - position) / np.linalg.norm(target - position)
    assert offline.ghost_offset @ view == pytest.approx(0.04 * offline.reach)


def test_line_is_a_cylinder_and_a_user_constraint_draws_nothing() -> None:
    robot = fj.load_example_robot("ur5")
    q0 = np.array([0.3, -1.2, 1.4, -1.6, -1.4, 0.4])
    frame = robot.model.frames[-1].name
    line = fj.Line(frame, (0.3, 0.1, 0.4), (0, 1, 0))
    user = fj.system.UserConstraint(frame, fun=lambda X: X[:1], grad=lambda X: np.eye(3)[:1])
    viewer = Viewer(robot, constraints=[line, user], server=False, ghost=False)
    drawn = viewer.window.decoded("/meshcat/flexjoint/constraints/0", "object")
    assert drawn["object"]["geometries"][0]["type"] == "CylinderGeometry"
    with pytest.raises(KeyError):
        viewer.window.node("/meshcat/flexjoint/constraints/1")
    viewer.display(q0, lam=np.array([1.0, 2.0, 3.0]))  # the user constraint's arrow is live
    T = matrix(viewer.window, "/meshcat/flexjoint/force/1")
    assert geo.arrow_length(T) == pytest.approx(viewer.force_scale * 3.0)
    # from a log only its description is left: no surface, no arrow, lambda rows inferred
    logged = [line.describe(), user.describe()]
    replayed = Viewer(robot, constraints=logged, kappa=3, server=False, ghost=False)
    assert replayed.dims == [2, 1] and replayed.force_nodes[1] is None
    replayed.display(q0, lam=np.array([1.0, 2.0, 3.0]))
    T = matrix(replayed.window, FORCE)
    assert geo.arrow_length(T) == pytest.approx(replayed.force_scale * np.sqrt(5.0))

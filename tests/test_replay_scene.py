"""HTML replays stay small and true: meshes stored once, a lower detail, surfaces at the contact.

The pages are read back as a browser would: every embedded command is
base64-decoded, inflated when gzip-compressed, and unpacked (msgpack).
"""

from __future__ import annotations

import base64
import re
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import flexjoint as fj
from flexjoint.scenarios.panda import PANDA_TOOL
from flexjoint.viewer import Viewer, animate, viewer_for_log, write_replay_html
from flexjoint.viewer._meshes import cluster_vertices
from flexjoint.viewer.errors import ViewerError

pytest.importorskip("meshcat")

BLOB = re.compile(
    r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]*)"\)'
    r"(\s*\.then\(res => new Response\(res\.body\.pipeThrough\(new DecompressionStream)?"
)


def page_commands(html: str) -> list[dict[str, Any]]:
    """The meshcat commands embedded in an HTML page, decoded."""
    import umsgpack

    out = []
    for match in BLOB.finditer(html):
        data = base64.b64decode(match.group(1))
        if match.group(2):
            data = zlib.decompress(data, 31)
        out.append(umsgpack.unpackb(data))
    return out


@pytest.fixture(scope="module")
def panda_run() -> fj.RunLog:
    """A short run of the panda-table scenario (the tool on the table at t = 0)."""
    built = fj.scenarios.build("panda-table", duration=0.05)
    return built.simulate()


@pytest.fixture(scope="module")
def full_html(panda_run: fj.RunLog, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The full-detail HTML replay of :func:`panda_run`."""
    return write_replay_html(panda_run, tmp_path_factory.mktemp("html") / "panda.html")


def page_shared(html: str) -> list[list[Any]]:
    """The page's clones: [node, source node, colour or None, opacity] (``_SHARE``)."""
    import json

    match = re.search(r"var shared = (\[.*?\]);\n", html)
    assert match is not None
    return json.loads(match.group(1))


def test_each_mesh_file_is_embedded_once_and_the_page_is_small(full_html: Path) -> None:
    """The page's structure, as a browser gets it (what its load time rests on).

    One mesh payload per distinct mesh file (Panda's two fingers share finger.dae: the
    second is a clone of the first, with its material), none for the ghost (clones of
    the links' meshes in one translucent colour); each Collada file as binary triangles
    grouped by material (three.js groups, one Lambert material each, no colour per
    vertex); nothing drawn until the scene is in (one draw, not one per mesh).
    """
    robot = fj.load_example_robot("panda")
    visuals = robot.visual_model().geometryObjects
    files = {o.name: str(o.meshPath) for o in visuals}
    assert len(set(files.values())) == len(files) - 1  # the fingers' one file
    dae_bytes = sum(Path(f).stat().st_size for f in set(files.values()))
    text = full_html.read_text()
    commands = page_commands(text)
    meshes = [c for c in commands if c["type"] == "set_object" and "/visuals/" in c["path"]]
    sent = [c["path"].rsplit("/", 1)[1] for c in meshes]
    assert all("/robot/visuals/" in c["path"] for c in meshes)  # the ghost sends none
    assert sorted(files[name] for name in sent) == sorted(set(files.values()))
    shared = {"/".join(row[0]): row for row in page_shared(text)}
    for name in files:
        ghost = shared[f"meshcat/flexjoint/ghost/visuals/{name}"]
        assert ghost[2] is not None and ghost[3] < 1  # translucent, one colour
        if name not in sent:  # a repeated file: a clone of the first link's, own material
            row = shared[f"meshcat/flexjoint/robot/visuals/{name}"]
            assert row[2] is None and files[row[1][-1]] == files[name] and row[1][-1] in sent
    for command in meshes:
        obj = command["object"]
        (geometry,) = obj["geometries"]
        assert geometry["type"] == "BufferGeometry"
        assert set(geometry["data"]["attributes"]) == {"position"}  # no colour per vertex
        groups = geometry["data"]["groups"]
        faces = len(np.frombuffer(geometry["data"]["index"]["array"].data, dtype=np.uint32))
        assert sum(g["count"] for g in groups) == faces
        assert obj["object"]["material"] == [m["uuid"] for m in obj["materials"]]
        assert len(obj["materials"]) == len(groups)
        assert all(m["type"] == "MeshLambertMaterial" for m in obj["materials"])
    link0 = next(c["object"] for c in meshes if c["path"].endswith("panda_link0_0"))
    assert len({m["color"] for m in link0["materials"]}) >= 2  # white, grey, dark: its materials
    assert "viewer.render = function () {};" in text and "flexjoint_release()" in text
    # the Collada text as compressed binary: well under a third of the files
    assert full_html.stat().st_size < 0.35 * dae_bytes, (full_html.stat().st_size, dae_bytes)


def test_low_detail_is_a_fraction_of_the_full_page(
    panda_run: fj.RunLog, full_html: Path, tmp_path: Path
) -> None:
    low = write_replay_html(panda_run, tmp_path / "low.html", detail="low")
    assert low.stat().st_size < 0.7 * full_html.stat().st_size
    commands = page_commands(low.read_text())
    kinds = {
        c["path"].rsplit("/", 1)[1]: c["object"]["geometries"][0]["type"]
        for c in commands
        if c["type"] == "set_object" and "/robot/visuals/" in c["path"]
    }
    assert len(kinds) == 11 and set(kinds.values()) == {"BufferGeometry"}


def test_cluster_vertices_keeps_the_shape_and_the_winding() -> None:
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=5, radius=0.1)  # 20480 triangles
    V, F = cluster_vertices(sphere.vertices, sphere.faces, cells=20)
    assert 0 < len(F) < len(sphere.faces) / 10
    cell = np.linalg.norm(np.ptp(sphere.vertices, axis=0)) / 20
    # merged vertices stay within a cell of the surface
    assert np.max(np.abs(np.linalg.norm(V, axis=1) - 0.1)) < cell
    # triangles still face outwards (counter-clockwise seen from outside)
    normals = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    assert np.mean(np.einsum("ij,ij->i", normals, V[F].mean(axis=1)) > 0) > 0.98
    assert len(np.unique(np.sort(F, axis=1), axis=0)) == len(F)  # no repeated triangle


def test_unknown_detail_is_refused() -> None:
    with pytest.raises(ViewerError, match=r"detail must be one of \['full', 'low'\], got 'medium'"):
        Viewer(fj.load_iris(), server=False, detail="medium")


def _box(window: Any, path: str) -> tuple[np.ndarray, np.ndarray]:
    """Transform (4, 4) and size (3,) [m] of the box drawn at ``path``."""
    T = np.array(window.decoded(path)["matrix"]).reshape(4, 4).T
    geom = window.decoded(path, "object")["object"]["geometries"][0]
    assert geom["type"] == "BoxGeometry"
    return T, np.array([geom["width"], geom["height"], geom["depth"]])


def test_the_table_is_drawn_under_the_tool_at_the_start_clear_of_the_base(
    panda_run: fj.RunLog,
) -> None:
    viewer = viewer_for_log(panda_run, server=False, detail="low")
    animate(viewer, panda_run)
    T, size = _box(viewer.window, "/meshcat/flexjoint/constraints/0")
    robot = viewer.robot
    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, panda_run.q[0])
    tool = data.oMf[robot.frame_id(PANDA_TOOL)].translation
    local = T[:3, :3].T @ (tool - T[:3, 3])
    assert np.all(np.abs(local[:2]) < size[:2] / 2 - 0.05), (local, size)  # 5 cm inside
    assert abs(local[2]) < 1e-9  # on the drawn plane
    n = T[:3, 2]
    plane = panda_run.metadata["constraints"][0]
    assert np.allclose(np.abs(n @ np.asarray(plane["normal"])), 1.0)
    # base links (panda_link0, panda_link1) from the URDF's visual meshes: none inside the table
    geom = robot.visual_model()
    gdata = geom.createData()
    pin.forwardKinematics(model, data, panda_run.q[0])
    pin.updateGeometryPlacements(model, data, geom, gdata)
    checked = 0
    for obj, M in zip(geom.geometryObjects, gdata.oMg, strict=True):
        if obj.name not in ("panda_link0_0", "panda_link1_0"):
            continue
        P = np.asarray(obj.geometry.vertices()) @ M.rotation.T + M.translation
        heights = (P - T[:3, 3]) @ n
        if obj.name == "panda_link1_0":  # this link does reach across the table's height
            assert heights.min() < 0 < heights.max()
        inside = np.all(np.abs((P - T[:3, 3]) @ T[:3, :2]) < size[:2] / 2, axis=1)
        assert not inside.any(), f"{obj.name}: {inside.sum()} vertices under the table"
        checked += 1
    assert checked == 2


def test_a_line_is_drawn_through_the_foot_of_the_start_point() -> None:
    robot = fj.load_iris()
    q0 = np.array([-np.pi / 2, np.pi / 3])
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q0)
    X = data.oMf[robot.frame_id("tool")].translation.copy()
    line = fj.Line("tool", X + np.array([0.0, 0.0, 0.0]), (1.0, 0.0, 0.0))
    viewer = Viewer(robot, constraints=[line], server=False)
    q1 = q0 + np.array([0.4, -0.3])
    viewer.draw_surfaces(q1)
    pin.framesForwardKinematics(robot.model, data, q1)
    X1 = data.oMf[robot.frame_id("tool")].translation
    T = np.array(viewer.window.decoded("/meshcat/flexjoint/constraints/0")["matrix"]).reshape(4, 4)
    foot = X + (X1 - X)[0] * np.array([1.0, 0.0, 0.0])
    assert np.allclose(T.T[:3, 3], foot, atol=1e-12)


def test_a_node_is_shared_only_when_its_source_has_a_mesh_and_until_deleted() -> None:
    import meshcat
    import meshcat.geometry as mg

    from flexjoint.viewer._window import RecordingWindow

    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    assert not window.share("/meshcat/ghost/a", "/meshcat/links/a", 0xD9D9D9, 0.45)
    vis["links/a"].set_object(mg.Box([0.1, 0.2, 0.3]))
    assert window.share("/meshcat/ghost/a", "/meshcat/links/a", 0xD9D9D9, 0.45)
    assert window.shared == {"meshcat/ghost/a": ("meshcat/links/a", 0xD9D9D9, 0.45)}
    page = window.get_scene()
    assert '[[["meshcat", "ghost", "a"], ["meshcat", "links", "a"], 14277081, 0.45]]' in page
    assert "var flexjoint_ready = false;" in page
    assert (
        'MeshCat.Viewer(document.getElementById("meshcat-pane"), undefined, flexjoint_renderer())'
        in page
    )
    vis["ghost"].delete()
    assert window.shared == {}
    small = window.get_scene()  # a small scene: meshcat's page, its renderer too
    assert "flexjoint_ready" not in small and "flexjoint_renderer" not in small


def test_primitives_are_never_taken_for_a_repeated_mesh_file() -> None:
    # IRIS's links are URDF cylinders of different sizes and colours: Pinocchio names each
    # "CYLINDER" in meshPath, which once made every link a clone of the grey base in replays.
    from flexjoint.viewer._links import repeated_meshes

    urdf = Path(fj.__file__).resolve().parents[1] / "urdf" / "iris.urdf"
    _, _, visual = pin.buildModelsFromUrdf(str(urdf))
    assert {str(o.meshPath) for o in visual.geometryObjects} >= {"CYLINDER"}
    assert repeated_meshes(visual) == {}
    # a real mesh file drawn twice at one scale is still stored once
    source = visual.geometryObjects[1]
    mesh = pin.GeometryModel()
    path = Path(fj.__file__).resolve().parents[1] / "tests" / "data"
    files = sorted(path.rglob("*.stl")) + sorted(path.rglob("*.obj"))
    assert files, "no mesh file under tests/data"
    for name in ("a", "b"):
        obj = pin.GeometryObject(name, source.parentJoint, source.placement, source.geometry)
        obj.meshPath = str(files[0])
        mesh.addGeometryObject(obj)
    assert repeated_meshes(mesh) == {1: 0}

"""The robot's geometry in the scene: the links, the rotor ghost, the base's points.

The links are loaded by Pinocchio's ``MeshcatVisualizer`` (URDF visuals, or
their simplified meshes at ``detail="low"``). The ghost is the same geometry
in one translucent colour: in an HTML export each mesh file is stored once and
the page draws the ghost and a link that repeats a file (Panda's second finger)
with clones of the first link's mesh
(:meth:`~flexjoint.viewer._window.RecordingWindow.share`); a server gets a copy
of each mesh.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.viewer._drawing import GHOST_RGBA, ghost_mesh, hex_color
from flexjoint.viewer._meshes import collada_as_buffers, mesh_arrays


def repeated_meshes(visual_model: pin.GeometryModel) -> dict[int, int]:
    """``{object index: index of the first object with the same mesh file and scale}``.

    Only mesh files count: a URDF primitive's ``meshPath`` is its shape's name
    (``"CYLINDER"``, ``"BOX"``, ...), the same for cylinders of any size and colour.
    """
    first: dict[tuple[str, tuple[float, ...]], int] = {}
    out = {}
    for i, obj in enumerate(visual_model.geometryObjects):
        if not obj.meshPath or not Path(obj.meshPath).is_file():
            continue
        key = (str(obj.meshPath), tuple(np.round(np.asarray(obj.meshScale, dtype=float), 12)))
        if key in first:
            out[i] = first[key]
        else:
            first[key] = i
    return out


def load_links(
    vis: Any, model: pin.Model, visual_model: pin.GeometryModel, root: str, detail: str = "low"
) -> None:
    """Send the links' geometry to meshcat visualizer ``vis`` under ``root``/visuals.

    At ``detail="full"`` Collada meshes are sent as binary triangles with their colours
    (:func:`~._meshes.collada_as_buffers`). Offline (a window that can ``share``), a mesh
    file drawn by several links (Panda's two fingers) is stored once: the later links
    draw clones of the first one's mesh (:func:`repeated_meshes`).
    """
    from pinocchio.visualize import MeshcatVisualizer

    viz = MeshcatVisualizer(model, None, visual_model)
    viz.initViewer(viewer=vis)
    viz.loadViewerModel(rootNodeName=root)
    nodes = [f"{root}/visuals/{o.name}" for o in visual_model.geometryObjects]
    share = getattr(vis.window, "share", None)
    repeats: dict[int, int] = {}
    if share is not None:
        repeats = repeated_meshes(visual_model)
        for i, source in repeats.items():
            vis[nodes[i]].delete()  # its own copy goes; a clone of the first takes its place
            share(vis[nodes[i]].path.lower(), vis[nodes[source]].path.lower(), None)
    if detail == "full":
        unique = pin.GeometryModel()
        for i, obj in enumerate(visual_model.geometryObjects):
            if i not in repeats:
                unique.addGeometryObject(obj)
        collada_as_buffers(vis, unique, [n for i, n in enumerate(nodes) if i not in repeats])


def load_ghost(
    vis: Any,
    model: pin.Model,
    visual_model: pin.GeometryModel,
    nodes: list[str],
    sources: list[str],
) -> None:
    """Send the rotor ghost: ``visual_model`` at ``nodes``, in :data:`GHOST_RGBA`.

    Parameters
    ----------
    vis
        The meshcat visualizer; when its window can ``share`` (offline), each
        mesh node of the ghost reuses the link mesh at the matching ``sources`` node
        (for a repeated mesh file, the first link's: :func:`repeated_meshes`).
    nodes, sources
        Ghost and link node paths, one per geometry object.
    """
    from pinocchio.visualize import MeshcatVisualizer

    ghost_model = visual_model.copy()
    for obj in ghost_model.geometryObjects:
        obj.meshColor = np.array(GHOST_RGBA)
        obj.overrideMaterial = True
    gviz = MeshcatVisualizer(model, None, ghost_model)
    gviz.initViewer(viewer=vis)
    gviz.viewerVisualGroupName = nodes[0].rsplit("/", 1)[0] if nodes else ""
    share = getattr(vis.window, "share", None)
    repeats = repeated_meshes(visual_model) if share is not None else {}
    for i, (obj, node) in enumerate(zip(ghost_model.geometryObjects, nodes, strict=True)):
        is_mesh = bool(obj.meshPath) or mesh_arrays(obj.geometry, faces=False) is not None
        path, of = vis[node].path.lower(), vis[sources[repeats.get(i, i)]].path.lower()
        if share is not None and is_mesh and share(path, of, hex_color(GHOST_RGBA), GHOST_RGBA[3]):
            continue
        if not ghost_mesh(vis[node], obj.meshPath, GHOST_RGBA):
            gviz.loadViewerGeometryObject(obj, pin.GeometryType.VISUAL)


def base_points(
    model: pin.Model,
    data: pin.Data,
    visual_model: pin.GeometryModel,
    visual_data: pin.GeometryData,
    q: np.ndarray,
) -> list[np.ndarray]:
    """Points (k, 3) [m] of each base-link geometry at ``q`` (n,), world frame.

    Base links are those fixed to the world or moved by the first joint only;
    the points are a mesh's vertices, or a primitive shape's origin.
    """
    pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
    pin.updateGeometryPlacements(model, data, visual_model, visual_data)
    out = []
    for obj, M in zip(visual_model.geometryObjects, visual_data.oMg, strict=True):
        if obj.parentJoint > 1:
            continue
        arrays = mesh_arrays(obj.geometry, faces=False)
        V = np.zeros((1, 3)) if arrays is None else arrays[0]
        out.append(V @ M.rotation.T + M.translation)
    return out


__all__ = ["base_points", "load_ghost", "load_links", "repeated_meshes"]

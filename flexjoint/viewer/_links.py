"""The robot's geometry in the scene: the links, the rotor ghost, the base's points.

The links are loaded by Pinocchio's ``MeshcatVisualizer`` (URDF visuals, or
their simplified meshes at ``detail="low"``). The ghost is the same geometry
in one translucent colour: in an HTML export each mesh is stored once and the
page draws the ghost with clones of the links' meshes
(:meth:`~flexjoint.viewer._window.RecordingWindow.share`); a server gets a
copy of each mesh for the ghost.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.viewer._drawing import GHOST_RGBA, ghost_mesh, hex_color
from flexjoint.viewer._meshes import collada_as_buffers, mesh_arrays


def load_links(
    vis: Any, model: pin.Model, visual_model: pin.GeometryModel, root: str, detail: str = "low"
) -> None:
    """Send the links' geometry to meshcat visualizer ``vis`` under ``root``/visuals.

    At ``detail="full"`` Collada meshes are sent as binary triangles with their colours
    (:func:`~._meshes.collada_as_buffers`).
    """
    from pinocchio.visualize import MeshcatVisualizer

    viz = MeshcatVisualizer(model, None, visual_model)
    viz.initViewer(viewer=vis)
    viz.loadViewerModel(rootNodeName=root)
    if detail == "full":
        nodes = [f"{root}/visuals/{o.name}" for o in visual_model.geometryObjects]
        collada_as_buffers(vis, visual_model, nodes)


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
        mesh node of the ghost reuses the link mesh at the matching ``sources`` node.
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
    for obj, node, source in zip(ghost_model.geometryObjects, nodes, sources, strict=True):
        is_mesh = bool(obj.meshPath) or mesh_arrays(obj.geometry, faces=False) is not None
        path, of = vis[node].path.lower(), vis[source].path.lower()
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


__all__ = ["base_points", "load_ghost", "load_links"]

"""Lighter visual meshes: Collada as binary triangles, and vertex clustering for low detail.

``detail="full"`` draws the URDF's meshes; a Collada (``.dae``) file is converted when
the scene is built (:func:`collada_as_buffers`, with trimesh) into one binary triangle
mesh with its materials' colours per vertex, so that a browser does not parse Collada
(the larger part of a full-detail replay's load time, benchmarks/README.md).

``detail="low"`` replays draw each mesh of a robot's visual model as a
simplified triangle mesh: the vertices (already scaled by the URDF's mesh
scale when coal loaded them) are merged on a grid of cells, triangles that
collapse are dropped. The result is a plain coal ``BVHModelOBBRSS`` without a
mesh file, which Pinocchio's meshcat visualizer sends as a compact binary
triangle mesh in the geometry object's single colour (a Collada file's own
materials are lost).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.viewer.errors import ViewerError

#: Accepted values of ``detail``.
DETAILS = ("full", "low")
#: Cells per mesh (along its bounding box's diagonal) at ``detail="low"``.
LOW_CELLS = 40


def check_detail(detail: Any) -> str:
    """``detail`` if it is one of :data:`DETAILS`, else a :class:`ViewerError`."""
    if detail not in DETAILS:
        raise ViewerError(
            f"detail must be one of {list(DETAILS)}, got {detail!r}: 'full' draws the URDF's "
            "visual meshes, 'low' simplified meshes (smaller HTML replays)"
        )
    return str(detail)


def mesh_arrays(geometry: Any, faces: bool = True) -> tuple[np.ndarray, np.ndarray] | None:
    """Vertices (V, 3) [m] and triangles (F, 3) of a coal BVH mesh; None for other shapes.

    With ``faces=False`` the triangles are left out (an empty (0, 3) array).
    """
    import coal

    if not isinstance(geometry, coal.BVHModelBase) or geometry.num_tris == 0:
        return None
    vertices = np.asarray(geometry.vertices(), dtype=float).reshape(-1, 3)
    triangles = np.empty((geometry.num_tris if faces else 0, 3), dtype=np.int64)
    for k in range(len(triangles)):
        tri = geometry.tri_indices(k)
        triangles[k] = (tri[0], tri[1], tri[2])
    return vertices, triangles


def cluster_vertices(
    vertices: np.ndarray, faces: np.ndarray, cells: int = LOW_CELLS
) -> tuple[np.ndarray, np.ndarray]:
    """Simplify a triangle mesh by merging vertices on a grid.

    Parameters
    ----------
    vertices
        (V, 3) [m].
    faces
        (F, 3) vertex indices, counter-clockwise seen from outside.
    cells
        Grid cells along the bounding box's diagonal (more keeps more detail).

    Returns
    -------
    tuple
        Vertices (V', 3) [m] (the mean of each cell's vertices) and faces (F', 3)
        with the same winding; collapsed and repeated triangles are dropped.
    """
    V = np.asarray(vertices, dtype=float)
    F = np.asarray(faces, dtype=np.int64)
    diagonal = float(np.linalg.norm(np.ptp(V, axis=0))) if len(V) else 0.0
    if diagonal == 0.0 or len(F) == 0:
        return V, F
    cell = diagonal / cells
    keys = np.floor((V - V.min(axis=0)) / cell).astype(np.int64)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    merged = np.zeros((len(counts), 3))
    np.add.at(merged, inverse, V)
    merged /= counts[:, None]
    G = inverse[F]
    G = G[(G[:, 0] != G[:, 1]) & (G[:, 1] != G[:, 2]) & (G[:, 0] != G[:, 2])]
    _, first = np.unique(np.sort(G, axis=1), axis=0, return_index=True)
    return merged, G[np.sort(first)]


def low_detail(visual_model: pin.GeometryModel, cells: int = LOW_CELLS) -> pin.GeometryModel:
    """A copy of ``visual_model`` whose meshes are simplified (:func:`cluster_vertices`).

    Primitive shapes are kept. The simplified meshes carry no file path and a
    mesh scale of 1 (coal's vertices are already scaled).
    """
    import coal

    model = visual_model.copy()
    for obj in model.geometryObjects:
        arrays = mesh_arrays(obj.geometry)
        if arrays is None:
            continue
        V, F = cluster_vertices(*arrays, cells=cells)
        if len(F) == 0:
            continue
        bvh = coal.BVHModelOBBRSS()
        bvh.beginModel(len(F), len(V))
        bvh.addVertices(V)
        bvh.addTriangles(F)
        bvh.endModel()
        obj.geometry = bvh
        obj.meshPath = ""
        obj.meshScale = np.ones(3)
    return model


def collada_as_buffers(vis: Any, visual_model: pin.GeometryModel, nodes: list[str]) -> int:
    """Replace each Collada mesh at ``nodes`` by binary triangles with per-vertex colours.

    The geometry is the file's (trimesh, scene transforms applied, the URDF's mesh scale
    left to the node's transform as for the Collada file); the colours are its materials'.
    A file trimesh cannot read keeps Pinocchio's Collada node. Returns how many changed.
    """
    import meshcat.geometry as mg
    import trimesh

    changed = 0
    for obj, node in zip(visual_model.geometryObjects, nodes, strict=True):
        if not str(obj.meshPath).lower().endswith(".dae"):
            continue
        try:
            scene: Any = trimesh.load(obj.meshPath, force="scene")
            mesh = scene.to_geometry()
            mesh.merge_vertices()
            colours = np.asarray(mesh.visual.to_color().vertex_colors, dtype=float)
        except Exception:  # trimesh only lightens; Pinocchio's node stays
            continue
        rgb = np.broadcast_to(colours.reshape(-1, colours.shape[-1])[:, :3], mesh.vertices.shape)
        geometry = mg.TriangularMeshGeometry(mesh.vertices, mesh.faces, color=rgb / 255.0)
        vis[node].set_object(geometry, mg.MeshLambertMaterial(vertexColors=True))
        changed += 1
    return changed


__all__ = [
    "DETAILS",
    "LOW_CELLS",
    "check_detail",
    "cluster_vertices",
    "collada_as_buffers",
    "low_detail",
    "mesh_arrays",
]

"""Lighter visual meshes: Collada as binary triangles, and vertex clustering for low detail.

``detail="full"`` draws the URDF's meshes; a Collada (``.dae``) file is converted when
the scene is built (:func:`collada_as_buffers`, with trimesh) into one binary triangle
mesh whose faces are grouped by material, each group drawn in its material's colour, so
that a browser does not parse Collada (the larger part of a full-detail replay's load
time, benchmarks/README.md) and draws no colour per vertex (which roughly doubled the
cost of each frame of a software-rendering browser).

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


def collada_parts(path: str) -> tuple[np.ndarray, np.ndarray, list[tuple[int, int, int]], list]:
    """A Collada file as one triangle mesh sorted by colour (trimesh; scene transforms applied).

    Returns
    -------
    tuple
        Vertices (V, 3) [m, before the URDF's mesh scale], faces (F, 3), the groups
        ``(first face, face count, colour index)`` in face order, and the colours
        (RGBA 0-255, one per group) of the file's materials.
    """
    import trimesh

    scene: Any = trimesh.load(path, force="scene")
    by_colour: dict[tuple[int, ...], list[Any]] = {}
    for part in scene.dump():
        if not len(part.faces):
            continue
        colour = np.asarray(part.visual.to_color().vertex_colors, dtype=int).reshape(-1, 4)
        by_colour.setdefault(tuple(int(c) for c in colour[0]), []).append(part)
    vertices, faces, groups, colours = [], [], [], []
    count = first = 0
    for k, (rgba, parts) in enumerate(by_colour.items()):
        mesh: Any = trimesh.util.concatenate(parts)
        mesh.merge_vertices()
        vertices.append(mesh.vertices)
        faces.append(mesh.faces + count)
        groups.append((first, len(mesh.faces), k))
        colours.append(rgba)
        count, first = count + len(mesh.vertices), first + len(mesh.faces)
    if not faces:
        raise ValueError(f"{path} has no triangles")
    return np.concatenate(vertices), np.concatenate(faces), groups, colours


def grouped_mesh(
    vertices: np.ndarray, faces: np.ndarray, groups: list[tuple[int, int, int]], colours: list
) -> Any:
    """A meshcat object: one geometry whose face groups each have a Lambert material.

    ``groups``: ``(first face, face count, material index)``; ``colours``: RGBA 0-255 per
    material (a translucent one when alpha < 255). The browser draws each group with
    its material (three.js geometry groups), so the geometry carries no colour per vertex.
    """
    import meshcat.geometry as mg

    materials = [
        mg.MeshLambertMaterial(
            color=(r << 16) | (g << 8) | b, opacity=a / 255.0, transparent=a < 255
        )
        for r, g, b, a in colours
    ]
    geometry = mg.TriangularMeshGeometry(vertices, faces)
    rows = [{"start": 3 * f, "count": 3 * n, "materialIndex": int(m)} for f, n, m in groups]

    class GroupedMesh(mg.Mesh):
        def lower(self) -> dict[str, Any]:
            data = super().lower()
            data["geometries"][0]["data"]["groups"] = rows
            data["object"]["material"] = [m.uuid for m in materials]
            data["materials"] = [m.lower(data) for m in materials]
            return data

    return GroupedMesh(geometry, materials[0])


def collada_as_buffers(vis: Any, visual_model: pin.GeometryModel, nodes: list[str]) -> int:
    """Replace each Collada mesh at ``nodes`` by binary triangles, one group per material.

    The geometry is the file's (:func:`collada_parts`; the URDF's mesh scale left to the
    node's transform as for the Collada file), each of its materials' colours a Lambert
    material of a face group (:func:`grouped_mesh`). A file trimesh cannot read keeps
    Pinocchio's Collada node. Returns how many changed.
    """
    changed = 0
    for obj, node in zip(visual_model.geometryObjects, nodes, strict=True):
        if not str(obj.meshPath).lower().endswith(".dae"):
            continue
        try:
            parts = collada_parts(obj.meshPath)
        except Exception:  # trimesh only lightens; Pinocchio's node stays
            continue
        vis[node].set_object(grouped_mesh(*parts))
        changed += 1
    return changed


__all__ = [
    "DETAILS",
    "LOW_CELLS",
    "check_detail",
    "cluster_vertices",
    "collada_as_buffers",
    "collada_parts",
    "grouped_mesh",
    "low_detail",
    "mesh_arrays",
]

"""Meshcat objects of the scene: constraint surfaces and force arrows."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from flexjoint.system.constraints import Constraint
from flexjoint.system.shapes import Line, Plane, Sphere
from flexjoint.viewer import _geometry as geo

SURFACE_RGBA = (0.2, 0.7, 0.35, 0.2)
RING_RGB = (0.15, 0.6, 0.3)
FORCE_RGB = (1.0, 0.8, 0.0)
ACTUAL_RGB = (0.1, 0.1, 0.1)
DESIRED_RGB = (0.1, 0.75, 0.95)
GHOST_RGBA = (0.85, 0.85, 0.85, 0.45)


def hex_color(rgb: Sequence[float]) -> int:
    """``0xRRGGBB`` of an RGB(A) triple in [0, 1]."""
    r, g, b = (int(round(255 * float(c))) for c in rgb[:3])
    return (r << 16) + (g << 8) + b


def translation(x: float, y: float, z: float) -> np.ndarray:
    """Homogeneous translation (4, 4) [m]."""
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def draw_arrow(node: Any, radius: float) -> None:
    """A unit arrow along the local y axis under meshcat ``node`` (shaft + cone) [m]."""
    import meshcat.geometry as mg

    mat = mg.MeshLambertMaterial(color=hex_color(FORCE_RGB))
    node["shaft"].set_object(mg.Cylinder(0.8, radius), mat)
    node["shaft"].set_transform(translation(0, 0.4, 0))
    node["head"].set_object(mg.Cylinder(0.2, 0.0, 0.0, 2.5 * radius), mat)
    node["head"].set_transform(translation(0, 0.9, 0))


def ghost_mesh(node: Any, mesh_path: str, rgba: Sequence[float]) -> bool:
    """Give meshcat ``node`` the mesh file at ``mesh_path`` in one translucent colour.

    Pinocchio's visualizer keeps a Collada file's own materials (its material
    override does not reach meshcat 0.3's loader), so a translucent copy
    loads the file as a plain geometry with its own material. Other files
    (and primitives, ``mesh_path == ""``) are left as they are. Returns True
    when the node got the mesh.
    """
    import meshcat.geometry as mg

    loaders = {".dae": mg.DaeMeshGeometry, ".stl": mg.StlMeshGeometry, ".obj": mg.ObjMeshGeometry}
    loader = loaders.get(Path(mesh_path).suffix.lower()) if mesh_path else None
    if loader is None or not Path(mesh_path).is_file():
        return False
    material = mg.MeshLambertMaterial(
        color=hex_color(rgba), transparent=True, opacity=float(rgba[3])
    )
    node.set_object(loader.from_file(mesh_path), material)
    return True


def draw_constraint(
    node: Any,
    c: Constraint | None,
    X0: np.ndarray,
    plane: Any,
    reach: float,
    base: Sequence[np.ndarray] = (),
) -> None:
    """Draw constraint ``c`` under meshcat ``node``; nothing for a user constraint.

    A sphere becomes a ring when the point moves in a plane (``plane = (n, d)``
    from :func:`~flexjoint.viewer._geometry.plane_of_motion`), a translucent
    ball otherwise; a plane a translucent slab through the projection of
    ``X0`` (the constrained point, e.g. at a run's first state) [m], kept clear of
    the base: ``base`` holds the points (k, 3) [m] of each base-link geometry; those
    that reach across the plane are kept out (:func:`~flexjoint.viewer._geometry.plane_patch`);
    a line a thin cylinder through the foot of ``X0``. Sizes follow the arm's
    ``reach`` [m].
    """
    import meshcat.geometry as mg

    surface = mg.MeshLambertMaterial(
        color=hex_color(SURFACE_RGBA), transparent=True, opacity=SURFACE_RGBA[3]
    )
    thin = max(0.002, 0.006 * reach)
    size = 0.6 * reach
    T = np.eye(4)
    if isinstance(c, Sphere):
        d = None if plane is None else float(plane[0] @ c.center - plane[1])
        if plane is not None and d is not None and abs(d) < c.radius:
            n = plane[0]
            verts, faces = geo.torus_mesh(float(np.sqrt(c.radius**2 - d * d)), thin)
            ring = mg.MeshLambertMaterial(  # translucent: paths on the circle show through
                color=hex_color(RING_RGB), transparent=True, opacity=0.5
            )
            node.set_object(mg.TriangularMeshGeometry(verts, faces), ring)
            T[:3, :3] = geo.rotation_from_axis(n, 2)
            T[:3, 3] = c.center - d * n
        else:
            node.set_object(mg.Sphere(c.radius), surface)
            T[:3, 3] = c.center
    elif isinstance(c, Plane):
        foot = X0 - float(c.normal @ (X0 - c.point)) * c.normal
        heights = [(P - foot) @ c.normal for P in base]
        cut = [P for P, h in zip(base, heights, strict=True) if h.min() < thin and h.max() > -thin]
        pts = np.vstack(cut) if cut else None
        centre, R, (a, b) = geo.plane_patch(foot, c.normal, size / 2, pts, 0.02 * reach)
        node.set_object(mg.Box([a, b, thin]), surface)
        T[:3, :3] = R
        T[:3, 3] = centre
    elif isinstance(c, Line):
        node.set_object(mg.Cylinder(size, thin), mg.MeshLambertMaterial(color=hex_color(RING_RGB)))
        T[:3, :3] = geo.rotation_from_axis(c.direction, 1)
        T[:3, 3] = c.point + float(c.direction @ (X0 - c.point)) * c.direction
    else:
        return  # a user constraint: nothing to draw
    node.set_transform(T)

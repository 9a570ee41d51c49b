"""Scene arithmetic without meshcat: forces, arrows, rings, planarity, camera.

Everything here is plain numpy so that it is unit-tested without a browser
and imported without meshcat.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.system.constraints import Constraint
from flexjoint.system.shapes import Line, Plane, Sphere
from flexjoint.viewer.errors import ViewerError

#: meshcat's default camera: vertical field of view [deg].
CAMERA_FOV = 75.0
#: Smallest drawn arrow length [m] (a zero-length transform is singular).
MIN_ARROW = 1e-6
#: An automatic force arrow is this fraction of the arm's reach long at the reference force.
ARROW_REACH = 0.25
#: The reference force of an automatic arrow when the run's largest force is not known [N].
REFERENCE_FORCE = 10.0


def check_force_scale(force_scale: object) -> None:
    """Refuse a ``force_scale`` that is not None or a finite number > 0 [m/N]."""
    if force_scale is None:
        return
    ok = isinstance(force_scale, (int, float, np.floating)) and not isinstance(force_scale, bool)
    value = float(force_scale) if ok else math.nan  # type: ignore[arg-type]
    if not (math.isfinite(value) and value > 0):
        raise ViewerError(
            f"force_scale must be finite and > 0 [m/N] (or None: scaled to the arm), got "
            f"{force_scale!r}"
        )


def auto_force_scale(reach: float, largest_force: float = REFERENCE_FORCE) -> float:
    """Arrow length per newton [m/N] that draws ``largest_force`` [N] at a quarter of the reach."""
    force = largest_force if np.isfinite(largest_force) and largest_force > 0 else REFERENCE_FORCE
    return ARROW_REACH * float(reach) / float(force)


def reach_of(model: pin.Model, data: pin.Data, q0: np.ndarray) -> tuple[np.ndarray, float]:
    """The first joint's origin and the farthest any frame gets from it [m] (>= 5 cm)."""
    pin.forwardKinematics(model, data, q0)
    base = data.oMi[min(1, model.njoints - 1)].translation.copy()
    ids = range(len(model.frames))
    best = 0.0
    for q in [q0, *sample_configurations(model, 11, seed=1)]:
        X = frame_positions(model, data, q, ids)
        best = max(best, float(np.max(np.linalg.norm(X - base, axis=1))))
    return base, max(best, 0.05)


def constraint_from_description(desc: Mapping[str, Any]) -> Constraint | None:
    """Rebuild a built-in constraint from its ``describe()`` dictionary.

    Returns None for a user constraint (it cannot be rebuilt from a log).

    Raises
    ------
    ViewerError
        The dictionary has no ``"type"`` or ``"frame"``.
    """
    try:
        kind, frame = str(desc["type"]), str(desc["frame"])
    except (KeyError, TypeError):
        raise ViewerError(
            f"constraint description {desc!r} lacks 'type' or 'frame'; it should come from "
            "Constraint.describe()"
        ) from None
    if kind == "sphere":
        return Sphere(frame, desc["center"], float(desc["radius"]))
    if kind == "plane":
        return Plane(frame, desc["point"], desc["normal"])
    if kind == "line":
        return Line(frame, desc["point"], desc["direction"])
    return None


def constraint_dims(
    constraints: Sequence[Constraint | None], kappa: int | None, descs: Sequence[Any] = ()
) -> list[int | None]:
    """Rows of lambda per constraint; None where unknown (a user constraint in a log).

    A single unknown is inferred from ``kappa`` (the number of lambda columns).
    """
    dims: list[int | None] = []
    for i, c in enumerate(constraints):
        if c is not None:
            dims.append(c.dim)
        else:
            d = descs[i] if i < len(descs) else {}
            dim = d.get("dim") if isinstance(d, Mapping) else None
            dims.append(int(dim) if dim is not None else None)
    unknown = [i for i, d in enumerate(dims) if d is None]
    if len(unknown) == 1 and kappa is not None:
        dims[unknown[0]] = kappa - sum(d for d in dims if d is not None)
    return dims


def force_vectors(
    constraints: Sequence[Constraint | None],
    dims: Sequence[int | None],
    points: np.ndarray,
    lam: np.ndarray,
) -> list[np.ndarray | None]:
    """Contact force on the end effector per constraint, ``(dPhi/dX)^T lambda`` (3,) [N].

    For a :class:`~flexjoint.Sphere` this is ``2 (X - c) lambda``, for a
    :class:`~flexjoint.Plane` ``n lambda``. None where the constraint (or its
    rows) is unknown.

    Parameters
    ----------
    points
        Constrained points X (m, 3) [m], one per constraint.
    lam
        Multipliers (kappa,), rows stacked in constraint order.
    """
    out: list[np.ndarray | None] = []
    row = 0
    lam = np.asarray(lam, dtype=float).reshape(-1)
    for c, dim, X in zip(constraints, dims, points, strict=True):
        if dim is None:
            out.extend([None] * (len(constraints) - len(out)))
            break
        if c is None or row + dim > lam.size:
            out.append(None)
        else:
            out.append(c.gradient(np.asarray(X, dtype=float)).T @ lam[row : row + dim])
        row += dim
    return out


def rotation_from_axis(v: np.ndarray, axis: int) -> np.ndarray:
    """A rotation (3, 3) that maps unit vector ``e_axis`` to the direction of ``v``."""
    v = np.asarray(v, dtype=float)
    nrm = float(np.linalg.norm(v))
    e = np.eye(3)[axis]
    if nrm < 1e-15:
        return np.eye(3)
    return np.array(pin.Quaternion.FromTwoVectors(e, v / nrm).toRotationMatrix())


def arrow_matrix(origin: np.ndarray, force: np.ndarray | None, scale: float) -> np.ndarray:
    """Transform (4, 4) of a unit arrow (along its local y) drawn for ``force``.

    The arrow starts at ``origin`` [m], points along ``force``, and its local y
    is scaled to length ``scale * |force|`` [m] (``scale`` in [m/N]); a None
    or zero force gives a vanishing arrow of length :data:`MIN_ARROW`.
    """
    T = np.eye(4)
    T[:3, 3] = origin
    f = np.zeros(3) if force is None else np.asarray(force, dtype=float)
    length = max(scale * float(np.linalg.norm(f)), MIN_ARROW)
    T[:3, :3] = rotation_from_axis(f, 1) @ np.diag([1.0, length, 1.0])
    return T


def arrow_length(T: np.ndarray) -> float:
    """Length [m] of the arrow drawn by transform ``T`` (inverse of :func:`arrow_matrix`)."""
    return float(np.linalg.norm(np.asarray(T)[:3, 1]))


def torus_mesh(
    radius: float, tube: float, segments: int = 96, sides: int = 10
) -> tuple[np.ndarray, np.ndarray]:
    """A ring in the local x-y plane: vertices (V, 3) [m] and triangles (F, 3)."""
    u = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    v = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    U, V = np.meshgrid(u, v, indexing="ij")
    R = radius + tube * np.cos(V)
    verts = np.stack([R * np.cos(U), R * np.sin(U), tube * np.sin(V)], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(segments), np.arange(sides), indexing="ij")
    a = i * sides + j
    b = ((i + 1) % segments) * sides + j
    c = ((i + 1) % segments) * sides + (j + 1) % sides
    d = i * sides + (j + 1) % sides
    faces = np.concatenate([np.stack([a, b, c], -1), np.stack([a, c, d], -1)]).reshape(-1, 3)
    return verts, faces.astype(np.uint32)


def frame_positions(
    model: pin.Model, data: pin.Data, q: np.ndarray, ids: Sequence[int]
) -> np.ndarray:
    """World positions (len(ids), 3) [m] of frames ``ids`` at ``q``."""
    pin.framesForwardKinematics(model, data, q)
    return np.array([data.oMf[i].translation for i in ids]).reshape(len(ids), 3)


def sample_configurations(model: pin.Model, count: int, seed: int = 0) -> np.ndarray:
    """``count`` random configurations (count, nq) within the joint limits, clipped to +-pi."""
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    hi = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)
    return rng.uniform(lo, np.maximum(hi, lo), size=(count, model.nq))


def plane_of_motion(
    model: pin.Model, frame_id: int, samples: int = 8, tol: float = 1e-9
) -> tuple[np.ndarray, float] | None:
    """``(n, d)`` if frame ``frame_id`` always moves in the plane ``n . X = d``, else None.

    Tested on ``samples`` random configurations within the joint limits (fixed seed).
    """
    data = model.createData()
    cols, pts = [], []
    for q in sample_configurations(model, samples, seed=0):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        J = pin.getFrameJacobian(model, data, frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        cols.append(J[:3])
        pts.append(data.oMf[frame_id].translation.copy())
    U, s, _ = np.linalg.svd(np.hstack(cols))
    if s[0] < 1e-12 or s[-1] > tol * s[0]:
        return None
    n = U[:, -1]
    offsets = np.array(pts) @ n
    if np.ptp(offsets) > 1e-9 * max(1.0, float(np.max(np.abs(pts)))):
        return None
    return n, float(offsets.mean())


def sphere_outline(center: np.ndarray, radius: float, normal: np.ndarray | None) -> np.ndarray:
    """Points (k, 3) [m] spanning a sphere, or only its great circle normal to ``normal``."""
    c = np.asarray(center, dtype=float)
    if normal is None:
        return np.vstack([c + radius * np.eye(3), c - radius * np.eye(3)])
    R = rotation_from_axis(np.asarray(normal, dtype=float), 2)
    a = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    return c + radius * (np.outer(np.cos(a), R[:, 0]) + np.outer(np.sin(a), R[:, 1]))


def plane_patch(
    point: np.ndarray,
    normal: np.ndarray,
    half: float,
    base: np.ndarray | None = None,
    margin: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
    """The rectangle of a plane drawn around a point, kept clear of the arm's base.

    Parameters
    ----------
    point
        The constrained point (3,) [m]; the rectangle is centred on its projection
        onto the plane, unless the base is near.
    normal
        Unit normal (3,) of the plane (world frame).
    half
        Half the rectangle's side [m].
    base
        Points (k, 3) [m] of the arm's base links (world frame), or None. The
        rectangle ends ``margin`` before the nearest base point on the side
        facing the base (but always keeps ``0.1 half`` around the point).
    margin
        Clearance [m] between the rectangle and the base.

    Returns
    -------
    tuple
        Centre (3,) [m], rotation (3, 3) whose columns are the rectangle's side
        directions u, w and the normal, and the side lengths (along u, along w) [m].
    """
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    X = np.asarray(point, dtype=float)
    pts = None if base is None else np.asarray(base, dtype=float).reshape(-1, 3)
    u = np.zeros(3)
    if pts is not None and len(pts):
        towards = pts.mean(axis=0) - X
        u = towards - (towards @ n) * n
    if np.linalg.norm(u) < 1e-9:  # no base, or right above it: any in-plane direction
        u = np.cross(n, np.eye(3)[int(np.argmin(np.abs(n)))])
    u = u / np.linalg.norm(u)
    w = np.cross(n, u)
    front = half
    if pts is not None and len(pts):
        front = min(half, max(float(np.min((pts - X) @ u)) - margin, 0.1 * half))
    centre = X + 0.5 * (front - half) * u
    return centre, np.column_stack([u, w, n]), (front + half, 2.0 * half)


def camera_for(
    center: np.ndarray, radius: float, direction: np.ndarray, fov: float = CAMERA_FOV
) -> tuple[np.ndarray, np.ndarray]:
    """Camera target and position [m] so that a ball (center, radius) fills the view.

    ``direction`` points from the camera to the target.
    """
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    dist = 1.15 * max(radius, 1e-3) / np.tan(np.radians(fov) / 2)
    return np.asarray(center, dtype=float), np.asarray(center, dtype=float) - dist * d


def view_direction(normal: np.ndarray | None) -> np.ndarray:
    """Camera direction for a planar arm (along its normal, x to the right) or an oblique view."""
    if normal is None:
        return np.array([-1.0, 1.2, -0.6])
    n = np.asarray(normal, dtype=float)
    if abs(n[2]) > 0.95:  # horizontal plane: look down, tilted so the orbit is regular
        return np.array([0.0, 0.3, -1.0])
    if n @ np.array([0.0, 1.0, 0.0]) < 0 and abs(n[1]) > 0.5:
        n = -n
    return n


def meshcat_camera_position(target: np.ndarray, position: np.ndarray) -> list[float]:
    """Camera position relative to the target in meshcat's y-up ``rotated`` frame."""
    p = np.asarray(position, dtype=float) - np.asarray(target, dtype=float)
    return [float(p[0]), float(p[2]), float(-p[1])]


__all__ = [
    "ARROW_REACH",
    "CAMERA_FOV",
    "REFERENCE_FORCE",
    "arrow_length",
    "arrow_matrix",
    "auto_force_scale",
    "camera_for",
    "check_force_scale",
    "constraint_dims",
    "constraint_from_description",
    "force_vectors",
    "frame_positions",
    "meshcat_camera_position",
    "plane_of_motion",
    "plane_patch",
    "reach_of",
    "rotation_from_axis",
    "sample_configurations",
    "sphere_outline",
    "torus_mesh",
    "view_direction",
]

"""The meshcat scene of a constrained flexible-joint robot.

Scene tree (under meshcat's ``/meshcat``)::

    flexjoint/robot/visuals/<geometry>   the links at q_l (URDF visuals)
    flexjoint/ghost/visuals/<geometry>   translucent "rotor ghost" at q_m
    flexjoint/constraints/<i>            surface of constraint i
    flexjoint/force/<i>                  contact-force arrow of constraint i (the
                                         force on the surface, from the contact point)
    flexjoint/paths/actual_<k>, desired_<k>   end-effector paths of frame k

The robot visuals are loaded by Pinocchio's ``MeshcatVisualizer``; their
placements, the ghost and the arrows are computed here so that the live view
and the exported animation share one code path (:meth:`Viewer.placements`).
"""

from __future__ import annotations

import sys
import warnings
import webbrowser
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.exceptions import RobotModelError
from flexjoint.model.mesh_paths import check_package_dirs
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.model.sources import build_visual_model
from flexjoint.system.constrained_robot import ConstrainedRobot
from flexjoint.system.constraints import Constraint
from flexjoint.system.shapes import Sphere
from flexjoint.viewer import _geometry as geo
from flexjoint.viewer._drawing import (
    ACTUAL_RGB,
    DESIRED_RGB,
    draw_arrow,
    draw_constraint,
    hex_color,
    translation,
)
from flexjoint.viewer._links import base_points, load_ghost, load_links
from flexjoint.viewer._meshes import check_detail, low_detail
from flexjoint.viewer.errors import ViewerError

ROOT = "flexjoint"
ROBOT = f"{ROOT}/robot"
GHOST = f"{ROOT}/ghost"


def _import_meshcat() -> Any:
    try:
        with warnings.catch_warnings():  # meshcat imports a deprecated pyzmq API
            warnings.simplefilter("ignore", DeprecationWarning)
            import meshcat
            import meshcat.geometry  # noqa: F401
    except ImportError as exc:
        raise ViewerError(
            f"the viewer needs meshcat ({exc}); install it with pip install meshcat"
        ) from None
    return meshcat


class Viewer:
    """A browser view (meshcat) of a robot on its constraint surfaces.

    Parameters
    ----------
    system
        A :class:`~flexjoint.ConstrainedRobot` (robot + constraints) or a bare
        :class:`~flexjoint.FlexibleJointRobot`.
    constraints
        Constraints to draw instead of ``system``'s: objects or ``describe()``
        dictionaries (as stored in a run log); None entries draw nothing.
    port
        Web port on 127.0.0.1; None takes the first free one from 7000 on.
        A given busy port raises :class:`~flexjoint.viewer.errors.ViewerError`.
    open_browser
        Open the page in the default browser (False on headless machines).
    server
        False: no server, the scene is kept in this process (for
        :meth:`static_html` only, e.g. an HTML export).
    ghost
        Show the rotor ghost (switch later with :meth:`show_ghost`).
    ghost_exaggeration
        The ghost is drawn at ``q_l + g (q_m - q_l)``; 1 draws the true rotor angles.
        For an arm moving in a plane the ghost sits a little behind that plane
        (4 % of the reach, away from the default camera; ``ghost_offset`` [m])
        so that it does not flicker through the links it overlaps.
    force_scale
        Arrow length per newton of contact force [m/N]; None (default): scaled to the
        arm, a quarter of its reach for 10 N (:func:`~._geometry.auto_force_scale`; a
        replay scales it to the run's largest force). The arrow is the force the tool
        applies on the surface, drawn from the contact point into the surface (outside
        the links; the surfaces are translucent).
    kappa
        Number of lambda columns (only needed for a user constraint read from a log).
    quiet
        Do not print the URL.
    detail
        ``"full"``: the URDF's visual meshes; ``"low"``: simplified meshes in one
        colour per link (:func:`~flexjoint.viewer._meshes.low_detail`), for small
        HTML replays.
    package_dirs
        More folders to search for ``package://`` meshes (after the URDF's folder and
        its ancestors and ``ROS_PACKAGE_PATH``; :mod:`flexjoint.model.mesh_paths`).
    """

    def __init__(
        self,
        system: ConstrainedRobot | FlexibleJointRobot,
        *,
        constraints: Sequence[Constraint | Mapping[str, Any] | None] | None = None,
        port: int | None = None,
        open_browser: bool = True,
        server: bool = True,
        ghost: bool = True,
        ghost_exaggeration: float = 1.0,
        force_scale: float | None = None,
        kappa: int | None = None,
        quiet: bool = False,
        detail: str = "full",
        package_dirs: Sequence[str] = (),
    ) -> None:
        meshcat = _import_meshcat()
        if isinstance(system, ConstrainedRobot):
            robot = system.robot
            given: Sequence[Any] = system.constraints if constraints is None else constraints
        elif isinstance(system, FlexibleJointRobot):
            robot, given = system, constraints or ()
        else:
            raise ViewerError(
                "Viewer needs a ConstrainedRobot or FlexibleJointRobot, got "
                f"{type(system).__name__}"
            )
        geo.check_force_scale(force_scale)
        if not np.isfinite(ghost_exaggeration):
            raise ViewerError(f"ghost_exaggeration must be finite, got {ghost_exaggeration!r}")
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        descs = [c if isinstance(c, Mapping) else {} for c in given]
        self.constraints: list[Constraint | None] = [
            geo.constraint_from_description(c) if isinstance(c, Mapping) else c for c in given
        ]
        self.constraint_frames = [
            str(c.frame if isinstance(c, Constraint) else (c or {}).get("frame", "")) for c in given
        ]
        self.constraint_ids = [robot.frame_id(f) for f in self.constraint_frames]
        self.dims = geo.constraint_dims(self.constraints, kappa, descs)
        self.detail, self.package_dirs = check_detail(detail), check_package_dirs(package_dirs)
        self.force_scale_auto, self.force_scale = force_scale is None, float(force_scale or 0)
        self.ghost_exaggeration = float(ghost_exaggeration)
        frames = list(dict.fromkeys(self.constraint_frames)) or [self.model.frames[-1].name]
        self.path_frames = frames
        self.path_ids = [robot.frame_id(f) for f in frames]

        if server:
            from flexjoint.viewer._server import start_server
            from flexjoint.viewer._window import server_window

            self.window: Any = server_window(start_server(port))
        else:
            from flexjoint.viewer._window import RecordingWindow

            self.window = RecordingWindow()
        self.vis = meshcat.Visualizer(window=self.window)
        self._closed = False
        try:
            self._build(ghost)
        except BaseException:
            self.close()
            raise
        self.q = robot.neutral()
        self.display(self.q)
        if self.url and not quiet:
            print(f"flexjoint viewer: {self.url}", file=sys.stderr)
        if self.url and open_browser:
            webbrowser.open(self.url, new=2)

    # ------------------------------------------------------------ building
    def _build(self, ghost: bool) -> None:
        self.reach_center, self.reach = geo.reach_of(self.model, self.data, self.robot.neutral())
        if self.force_scale_auto:
            self.force_scale = geo.auto_force_scale(self.reach)
        plane = geo.plane_of_motion(self.model, self.path_ids[0]) if self.model.nv else None
        self.plane_normal = None if plane is None else plane[0]
        self.plane_offset = 0.0 if plane is None else plane[1]
        view = geo.view_direction(self.plane_normal)
        self.ghost_offset = (
            np.zeros(3) if plane is None else 0.04 * self.reach * view / np.linalg.norm(view)
        )
        self.path_offset = -0.5 * self.ghost_offset  # in front of a circle's ring, not inside
        # the camera first: a browser gets it before the (possibly large) meshes
        target, position = geo.camera_for(self.reach_center, self.reach, view)
        self.set_camera(target, position)
        self.vis[ROOT].delete()
        try:
            if self.robot.source is None:
                raise RobotModelError("it has no source to read visuals from")
            full = build_visual_model(self.robot.source, self.package_dirs)
        except RobotModelError as exc:
            raise ViewerError(
                f"cannot show robot {self.robot.name!r}: {exc}; load it with load_urdf, "
                "load_example_robot or load_iris so that its visuals can be found"
            ) from None
        self.visual_model = full if self.detail == "full" else low_detail(full)
        self.visual_data = self.visual_model.createData()
        load_links(self.vis, self.model, self.visual_model, ROBOT, self.detail)
        self.visual_nodes = [f"{ROBOT}/visuals/{o.name}" for o in self.visual_model.geometryObjects]
        self.ghost_nodes = [f"{GHOST}/visuals/{o.name}" for o in self.visual_model.geometryObjects]
        load_ghost(self.vis, self.model, self.visual_model, self.ghost_nodes, self.visual_nodes)
        self.ghost_visible = True
        self.show_ghost(ghost)
        self.draw_surfaces(self.robot.neutral())
        self.force_nodes: list[str | None] = []
        for i, c in enumerate(self.constraints):
            if self.dims[i] is None or c is None:
                self.force_nodes.append(None)
                continue
            self.force_nodes.append(f"{ROOT}/force/{i}")
            draw_arrow(self.vis[f"{ROOT}/force/{i}"], max(0.004, 0.01 * self.reach))

    def draw_surfaces(self, q: np.ndarray) -> None:
        """Draw the constraint surfaces around the constrained points at ``q`` (n,) [rad or m].

        A table (:class:`~flexjoint.Plane`) is centred on the point's projection
        onto it, a :class:`~flexjoint.Line` on the point's foot on it; spheres do
        not depend on ``q``. :func:`~flexjoint.viewer.animate` draws them at the
        run's first state.
        """
        q = self.robot.check_q(q, "q")
        X0 = geo.frame_positions(self.model, self.data, q, self.constraint_ids)
        plane = None if self.plane_normal is None else (self.plane_normal, self.plane_offset)
        base = base_points(self.model, self.data, self.visual_model, self.visual_data, q)
        for i, c in enumerate(self.constraints):
            node = self.vis[f"{ROOT}/constraints/{i}"]
            draw_constraint(node, c, X0[i], plane, self.reach, base)
        self.surface_points = X0

    # ------------------------------------------------------------ state
    @property
    def url(self) -> str | None:
        """The page's address (``http://127.0.0.1:PORT/static/``), None offline."""
        return getattr(self.window, "web_url", None)

    def points(self, q: np.ndarray) -> np.ndarray:
        """Constrained points (m, 3) [m] at ``q``, one per constraint."""
        return geo.frame_positions(self.model, self.data, q, self.constraint_ids)

    def path_points(self, qs: np.ndarray) -> np.ndarray:
        """Path-frame positions (N, k, 3) [m] for configurations ``qs`` (N, n)."""
        qs = np.atleast_2d(np.asarray(qs, dtype=float))
        return np.array([geo.frame_positions(self.model, self.data, q, self.path_ids) for q in qs])

    def forces(self, q: np.ndarray, lam: np.ndarray) -> list[np.ndarray | None]:
        """Contact forces (3,) [N] per constraint at ``q`` for multipliers ``lam`` (kappa,)."""
        return geo.force_vectors(self.constraints, self.dims, self.points(q), lam)

    def placements(
        self, q: np.ndarray, qm: np.ndarray | None = None, lam: np.ndarray | None = None
    ) -> dict[str, np.ndarray]:
        """Node transforms (4, 4) for links at ``q``, ghost at ``qm``, arrows for ``lam``.

        Parameters
        ----------
        q
            Link angles (n,) [rad or m].
        qm
            Link-side rotor angles (n,); None leaves the ghost out.
        lam
            Multipliers (kappa,); None leaves the arrows out.
        """
        out: dict[str, np.ndarray] = {}
        model, data, gm, gd = self.model, self.data, self.visual_model, self.visual_data
        q = np.asarray(q, dtype=float)
        pin.forwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, gm, gd)
        for node, obj, M in zip(self.visual_nodes, gm.geometryObjects, gd.oMg, strict=True):
            out[node] = M.homogeneous @ np.diag([*obj.meshScale, 1.0])
        if lam is not None:
            pin.updateFramePlacements(model, data)
            X = np.array([data.oMf[i].translation for i in self.constraint_ids]).reshape(-1, 3)
            forces = geo.force_vectors(self.constraints, self.dims, X, lam)
            for arrow, x, f in zip(self.force_nodes, X, forces, strict=True):
                if arrow is not None:
                    out[arrow] = geo.arrow_matrix(x, None if f is None else -f, self.force_scale)
        if qm is not None:
            qg = q + self.ghost_exaggeration * (np.asarray(qm, dtype=float) - q)
            pin.forwardKinematics(model, data, qg)
            pin.updateGeometryPlacements(model, data, gm, gd)
            for node, obj, M in zip(self.ghost_nodes, gm.geometryObjects, gd.oMg, strict=True):
                out[node] = M.homogeneous @ np.diag([*obj.meshScale, 1.0])
                out[node][:3, 3] += self.ghost_offset
        return out

    def display(
        self, q: np.ndarray, qm: np.ndarray | None = None, lam: np.ndarray | None = None
    ) -> None:
        """Show links at ``q`` (n,), the ghost at ``qm`` (n,) and force arrows for ``lam``.

        ``qm`` defaults to ``q`` (no deflection); ``lam`` to zero (no arrows).
        """
        q = self.robot.check_q(q, "q")
        qm = q if qm is None else self.robot.check_q(qm, "qm")
        lam = np.zeros(sum(d or 0 for d in self.dims)) if lam is None else np.asarray(lam, float)
        self.q, self.qm, self.lam = q, qm, lam
        for node, T in self.placements(q, qm if self.ghost_visible else None, lam).items():
            self.vis[node].set_transform(T)

    def show_ghost(self, visible: bool = True) -> None:
        """Switch the rotor ghost on or off."""
        self.ghost_visible = bool(visible)
        self.vis[GHOST].set_property("visible", self.ghost_visible)
        if self.ghost_visible and hasattr(self, "q"):
            for node, T in self.placements(self.q, self.qm).items():
                if node.startswith(GHOST):
                    self.vis[node].set_transform(T)

    def set_paths(self, actual: np.ndarray | None, desired: np.ndarray | None = None) -> None:
        """Draw end-effector paths: arrays (N, k, 3) or (N, 3) [m] (k path frames).

        For a planar arm the lines are drawn 2 % of the reach towards the
        default camera, so that a ring on the same circle does not hide them.
        """
        import meshcat.geometry as mg

        for name, pts, rgb in (("actual", actual, ACTUAL_RGB), ("desired", desired, DESIRED_RGB)):
            if pts is None:
                continue
            arr = np.asarray(pts, dtype=float)
            arr = arr[:, None, :] if arr.ndim == 2 else arr
            for k in range(arr.shape[1]):
                node = self.vis[f"{ROOT}/paths/{name}_{k}"]
                if len(arr) < 2:
                    node.delete()
                    continue
                xyz = arr[:, k, :] + self.path_offset
                geom = mg.PointsGeometry(xyz.T.astype(np.float32))
                material = mg.LineBasicMaterial(color=hex_color(rgb), linewidth=2)
                node.set_object(mg.Line(geom, material))

    def set_camera(self, target: np.ndarray, position: np.ndarray) -> None:
        """Look from ``position`` at ``target`` (world frame, z up) [m]; orbiting stays possible.

        meshcat's orbit controls always look at the origin of the page, so the
        scene (with the grid and axes) is shifted by ``-target`` instead.
        """
        self.camera = (np.asarray(target, dtype=float), np.asarray(position, dtype=float))
        self.vis["/Cameras/default/rotated/<object>"].set_property(
            "position", geo.meshcat_camera_position(target, position)
        )
        shift = translation(*(-np.asarray(target, dtype=float)))
        for node in ("/meshcat", "/Grid", "/Axes"):
            self.vis[node].set_transform(shift)

    def fit_camera(self, qs: np.ndarray) -> None:
        """Aim the camera at the motion of configurations ``qs`` (N, n)."""
        ids = list(range(1, len(self.model.frames)))
        pts = np.concatenate(
            [geo.frame_positions(self.model, self.data, q, ids) for q in np.atleast_2d(qs)]
        )
        outline = [
            geo.sphere_outline(c.center, c.radius, self.plane_normal)
            for c in self.constraints  # a sphere (or the circle) the arm moves on stays in view
            if isinstance(c, Sphere) and c.radius < 2 * self.reach
        ]
        every = np.vstack([pts, *outline])
        center = 0.5 * (every.min(axis=0) + every.max(axis=0))
        radius = max(
            1.25 * float(np.max(np.linalg.norm(pts - center, axis=1))),  # links have thickness
            max((float(np.max(np.linalg.norm(o - center, axis=1))) for o in outline), default=0),
            0.5 * self.reach,
        )
        target, position = geo.camera_for(center, radius, geo.view_direction(self.plane_normal))
        self.set_camera(target, position)

    # ------------------------------------------------------------ output
    def static_html(self) -> str:
        """A self-contained HTML page of the current scene (and animation, if set)."""
        return str(self.window.get_scene())

    def close(self) -> None:
        """Stop the server (if any); the browser page stops updating."""
        if not self._closed:
            self._closed = True
            self.window.close()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Viewer({self.robot.name!r}, url={self.url!r}, ghost={self.ghost_visible})"


__all__ = ["Viewer"]

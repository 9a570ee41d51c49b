"""Replays of saved runs: in the browser, or as a self-contained HTML file.

Both build the same meshcat ``Animation`` of the whole motion (links,
rotor ghost, force arrows) over a static scene (constraint surfaces, the
desired and actual end-effector paths). The HTML file is meshcat's static
page with that animation inside; it opens from ``file://`` without Python.
Each mesh is stored in it once and large parts are compressed
(:func:`~flexjoint.viewer._window.scene_html`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from flexjoint.exceptions import AssumptionWarning, FlexJointError
from flexjoint.files import write_text
from flexjoint.loop.runlog import RunLog
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.viewer import _geometry as geo
from flexjoint.viewer.errors import ViewerError
from flexjoint.viewer.viewer import GHOST, ROOT, Viewer

#: Scene node that holds the animation command (browsers ignore the path).
ANIMATION_NODE = "/flexjoint_animation"

#: Starts the animation (loaded paused, so that nothing is drawn per frame while
#: the meshes load) after the page's first two frames, once every mesh is in
#: (``flexjoint_ready``, see :func:`~flexjoint.viewer._window.scene_html`), or
#: after 30 s in any case.
RESTART_JS = """<script>
(function () {
    var tries = 0;
    var timer = setInterval(function () {
        tries += 1;
        if (tries > 2400) { clearInterval(timer); return; }
        if (typeof viewer === "undefined" || !(viewer.animator.duration > 0)) { return; }
        var waiting = typeof flexjoint_ready !== "undefined" && !flexjoint_ready;
        if (waiting && tries < 600) { return; }
        clearInterval(timer);
        requestAnimationFrame(function () { requestAnimationFrame(function () {
            viewer.animator.reset();
            viewer.animator.play();
        }); });
    }, 50);
})();
</script>
"""


def _as_log(log: RunLog | str | Path) -> RunLog:
    if isinstance(log, RunLog):
        return log
    if isinstance(log, (str, Path)):
        return RunLog.load(log)
    raise ViewerError(f"expected a RunLog or the path of a .npz run log, got {type(log).__name__}")


def viewer_for_log(
    log: RunLog | str | Path,
    *,
    robot: FlexibleJointRobot | None = None,
    repair_inertia: bool = False,
    **viewer_kwargs: Any,
) -> Viewer:
    """A :class:`Viewer` of the robot and constraints recorded in a run log.

    Parameters
    ----------
    log
        The run (or its ``.npz`` path); its metadata must hold ``"robot"`` (a
        :class:`~flexjoint.model.robot.RobotSource` dictionary) and ``"constraints"``.
        Frames the run's robot had beyond its source (``model.addFrame`` in code,
        metadata ``"added_frames"``) are added to the rebuilt robot.
    robot
        Show this robot instead of rebuilding it from the log (e.g. the run's own
        robot object); its joints must be the log's.
    repair_inertia
        Rebuild the robot with its unphysical inertias repaired even if the run did
        not record it (a URDF changed since; :func:`~flexjoint.model.loading.load_urdf`).
    **viewer_kwargs
        Passed to :class:`Viewer` (``server``, ``port``, ``open_browser``,
        ``package_dirs``, ``force_scale`` ...).

    Raises
    ------
    ViewerError
        The log does not say which robot it ran, or that robot cannot be rebuilt,
        or ``robot`` has other joints than the log.
    """
    from flexjoint.model.loading import load_robot
    from flexjoint.model.sources import add_frames

    log = _as_log(log)
    meta = log.metadata
    kappa = int(log.lam.shape[1]) if log.lam.ndim == 2 else None
    constraints = list(meta.get("constraints", []))
    names = meta.get("joint_names")
    if robot is not None:
        if not isinstance(robot, FlexibleJointRobot):
            raise ViewerError(f"robot must be a FlexibleJointRobot, got {type(robot).__name__}")
        if names is not None and list(names) != list(robot.joint_names):
            raise ViewerError(
                f"the run log's joints {list(names)} differ from the given robot's "
                f"{list(robot.joint_names)}; pass the robot the run used"
            )
        return Viewer(robot, constraints=constraints, kappa=kappa, **viewer_kwargs)
    source = meta.get("robot")
    if not isinstance(source, Mapping) or source.get("kind") in (None, "unknown"):
        raise ViewerError(
            f"the run log has no usable robot source (metadata 'robot' = {source!r}); record runs "
            "of robots loaded with load_iris/load_example_robot/load_urdf to replay them"
        )
    if repair_inertia:
        source = {**source, "repair_inertia": True}
    try:
        with warnings.catch_warnings():  # what the load assumed was said when the run ran
            warnings.simplefilter("ignore", AssumptionWarning)
            robot = load_robot(source)
    except FlexJointError as exc:
        raise ViewerError(
            f"cannot rebuild the run's robot from {dict(source)!r}: {exc}; is the URDF still there?"
        ) from None
    try:
        add_frames(robot.model, meta.get("added_frames", ()))
    except FlexJointError as exc:
        raise ViewerError(f"cannot re-add the frames the run added in code: {exc}") from None
    if names is not None and list(names) != list(robot.joint_names):
        raise ViewerError(
            f"the run log's joints {list(names)} differ from the rebuilt robot's "
            f"{list(robot.joint_names)}; replay it with the flexjoint version that wrote it"
        )
    for desc in constraints:
        frame = desc.get("frame") if isinstance(desc, Mapping) else None
        if frame is not None and not robot.model.existFrame(str(frame).split("@")[0]):
            raise ViewerError(
                f"the run's constraint frame {frame!r} is not on the robot rebuilt from its source "
                "(added in code by a flexjoint that did not record it?); pass robot= the run's "
                "robot object, or re-run the simulation with this flexjoint"
            )
    return Viewer(robot, constraints=constraints, kappa=kappa, **viewer_kwargs)


#: The most animation frames a replay makes.
MAX_FRAMES = 1_000_000


def _frame_rows(t: np.ndarray, fps: float, speed: float) -> np.ndarray:
    """Log row shown at each animation frame (frame k shows run time ``t0 + k speed / fps``)."""
    if len(t) == 0:
        raise ViewerError("the run log is empty; there is nothing to replay")
    duration = float(t[-1] - t[0])
    count = duration * fps / speed if speed > 0 else math.inf
    if not count < MAX_FRAMES:
        raise ViewerError(
            f"fps {fps:g} at speed {speed:g} gives {count:.3g} frames for {duration:g} s of run, "
            f"more than {MAX_FRAMES}; lower --fps or raise --speed"
        )
    frames = int(math.floor(count + 1e-9)) + 1
    times = t[0] + np.arange(frames) * (speed / fps)
    rows = np.searchsorted(t, times - 1e-12)
    rows = np.minimum(rows, len(t) - 1)
    if rows[-1] != len(t) - 1:  # always end on the final state
        rows = np.append(rows, len(t) - 1)
    return rows


def _quaternion_xyzw(R: np.ndarray) -> list[float]:
    import pinocchio as pin

    q = pin.Quaternion(R)
    return [float(q.x), float(q.y), float(q.z), float(q.w)]


def animate(
    viewer: Viewer,
    log: RunLog | str | Path,
    *,
    fps: float = 30.0,
    speed: float = 1.0,
    play: bool = True,
    loop: bool = False,
) -> Any:
    """Put the whole run into ``viewer`` as a meshcat animation; returns the ``Animation``.

    Also draws the constraint surfaces around the constrained points at the
    first state, the desired and actual end-effector paths, shows the first
    state, and aims the camera at the motion.

    Parameters
    ----------
    fps
        Animation frames per second of playback [1/s].
    speed
        Run seconds per playback second (2 plays twice as fast).
    play
        Start playing when the page loads.
    loop
        Repeat (many times) instead of playing once.
    """
    from meshcat.animation import Animation

    log = _as_log(log)
    if not (np.isfinite(fps) and fps > 0):
        raise ViewerError(f"fps must be finite and > 0 [1/s], got {fps!r}")
    if not (speed is not None and np.isfinite(speed) and speed > 0):
        raise ViewerError(f"replay speed must be finite and > 0, got {speed!r} (1 = real time)")
    t, q, qm, lam = log.t, log.q, log.qm, log.lam
    rows = _frame_rows(t, float(fps), float(speed))
    stride = max(1, len(t) // 4000)
    if viewer.force_scale_auto:  # the run's largest force at a quarter of the reach
        largest = max(
            (
                float(np.linalg.norm(f))
                for r in rows
                for f in viewer.forces(q[r], lam[r])
                if f is not None
            ),
            default=0.0,
        )
        viewer.force_scale = geo.auto_force_scale(viewer.reach, largest)
    viewer.draw_surfaces(q[0])
    viewer.set_paths(viewer.path_points(q[::stride]), viewer.path_points(log.q_des[::stride]))
    viewer.fit_camera(q[rows[:: max(1, len(rows) // 50)]])
    viewer.display(q[0], qm[0], lam[0])
    anim = Animation(default_framerate=fps)
    scaled = {n for n in viewer.force_nodes if n is not None}
    for obj, node in zip(viewer.visual_model.geometryObjects, viewer.visual_nodes, strict=True):
        if not np.allclose(obj.meshScale, 1.0):
            scaled.update({node, node.replace(f"{ROOT}/robot", GHOST)})
    for k, row in enumerate(rows):
        frame = anim.at_frame(viewer.vis, k)
        for node, T in viewer.placements(q[row], qm[row], lam[row]).items():
            fv = frame[node]
            scale = np.linalg.norm(T[:3, :3], axis=0)
            fv.set_property("position", "vector3", [float(x) for x in T[:3, 3]])
            fv.set_property("quaternion", "quaternion", _quaternion_xyzw(T[:3, :3] / scale))
            if node in scaled:
                fv.set_property("scale", "vector3", [float(s) for s in scale])
    from meshcat.commands import SetAnimation

    class LateAnimation(SetAnimation):
        """The animation command, kept at a scene node made last.

        meshcat keeps an animation at the tree's root, which a browser gets
        first, before the meshes it animates; this one arrives last.
        """

        def lower(self) -> dict[str, Any]:
            return {**super().lower(), "path": ANIMATION_NODE}

    viewer.window.send(LateAnimation(anim, play=play, repetitions=1000 if loop else 1))
    return anim


def write_replay_html(
    log: RunLog | str | Path,
    path: str | Path,
    *,
    fps: float = 30.0,
    speed: float = 1.0,
    loop: bool = False,
    detail: str = "full",
    **viewer_kwargs: Any,
) -> Path:
    """Write a self-contained HTML replay of a run (opens from ``file://``, no Python).

    Parameters
    ----------
    log
        The run, or its ``.npz`` path.
    path
        Output ``.html`` file (folders are created).
    fps
        Animation frames per second [1/s].
    speed
        Run seconds per playback second.
    loop
        Repeat the animation instead of playing it once.
    detail
        ``"full"`` (the URDF's meshes) or ``"low"`` (simplified meshes, one colour
        per link: a much smaller file that opens faster).
    **viewer_kwargs
        Passed to :func:`viewer_for_log` (``robot``, ``repair_inertia``) and
        :class:`Viewer` (``ghost``, ``ghost_exaggeration``, ``force_scale``, ``package_dirs``).

    Returns
    -------
    Path
        The written file.

    Notes
    -----
    Each mesh is stored once (the rotor ghost reuses the links' meshes) and
    large parts are gzip-compressed; the page needs a browser with
    ``DecompressionStream`` (Chrome/Edge 80, Firefox 113, Safari 16.4 or newer).
    """
    viewer = viewer_for_log(log, server=False, open_browser=False, detail=detail, **viewer_kwargs)
    animate(viewer, log, fps=fps, speed=speed, loop=loop, play=False)  # RESTART_JS plays it
    out = Path(path)
    page = viewer.static_html()
    # The first frame (shader compilation, mesh parsing) can take longer than a
    # short run: start the animation once the page has drawn itself.
    page = page.replace("</body>", RESTART_JS + "</body>", 1)
    return write_text(out, page)  # atomic: a failed write keeps the previous file


def replay(
    log: RunLog | str | Path,
    *,
    speed: float = 1.0,
    fps: float = 30.0,
    port: int | None = None,
    open_browser: bool = True,
    loop: bool = False,
    **viewer_kwargs: Any,
) -> Viewer:
    """Play a saved run in the browser; returns the :class:`Viewer` (close it when done).

    The page plays the run as a meshcat animation from the moment it opens
    (its "Animations" controls pause, rewind and scrub). The page is served
    while the returned viewer (and this Python process) lives.

    Parameters
    ----------
    speed
        Run seconds per playback second.
    port, open_browser
        As for :class:`Viewer`.
    **viewer_kwargs
        Passed to :func:`viewer_for_log` (``robot``: show this robot object; ``detail``)
        and :class:`Viewer`.
    """
    viewer = viewer_for_log(log, port=port, open_browser=False, **viewer_kwargs)
    try:
        animate(viewer, log, fps=fps, speed=speed, loop=loop)
    except BaseException:
        viewer.close()
        raise
    if open_browser and viewer.url:
        import webbrowser

        webbrowser.open(viewer.url, new=2)
    return viewer


__all__ = ["animate", "replay", "viewer_for_log", "write_replay_html"]

"""Any arm on a surface in one call: :func:`arm_scenario` (``flexjoint simulate --robot``).

The arm (an example-robot-data name, a URDF path or a robot) gets a tool frame
(:func:`~.arm_tool.pick_tool`), a start where the tool on the surface is well
conditioned (:func:`~.arm_start.starts`), a plane (a table) or a sphere under the tool
there, a reference that moves every free joint smoothly by :data:`~.arm_start.MOTION` while the
force ramps smoothly to its value, gains designed for the arm and the period
(``gains="auto"``, docs/gain_design.md), the truth as the plant and the
two-stage controller (17) + (20) on its own copy of the model. docs/arms.md has
the table of every serial arm of example-robot-data run this way.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from flexjoint.controllers.errors import NoGainsError
from flexjoint.controllers.recipe import two_stage
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.trajectories import Polynomial
from flexjoint.controllers.tuning.design import design_gains
from flexjoint.controllers.tuning.period import no_gains_at
from flexjoint.exceptions import ControllerError, RobotModelError
from flexjoint.loop.simulation import check_run_size
from flexjoint.model.errors import TorqueLimitError, UnknownNameError
from flexjoint.model.loading import load_example_robot, load_urdf
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.model.saturation import check_start_limits
from flexjoint.plant.plant import Plant
from flexjoint.scenarios.arm_cache import (
    cached_arm,
    cached_start,
    keep_start,
    source_key,
    start_key,
)
from flexjoint.scenarios.arm_rigid import rigid_joints, with_rigid
from flexjoint.scenarios.arm_start import SPHERE_RADIUS, starts, surface_normal, surface_record
from flexjoint.scenarios.arm_tool import ToolChoice, pick_tool
from flexjoint.scenarios.base import Built
from flexjoint.scenarios.errors import ScenarioError
from flexjoint.scenarios.link_geometry import run_clearance
from flexjoint.system.constrained_robot import ConstrainedRobot

#: The surfaces a tool can press on.
SURFACES: tuple[str, ...] = ("plane", "sphere")
#: The force ramps from 0 to its value over this time [s] (9th-order smoothstep).
FORCE_RAMP = 0.5
#: The largest force accepted [N] (beyond any drive; larger ones overflow the design).
MAX_FORCE = 1e9
#: The largest gain margin accepted (larger ones overflow the design's arithmetic).
MAX_MARGIN = 1e6
#: Default simulated time [s], and the settle window's start as a fraction of the run.
DURATION = 3.0
SETTLE_FRACTION = 5.0 / 6.0


def load_arm(
    robot: FlexibleJointRobot | str | Path,
    *,
    drives: Any = None,
    repair_inertia: bool = False,
    package_dirs: Sequence[str] = (),
    period: float = 1e-3,
) -> FlexibleJointRobot:
    """A robot from an example-robot-data name (default locks), a URDF path, or a copy of it.

    A given robot is copied (its own model copy), so a tool frame the scenario adds
    (:func:`~.arm_tool.pick_tool`) never changes the caller's robot.

    Drives: ``drives`` (a drive table path, or as for :func:`~flexjoint.model.loading.load_urdf`),
    else a URDF's sidecar ``<stem>.drives.toml`` if there is one, else the generic drives
    scaled to the arm for ``period`` (:mod:`flexjoint.model.generic_drives`; the run log's
    metadata ``drives`` says which). ``repair_inertia`` and ``package_dirs`` are those of
    :func:`~flexjoint.model.loading.load_urdf`.

    Raises
    ------
    RobotModelError
        Not a robot, a known name or an existing ``.urdf`` file (the message says which
        names exist); or the robot has no moving joint.
    """
    from flexjoint.model.mesh_paths import check_package_dirs

    dirs = check_package_dirs(package_dirs)
    if isinstance(robot, FlexibleJointRobot):
        return robot.with_drives(robot.drives)  # a copy: the caller's model stays as it was
    if not isinstance(robot, (str, Path)) or not str(robot):
        raise RobotModelError(
            f"robot must be an example-robot-data name, a URDF path or a FlexibleJointRobot, "
            f"got {robot!r}"
        )
    text = str(robot)
    if text.endswith(".urdf") or Path(text).is_file():
        return load_urdf(
            Path(text),
            drives,
            default_drives=True,  # said by the CLI and recorded in the run log
            repair_inertia=repair_inertia,
            package_dirs=dirs,
            period=period,
        )
    try:
        return load_example_robot(text, drives)
    except UnknownNameError:
        raise
    except RobotModelError as exc:
        if "has no robot" not in str(exc):
            raise
        raise RobotModelError(
            f"robot {text!r} is neither a .urdf file nor an example-robot-data name ({exc}); "
            "flexjoint.model.example_robots.SERIAL_ARMS lists the serial arms"
        ) from None


def _force(value: Any) -> float:
    try:
        f = float(value)
    except (TypeError, ValueError):
        raise ScenarioError(f"force must be a number >= 0 [N], got {value!r}") from None
    if not (np.isfinite(f) and 0 <= f <= MAX_FORCE):
        raise ScenarioError(
            f"force must be finite and >= 0 [N] (it presses), at most {MAX_FORCE:g} N, got "
            f"{value!r}"
        )
    return f


def _number(value: Any, name: str, fix: str, low: float, inclusive: bool = False) -> float:
    """``value`` as a finite float above ``low`` (or at it, ``inclusive``), else a ScenarioError."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        x = float("nan")
    if not (np.isfinite(x) and (x >= low if inclusive else x > low)):
        bound = f">= {low:g}" if inclusive else f"> {low:g}"
        raise ScenarioError(f"{name} must be a finite number {bound}, got {value!r}: give {fix}")
    return x


def arm_scenario(
    robot: FlexibleJointRobot | str | Path,
    *,
    tool: str | None = None,
    surface: str = "plane",
    force: float = 10.0,
    rigid: str | Sequence[str] = (),
    duration: float = DURATION,
    q0: Any = None,
    gains: Any = "auto",
    period: float = 1e-3,
    derivatives: str = "difference",
    backend: str = "auto",
    margin: float = 2.0,
    progress: Callable[[str], None] | None = None,
    drives: Any = None,
    repair_inertia: bool = False,
    package_dirs: Sequence[str] = (),
) -> Built:
    """Any arm's tool pressing on a surface while its free joints move: plant, controller, x0.

    Parameters
    ----------
    robot
        An example-robot-data name (e.g. ``"ur5"``, its grippers locked), a ``.urdf``
        path (drives from its sidecar, else generic ones) or a robot.
    tool
        The constrained frame; None: chosen (:func:`~.arm_tool.pick_tool`, and said).
    surface
        ``"plane"`` (a table through the tool at the start, normal z up) or ``"sphere"``
        (a ball of radius :data:`~.arm_start.SPHERE_RADIUS` [m] under the tool).
    force
        Normal force the tool presses with [N] (>= 0), ramped from 0 over
        :data:`FORCE_RAMP` [s]; on a sphere ``lambda_d = force / (2 r)`` [N/m].
    rigid
        Joints without a spring (names, or ``"a,b"``; docs/rigid_joints.md).
    duration
        Simulated time [s]; the free joints move by :data:`~.arm_start.MOTION` over all of it.
    q0
        The start (n,) [rad or m] or ``"v1,v2,..."``; None: chosen (:func:`~.arm_start.starts`).
    gains
        ``"auto"`` (designed for the arm and ``period``) or gains for ``two_stage``.
    period, derivatives, backend
        Control period [s]; how the torque stage gets ``tau_sd'``, ``tau_sd''``
        (``"difference"`` or ``"model"``); ``"auto"``, ``"native"`` or ``"python"`` for the
        plant and the controller.
    margin
        Gain margin of the designed gains (``gains="auto"``; >= 1, docs/gain_design.md).
    progress
        Called with a line before each step that may take seconds (a start's gain design,
        the search for a shorter period); None: quiet.
    drives, repair_inertia, package_dirs
        For a name or a URDF path: :func:`load_arm`.

    Raises
    ------
    NoGainsError
        No start has designed gains: the joint, the loop and the physical cause named, and
        a shorter period at which gains exist if one of two tried has
        (:func:`~flexjoint.controllers.tuning.period.no_gains_at`). A start whose
        failure has a physical cause (a spring mode above the Nyquist rate, ...) ends the
        search: the other starts share the arm's physics.

    Returns
    -------
    Built
        With metadata: ``scenario`` (``"arm:NAME"``), ``tool``, ``tool_reason``,
        ``start``, ``start_reason``, ``q0``, ``conditioning``, ``surface`` (its ``kind``,
        a plane's ``point`` and unit ``normal`` in the world frame, a sphere's ``center``
        and ``radius``: :func:`surface_record`), ``force``,
        ``starts_rejected`` (starts whose gains could not be designed, with why),
        ``surface_normal``, ``surface_kind`` (``"table"`` or ``"wall"``),
        ``surface_clearance`` (``distance`` [m] of the closest link but the tool's to the
        table over the run and that ``link``; None without geometry or on a sphere),
        ``free_joints``,
        ``motion`` (the free joints' move), ``rigid``, ``gains`` (the five gains used),
        ``gains_source`` and ``settle`` (the suggested start of the settle window,
        :data:`SETTLE_FRACTION` of the run [s]).
    """
    if surface not in SURFACES:
        raise ScenarioError(f"unknown surface {surface!r}; use one of {list(SURFACES)}")
    F = _force(force)
    period = _number(period, "period [s]", "the control period, e.g. 0.001 (--period)", 0.0)
    margin = _number(margin, "margin", "a gain margin >= 1, e.g. 2 (--margin)", 1.0, True)
    T = float(duration) if isinstance(duration, (int, float)) else float("nan")
    if not (np.isfinite(T) and T > 0):
        raise ScenarioError(f"duration must be finite and > 0 [s], got {duration!r}")
    if period > T:
        raise ScenarioError(f"the control period {period:g} s is longer than the run ({T:g} s)")
    if margin > MAX_MARGIN:
        raise ScenarioError(f"margin must be at most {MAX_MARGIN:g}, got {margin!r}")
    check_run_size(T, period, 1, 1)  # a count of ticks that overflows: before anything loads
    options = {
        "drives": drives,
        "repair_inertia": repair_inertia,
        "package_dirs": package_dirs,
        "period": period,
    }
    if isinstance(robot, (str, Path)) and str(robot):  # loaded before: a copy of it
        key = source_key(robot, *(str(v) for v in options.values()))
        arm = cached_arm(key, lambda: load_arm(robot, **options))
    else:
        arm = load_arm(robot, **options)
    check_run_size(T, period, arm.n, 1)  # a run too long for memory: refused before the design
    rigid_names = rigid_joints(arm, rigid)
    arm = with_rigid(arm, rigid_names)
    choice: ToolChoice = pick_tool(arm, tool)
    lam = F if surface == "plane" else F / (2.0 * SPHERE_RADIUS)
    ramp = Polynomial([0.0], [lam], FORCE_RAMP, order=9)
    key = start_key(arm, choice.frame, surface, T, q0, gains, period, derivatives, margin)
    kept = cached_start(key)
    rejected: list[str] = [] if kept is None else list(kept[3])
    over_limit: list[TorqueLimitError] = []
    tries = starts(arm, choice.frame, surface, T, q0) if kept is None else [_rebuilt(arm, kept)]
    for start, system, motion in tries:
        try:  # a torque limit below gravity there: no gains to design (simulate refuses it)
            check_start_limits(arm, start.q)
        except TorqueLimitError as exc:
            if start.name == "given":
                raise
            over_limit.append(exc)
            rejected.append(f"{start.name}: {exc}")
            continue
        reference = ConstrainedReference(system, motion, ramp, q_guess=start.q)
        try:
            chosen = gains
            if isinstance(gains, str) and gains == "auto":
                what = f"T = {period:g} s, margin {margin:g}; 1-3 s unless designed before"
                _say(progress, f"start {start.name}: designing gains ({what})")
                chosen = design_gains(
                    system, period, margin=margin, reference=reference, derivatives=derivatives
                )
            controller = two_stage(
                system, reference, chosen, period=period, derivatives=derivatives, backend=backend
            )
            break
        except ControllerError as exc:  # GainError too: no designed gains there
            if start.name == "given" or not isinstance(gains, str):
                raise
            rejected.append(f"{start.name}: {' '.join(str(exc).split())}")
            if isinstance(exc, NoGainsError) and exc.causes:  # the arm's physics: stop here
                _say(progress, f"no gains at T = {period:g} s ({exc.causes[0].split(':')[0]}); "
                               "trying shorter periods (a few seconds each)")  # fmt: skip
                raise no_gains_at(
                    arm.name, system, reference, period, margin, derivatives, exc
                ) from None
            _say(progress, f"start {start.name}: no gains ({exc.__class__.__name__}); next start")
    else:
        if over_limit and len(over_limit) == len(rejected):
            raise over_limit[0]
        raise ScenarioError(f"no start of {arm.name!r} has designed gains: {'; '.join(rejected)}")
    clearance = run_clearance(arm, choice.frame, system, reference, T) if kept is None else kept[4]
    keep_start(key, start, system.constraints[0], motion, rejected, clearance)
    plant = Plant(system, backend=backend)
    mg, tg = controller.motion.gains, controller.torque.gains
    meta: dict[str, Any] = {
        "scenario": f"arm:{arm.name}",
        "description": f"{arm.name}: {choice.frame} on a {surface} at {F:g} N, free joints moving",
        "figure": "",
        "tool": choice.frame,
        "tool_reason": choice.reason,
        "start": start.name,
        "start_reason": start.reason,
        "starts_rejected": rejected,
        "q0": start.q.tolist(),
        "conditioning": {
            "normal": start.conditioning.normal,
            "tangent": start.conditioning.tangent,
        },
        "surface": surface_record(
            system.constraints[0], surface_normal(arm, choice.frame, start.q)[1]
        ),
        "surface_normal": surface_normal(arm, choice.frame, start.q)[0].tolist(),
        "surface_kind": surface_normal(arm, choice.frame, start.q)[1],
        "surface_clearance": dict(clearance),
        "force": F,
        "free_joints": [arm.joint_names[i] for i in system.independent],
        "motion": (np.asarray(motion.goal) - np.asarray(motion.start)).tolist(),
        "rigid": list(rigid_names),
        "gains_source": "designed" if isinstance(gains, str) else "given",
        "gains": {
            "K_lD": mg.K_lD.tolist(),
            "Lambda_l": mg.Lambda_l.tolist(),
            "k_I": mg.k_I.tolist(),
            "K_tD": tg.K_tD.tolist(),
            "Lambda_t": tg.Lambda_t.tolist(),
        },
        "settle": round(SETTLE_FRACTION * T, 3),
    }
    return Built(plant, controller, plant.state(start.q), T, meta)


def _say(progress: Callable[[str], None] | None, line: str) -> None:
    if progress is not None:
        progress(line)


def _rebuilt(arm: FlexibleJointRobot, kept: tuple[Any, ...]) -> tuple[Any, ...]:
    """A kept start (:mod:`~.arm_cache`) with its system rebuilt on this copy of the arm."""
    start, surface, motion = kept[:3]
    return start, ConstrainedRobot(arm, surface, q_ref=start.q), motion


def is_arm_source(value: str) -> bool:
    """Whether ``value`` names a URDF file (rather than an example-robot-data name)."""
    return value.endswith(".urdf") or Path(value).is_file()


__all__ = [
    "DURATION",
    "FORCE_RAMP",
    "SETTLE_FRACTION",
    "SURFACES",
    "arm_scenario",
    "is_arm_source",
    "load_arm",
    "rigid_joints",
    "with_rigid",
]

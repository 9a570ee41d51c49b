"""What a run log records about its run: the robot, the controller, the settings, the loop."""

from __future__ import annotations

from typing import Any

from flexjoint._version import __version__
from flexjoint.controllers.base import Controller
from flexjoint.loop.options import SimulationOptions
from flexjoint.model.assumptions import drives_record, inertia_record
from flexjoint.model.saturation import losses_metadata
from flexjoint.model.sources import added_frames
from flexjoint.plant.integrators import ADAPTIVE
from flexjoint.plant.plant import Plant


def run_metadata(
    plant: Plant,
    controller: Controller,
    options: SimulationOptions,
    timing: tuple[float, float, float],
    python_reason: str | None,
    estimation: dict[str, Any] | None,
) -> dict[str, Any]:
    """The metadata of a run (before its status).

    ``timing``: the control period, the duration asked for and the duration run [s];
    ``python_reason``: why the Python loop runs (None: the native one);
    ``estimation``: the controller's estimator settings, or None.
    """
    period, duration, ran = timing
    robot = plant.robot
    meta: dict[str, Any] = {
        "robot": robot.source.to_dict() if robot.source else {"kind": "unknown"},
        "added_frames": added_frames(robot.model, robot.source),
        "drives": drives_record(robot),
        "inertia_repairs": inertia_record(robot),
        "robot_name": robot.name,
        "joint_names": list(robot.joint_names),
        "constraints": plant.system.describe(),
        "independent": plant.system.independent.tolist(),
        "controller": type(controller).__name__,
        "plant_backend": getattr(plant, "backend", "python"),
        "controller_backend": "native" if getattr(controller, "native", False) else "python",
        "control_period": period,
        "integrator": options.integrator,
        "max_step": options.max_step,
        **({"rtol": options.rtol, "atol": options.atol} if options.integrator in ADAPTIVE else {}),
        **({"integrator_choice": options.choice.record()} if options.choice else {}),
        "duration": float(duration),
        "bounds": dict(options.limits),
        "loop": "python" if python_reason else "native",
        **({"loop_reason": python_reason} if python_reason else {}),
        **({"estimator": estimation} if estimation else {}),
        "flexjoint_version": __version__,
        **losses_metadata(robot),  # friction and torque limits (docs/friction.md)
    }
    if abs(ran - duration) > 1e-9 * period:
        meta["duration"], meta["duration_requested"] = ran, float(duration)
    return meta


__all__ = ["run_metadata"]

"""A sweep builder over the arms of docs/arms.md (``scenario = "arm_builder:arm"``).

With ``benchmarks/sweeps`` on ``PYTHONPATH`` (local workers inherit it):

    PYTHONPATH=benchmarks/sweeps flexjoint sweep benchmarks/sweeps/arms_116.toml --out arms.db

``arm(robot, force, duration)`` is ``arm_scenario(robot, force=force, duration=duration)``
(docs/arms.md's row of the arm; ``robot`` an example-robot-data name or a file of
``urdf/``), returned as a sweep builder returns it.
"""

from __future__ import annotations

from typing import Any

from flexjoint.benchmarking.arms import URDF_ARMS, urdf_file
from flexjoint.scenarios.any_arm import arm_scenario


def arm(robot: str = "ur5", force: float = 10.0, duration: float = 3.0) -> tuple[Any, ...]:
    """Plant, controller, x0, metadata of one arm of docs/arms.md pressing with ``force`` [N]."""
    name = str(urdf_file(robot)) if robot in URDF_ARMS else robot
    built = arm_scenario(name, force=force, duration=duration)
    return built.plant, built.controller, built.x0, dict(built.metadata)

"""The realistic sensors of the ``*-sensors`` scenarios (levels and sources: docs/sensors.md)."""

from __future__ import annotations

from flexjoint.model.sources import data_path
from flexjoint.scenarios.constants import IRIS_RADIUS
from flexjoint.sensors import Sensors, realistic, sidecar_gear_ratios
from flexjoint.sensors.presets import FORCE_NOISE, PANDA_GEAR_RATIO


def iris_sensors(seed: int = 0) -> Sensors:
    """IRIS: gear ratios from ``urdf/iris.drives.toml``; lambda [N/m] = force / (2 r).

    IRIS's Phi is ``|X - c|^2 - r^2``, so the force on the tool is ``2 r lambda`` [N].
    """
    ratios = sidecar_gear_ratios(data_path("iris.drives.toml"), ("joint1", "joint2"))
    return realistic(FORCE_NOISE / (2.0 * IRIS_RADIUS), ratios, seed)


def panda_sensors(seed: int = 0) -> Sensors:
    """Panda on its table: lambda is the normal force [N]; gear ratio ``PANDA_GEAR_RATIO``."""
    return realistic(FORCE_NOISE, PANDA_GEAR_RATIO, seed)


__all__ = ["iris_sensors", "panda_sensors"]

"""The errors of the sensor models.

Each derives from :class:`~flexjoint.exceptions.FlexJointError`; the common ones
(caught around loading and :func:`~flexjoint.loop.simulation.simulate`) are in
:mod:`flexjoint.exceptions` and at the top level.
"""

from __future__ import annotations

from flexjoint.exceptions import FlexJointError


class SensorError(FlexJointError):
    """Sensor settings (noise, resolution, bandwidth, delay) are not physical or do not fit."""


__all__ = ["SensorError"]

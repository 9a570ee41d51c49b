"""Sensor models between the plant and the controller (docs/sensors.md).

The controller still receives a :class:`~flexjoint.plant.measurement.Measurement`; with
``simulate(..., sensors=Sensors(...))`` its values are what sensors read:
encoder quantisation, white noise and bias, a first-order bandwidth, a delay of
whole control ticks, and rates either measured or formed by differencing.

* :mod:`.settings` -- :class:`Channel`, :class:`Difference`, :class:`Sensors`;
* :mod:`.noise` -- the counter-based Gaussian generator (same bits on both backends);
* :mod:`.lanes` -- the settings as per-lane arrays; :mod:`.pipeline` -- one tick in Python;
* :mod:`.stage` -- the sensors in the loop (backend choice, the run log's ``meas_*``);
* :mod:`.presets` -- realistic levels with their sources.
"""

from __future__ import annotations

from flexjoint.sensors.errors import SensorError
from flexjoint.sensors.lanes import Lanes, lanes
from flexjoint.sensors.noise import normals
from flexjoint.sensors.pipeline import PythonPipeline
from flexjoint.sensors.presets import realistic, sidecar_gear_ratios, urdf_gear_ratios
from flexjoint.sensors.settings import SIGNALS, Channel, Difference, Sensors
from flexjoint.sensors.stage import LOGGED, SensorStage, pipeline, sensor_stage

__all__ = [
    "LOGGED",
    "SIGNALS",
    "Channel",
    "Difference",
    "Lanes",
    "PythonPipeline",
    "SensorError",
    "SensorStage",
    "Sensors",
    "lanes",
    "normals",
    "pipeline",
    "realistic",
    "sensor_stage",
    "sidecar_gear_ratios",
    "urdf_gear_ratios",
]

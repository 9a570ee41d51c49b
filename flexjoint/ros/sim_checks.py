"""What ``ros-sim`` refuses before ROS starts: its mode, timeouts, duration, a scenario's sensors.

No rclpy here: the command checks its input before it starts ROS.
"""

from __future__ import annotations

import math

from flexjoint.ros.errors import RosError
from flexjoint.scenarios.base import Built

#: The simulator's modes (docs/ros.md).
MODES = ("lockstep", "realtime")
#: The most ticks one run may have (about 30 years at 1 kHz).
MAX_TICKS = 1e12


def check_settings(
    built: Built,
    mode: str,
    hold_timeout: float,
    start_timeout: float | None = None,
    max_step: float | None = None,
    *,
    real_time_factor: float = 1.0,
) -> None:
    """Refuse, before ROS starts, what the simulator cannot run (a :class:`RosError` naming it)."""
    if mode not in MODES:
        raise RosError(f"--mode must be one of {MODES}, got {mode!r}")
    timeouts = (("--hold-timeout", hold_timeout), ("--start-timeout", start_timeout))
    if not 1e-3 <= real_time_factor <= 1e3:
        raise RosError(f"--real-time-factor must be in 0.001..1000, got {real_time_factor!r}")
    for what, value in (*timeouts, ("--max-step", max_step)):
        if value is not None and not (value > 0 and math.isfinite(value)):
            raise RosError(f"{what} must be finite and > 0 [s], got {value!r}")
    period = float(built.controller.period)
    if not (math.isfinite(built.duration) and built.duration / period <= MAX_TICKS):
        raise RosError(
            f"--duration must be finite and at most {MAX_TICKS:.0e} control periods of "
            f"{period:g} s, got {built.duration!r} s"
        )
    if built.sensors is not None:
        raise RosError(
            f"scenario {built.metadata.get('scenario')!r} has realistic sensors; ros-sim "
            "publishes the exact A1 signals: use the scenario without sensors"
        )


__all__ = ["MAX_TICKS", "MODES", "check_settings"]

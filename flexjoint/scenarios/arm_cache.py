"""What an any-arm scenario reuses when it is built again: the loaded arm and the start.

Building :func:`~.any_arm.arm_scenario` twice for the same arm (a sweep's next run, a
benchmark's repeat) used to load the URDF and try the starts again; the gain design is
kept by :mod:`flexjoint.controllers.tuning.cache`. Here, in memory:

* the loaded robot per source: an example-robot-data name, or a URDF path with the
  SHA-256 of its text and of its drive sidecar (edit either and it is loaded again).
  Each build gets its own copy (its own ``pin.Model``), as for a robot given.
* the chosen start per robot (the hash of its model and drives,
  :func:`~flexjoint.controllers.tuning.cache.robot_fingerprint`), tool, surface,
  duration, given start, gains, period, margin and derivatives: the start, its surface,
  the free joints' motion and the starts rejected on the way. The system is rebuilt on
  the new copy of the robot.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from collections.abc import Callable
from pathlib import Path
from typing import Any

from flexjoint.controllers.tuning.cache import feed, robot_fingerprint
from flexjoint.model.robot import FlexibleJointRobot

#: Entries kept in each cache (least recently used dropped first).
ENTRIES = 64

_arms: OrderedDict[Any, FlexibleJointRobot] = OrderedDict()
_starts: OrderedDict[str, tuple[Any, ...]] = OrderedDict()


def _keep(cache: OrderedDict, key: Any, value: Any) -> None:
    cache[key] = value
    cache.move_to_end(key)
    while len(cache) > ENTRIES:
        cache.popitem(last=False)


def _file_hash(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else ""


def source_key(source: str | Path, *options: Any) -> Any:
    """The key of a robot source: a name, or a URDF path with its text's and sidecar's hashes."""
    path = Path(source)
    if path.is_file():
        resolved = path.resolve()
        sidecar = resolved.with_name(resolved.stem + ".drives.toml")
        return (str(resolved), _file_hash(resolved), _file_hash(sidecar), repr(options))
    return (str(source), repr(options))


def cached_arm(key: Any, load: Callable[[], FlexibleJointRobot]) -> FlexibleJointRobot:
    """A copy of the robot loaded for ``key`` (``load()`` the first time)."""
    robot = _arms.get(key)
    if robot is None:
        robot = load()
    _keep(_arms, key, robot)
    return robot.with_drives(robot.drives)  # its own pin.Model: a tool frame added stays there


def start_key(robot: FlexibleJointRobot, *options: Any) -> str:
    """The key of a start choice: the robot's content and the scenario's options."""
    h = hashlib.sha256(b"flexjoint arm start")
    feed(h, robot_fingerprint(robot))
    feed(h, list(options))
    return h.hexdigest()


def cached_start(key: str) -> tuple[Any, ...] | None:
    """The start kept for ``key``: ``(start, surface, motion, rejected, clearance)``, or None."""
    item = _starts.get(key)
    if item is not None:
        _starts.move_to_end(key)
    return item


def keep_start(
    key: str, start: Any, surface: Any, motion: Any, rejected: list[str], clearance: Any
) -> None:
    """Keep the start chosen for ``key`` (immutable: ``rejected`` and ``clearance`` copied)."""
    _keep(_starts, key, (start, surface, motion, tuple(rejected), dict(clearance)))


def clear() -> None:
    """Forget the arms and starts kept."""
    _arms.clear()
    _starts.clear()


__all__ = [
    "ENTRIES",
    "cached_arm",
    "cached_start",
    "clear",
    "keep_start",
    "source_key",
    "start_key",
]

"""Designed gains kept for reuse: in memory, and on disk if a folder is given.

:func:`~flexjoint.controllers.tuning.design.design_gains` is a search (about a second for a
7-joint arm); building the same scenario again (a sweep's next run, the CLI run
after a first one) asks for the same design. The cache key is a SHA-256 of
everything the design reads: the robot's Pinocchio model (Pinocchio's own
serialization: inertias, placements, joint kinds, armature, URDF damping and
friction), the drives (``I_m``, ``B_m``, ``K_s``, which joints are rigid), the link
and motor friction, the constraints (every field), the partition, the configurations
designed at and the reference at the times the whole loop is checked, the period,
the margin and the other options, and the flexjoint version. Change any of them (a
URDF, a drive, the start) and the key changes: the design runs again.

On disk (``FLEXJOINT_CACHE`` or :func:`set_cache_folder`): one JSON file per key,
written atomically (:mod:`flexjoint.files`). A file whose recorded key or version is
not the one asked for, or that does not parse into gains of the right size, is
never used: the design runs again and replaces it. A folder that cannot be written
is refused when it is set (:class:`~flexjoint.controllers.errors.GainError`, naming it).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from collections import OrderedDict
from pathlib import Path
from typing import Any

import numpy as np

from flexjoint._version import __version__
from flexjoint.controllers.errors import GainError
from flexjoint.controllers.gains import Gains
from flexjoint.files import FileWriteError, write_text

#: Designs kept in memory (least recently used dropped first).
MEMORY_ENTRIES = 256
#: The environment variable naming a cache folder on disk.
ENV = "FLEXJOINT_CACHE"

_memory: OrderedDict[str, Gains] = OrderedDict()
_folder: list[Path | None] = [None]
_stats = {"hits": 0, "misses": 0, "disk_hits": 0, "stale": 0}


def feed(h: Any, value: Any) -> None:
    """Feed ``value`` into the hash ``h``, exactly (arrays by their bytes, floats by repr)."""
    if isinstance(value, np.ndarray):
        a = np.ascontiguousarray(value)
        h.update(f"<{a.dtype.str}{a.shape}>".encode())
        h.update(a.tobytes())
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        h.update(type(value).__qualname__.encode())
        for f in dataclasses.fields(value):
            h.update(f.name.encode())
            feed(h, getattr(value, f.name))
    elif isinstance(value, (list, tuple)):
        h.update(f"[{len(value)}".encode())
        for v in value:
            feed(h, v)
    elif isinstance(value, dict):
        for k in sorted(value):
            h.update(str(k).encode())
            feed(h, value[k])
    elif isinstance(value, (int, float, bool, str, type(None), np.generic)):
        h.update(repr(value).encode())
    else:  # a callable or another object: only equal to itself (never a wrong hit)
        h.update(f"{type(value).__qualname__}@{id(value)}".encode())


def robot_fingerprint(robot: Any) -> list[Any]:
    """What the design reads of a :class:`~flexjoint.model.robot.FlexibleJointRobot`."""
    return [
        robot.model.saveToString(),
        robot.rotor_inertia,
        robot.rotor_damping,
        robot.joint_stiffness,
        robot.flexible,
        robot.link_damping,
        robot.link_coulomb,
        float(robot.link_friction_width),
        list(robot.motor_friction_arrays),
        robot.torque_limit,
    ]


def design_key(system: Any, Q: np.ndarray, reference: Any, times: Any, options: dict) -> str:
    """The cache key (hex SHA-256) of a design: the system, where, the reference, the options.

    ``Q``: the configurations (N, n) designed at; ``times``: the reference times the
    whole loop is checked at (the reference's desired motion and force there are fed).
    """
    h = hashlib.sha256(f"flexjoint {__version__} design_gains".encode())
    feed(h, robot_fingerprint(system.robot))
    feed(h, list(system.constraints))
    feed(h, [system.independent, system.dependent])
    feed(h, np.asarray(Q, dtype=float))
    if reference is not None:
        ts = np.asarray(times, dtype=float)
        feed(h, [ts, [reference.motion(t) for t in ts], [reference.force(t) for t in ts]])
        feed(h, reference.full_configurations(ts))
        reference.reset()
    feed(h, options)
    return h.hexdigest()


def set_cache_folder(folder: str | Path | None) -> Path | None:
    """Keep designs on disk in ``folder`` (created if needed), or not (None).

    Raises
    ------
    GainError
        ``folder`` exists but is not a folder, or cannot be created or written.
    """
    if folder is None:
        _folder[0] = None
        return None
    path = Path(folder).expanduser()
    probe = path / ".flexjoint-cache-probe"
    try:
        path.mkdir(parents=True, exist_ok=True)
        write_text(probe, "ok")
        probe.unlink()
    except (OSError, FileWriteError) as exc:
        raise GainError(
            f"gain cache folder {str(path)!r} cannot be used ({exc}); give a folder you can "
            f"write, or unset {ENV} / pass no cache folder to keep designs in memory only"
        ) from None
    _folder[0] = path
    return path


def cache_folder() -> Path | None:
    """The folder designs are kept in (``FLEXJOINT_CACHE`` when none was set), or None."""
    if _folder[0] is None and os.environ.get(ENV):
        set_cache_folder(os.environ[ENV])
    return _folder[0]


def clear_memory() -> None:
    """Forget the designs kept in memory (and the counters of :func:`stats`)."""
    _memory.clear()
    _stats.update(hits=0, misses=0, disk_hits=0, stale=0)


def stats() -> dict[str, int]:
    """Counters since the last :func:`clear_memory`: hits, misses, disk hits, stale files."""
    return dict(_stats)


def _read(path: Path, key: str, n: int, kappa: int) -> Gains | None:
    try:
        data = json.loads(path.read_text())
        if data.get("key") != key or data.get("flexjoint") != __version__:
            raise ValueError("foreign or stale entry")
        gains = Gains.from_mapping(data["gains"], n, kappa)
    except (OSError, ValueError, KeyError, TypeError, AttributeError, GainError):
        _stats["stale"] += 1
        return None
    return gains


def lookup(key: str, n: int, kappa: int) -> Gains | None:
    """The gains kept for ``key`` (memory, then disk), or None."""
    if key in _memory:
        _memory.move_to_end(key)
        _stats["hits"] += 1
        return _memory[key]
    folder = cache_folder()
    path = None if folder is None else folder / f"{key}.json"
    gains = _read(path, key, n, kappa) if path is not None and path.exists() else None
    if gains is None:
        _stats["misses"] += 1
        return None
    _stats["disk_hits"] += 1
    _remember(key, gains)
    return gains


def _remember(key: str, gains: Gains) -> None:
    _memory[key] = gains
    _memory.move_to_end(key)
    while len(_memory) > MEMORY_ENTRIES:
        _memory.popitem(last=False)


def store(key: str, gains: Gains) -> None:
    """Keep ``gains`` for ``key`` in memory and, with a folder, on disk (atomically)."""
    _remember(key, gains)
    folder = cache_folder()
    if folder is None:
        return
    record = {
        "key": key,
        "flexjoint": __version__,
        "gains": {k: v.tolist() for k, v in gains.as_dict().items()},
    }
    try:
        write_text(folder / f"{key}.json", json.dumps(record))
    except FileWriteError as exc:
        raise GainError(
            f"could not keep the designed gains in the cache folder {str(folder)!r} ({exc}); "
            f"free or fix it, or unset {ENV}"
        ) from None


__all__ = [
    "ENV",
    "MEMORY_ENTRIES",
    "cache_folder",
    "clear_memory",
    "design_key",
    "feed",
    "lookup",
    "robot_fingerprint",
    "set_cache_folder",
    "stats",
    "store",
]

"""Memory limits checked before work: a run's log, a sensor's delay lines.

A run's log (ticks x logged values) and the sensors' readings and delay lines
(ticks of delay x lanes) are sized before anything is allocated; one that
would not fit is refused with its size, the limit and how to raise the limit,
instead of ending in a ``MemoryError`` (or ``std::bad_alloc`` in the compiled
kernels) after the work has started.

The memory limit is half of this machine's physical memory, or the environment
variable ``FLEXJOINT_MEMORY_LIMIT`` (bytes, or a number with ``K``, ``M``, ``G``
or ``T``: ``FLEXJOINT_MEMORY_LIMIT=64G``).
"""

from __future__ import annotations

import os
import re

from flexjoint.exceptions import FlexJointError

#: The environment variable that sets the memory limit.
MEMORY_LIMIT_ENV = "FLEXJOINT_MEMORY_LIMIT"
_UNITS = {"": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}


def _physical_memory() -> int:
    try:
        return int(os.sysconf("SC_PHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):  # not POSIX: assume 16 GiB
        return 16 * 2**30


def memory_limit() -> tuple[int, str]:
    """The memory limit [bytes] and where it comes from (for messages).

    Raises
    ------
    FlexJointError
        ``FLEXJOINT_MEMORY_LIMIT`` is set but is not a size > 0.
    """
    text = os.environ.get(MEMORY_LIMIT_ENV, "").strip()
    if not text:
        return _physical_memory() // 2, f"half this machine's memory; set {MEMORY_LIMIT_ENV}=64G"
    match = re.fullmatch(r"(\d+(?:\.\d*)?)\s*([KMGT]?)(?:i?B)?", text, flags=re.IGNORECASE)
    value = float(match.group(1)) * _UNITS[match.group(2).upper()] if match else 0.0
    if not value >= 1:
        raise FlexJointError(
            f"{MEMORY_LIMIT_ENV}={text!r} is not a size; give bytes or e.g. 512M, 64G"
        )
    return int(value), f"{MEMORY_LIMIT_ENV}={text}"


def size_text(nbytes: float) -> str:
    """``nbytes`` in the largest binary unit that keeps it >= 1 (``"2.5 GiB"``)."""
    for unit, factor in (("EiB", 2**60), ("PiB", 2**50), ("TiB", 2**40), ("GiB", 2**30)):
        if nbytes >= factor:
            return f"{nbytes / factor:.3g} {unit}"
    for unit, factor in (("MiB", 2**20), ("KiB", 2**10)):
        if nbytes >= factor:
            return f"{nbytes / factor:.3g} {unit}"
    return f"{int(nbytes)} B"


def check_memory(nbytes: float, what: str, fix: str, error: type[FlexJointError]) -> None:
    """Refuse an allocation of ``nbytes`` above :func:`memory_limit` with ``error``.

    Parameters
    ----------
    nbytes
        The size asked for [bytes].
    what
        What it is and how it is counted (``"the run log (10000001 ticks x 57 values x 8 B)"``).
    fix
        How to make it smaller (``"shorten the duration"``).
    error
        The exception type to raise (the caller's domain: SimulationError, SensorError).
    """
    limit, source = memory_limit()
    if nbytes > limit:
        raise error(
            f"{what} needs {size_text(nbytes)}, more than the memory limit {size_text(limit)} "
            f"({source}); {fix}"
        )


__all__ = ["MEMORY_LIMIT_ENV", "check_memory", "memory_limit", "size_text"]

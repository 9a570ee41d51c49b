"""User builders (``sweep_builders:NAME``) for the sweep tests: real IRIS runs with side effects.

In a Dask worker each one records its process id in ``<marker>.attempts`` (one
line per attempt) and then: ``slow`` sleeps ``pause`` seconds; ``hang_once``
hangs on its first attempt when ``tag == 0`` (the test kills that worker);
``die`` kills its own worker process when ``tag == 0``. Outside a worker (the
sweep's check of the first run) they only build.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

from flexjoint.scenarios import build_iris


def _in_worker() -> bool:
    try:
        from distributed import get_worker

        get_worker()
    except (ImportError, ValueError):
        return False
    return True


def _attempt(marker: str) -> int:
    path = Path(marker + ".attempts")
    with open(path, "a") as fh:
        fh.write(f"{os.getpid()}\n")
    return len(path.read_text().split())


def slow(marker: str = "", tag: int = 0, pause: float = 0.2, **options):
    if _in_worker() and marker:
        _attempt(f"{marker}.{tag}")
        time.sleep(pause)
    return build_iris("known", **options)


def hang_once(marker: str = "", tag: int = 0, **options):
    if _in_worker() and tag == 0:
        if _attempt(marker) == 1:
            Path(marker).write_text(str(os.getpid()))
            time.sleep(120)
    return build_iris("known", **options)


def die(marker: str = "", tag: int = 0, **options):
    if _in_worker() and tag == 0:
        _attempt(marker)
        os.kill(os.getpid(), signal.SIGKILL)
    return build_iris("known", **options)


def three_values(**options):
    """A builder with a mistake: it forgets the metadata (3 values, not 4)."""
    return build_iris("known", **options)[:3]


def timed(duration: float = 1.0, **options):
    """An IRIS run whose builder takes an option named ``duration`` (as an arm's does)."""
    plant, controller, x0, meta = build_iris("known", **options)
    return plant, controller, x0, {**meta, "builder_duration": duration}

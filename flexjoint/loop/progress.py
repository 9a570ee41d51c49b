"""A minimal progress bar on stderr, shown only when stderr is a terminal."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """Progress of a simulation in simulated seconds.

    Parameters
    ----------
    total
        Simulated duration [s].
    enabled
        None: on when ``stream`` is a terminal.
    """

    def __init__(self, total: float, enabled: bool | None = None, stream: TextIO | None = None):
        self.stream = stream or sys.stderr
        self.total = total
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self._start = time.perf_counter()
        self._last = -1.0

    def update(self, t: float) -> None:
        """Show simulated time ``t`` [s] (at most ten times a second)."""
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self._last < 0.1 and t < self.total:
            return
        self._last = now
        frac = min(1.0, t / self.total) if self.total > 0 else 1.0
        bar = "#" * int(30 * frac)
        self.stream.write(
            f"\r[{bar:<30}] {t:6.2f}/{self.total:.2f} s sim, {now - self._start:5.1f} s wall"
        )
        self.stream.flush()

    def close(self) -> None:
        """End the line."""
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


__all__ = ["Progress"]

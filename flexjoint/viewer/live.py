"""The live view: a ``simulate(..., on_tick=live)`` callback drawing a run as it is computed."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from flexjoint.plant.plant import Plant
from flexjoint.system.constrained_robot import ConstrainedRobot
from flexjoint.viewer.errors import ViewerError
from flexjoint.viewer.viewer import Viewer


class LiveView:
    """Draw a simulation while it runs; the scene stays after the run.

    Use as ``simulate(plant, controller, x0, T, on_tick=LiveView(plant))``.

    Parameters
    ----------
    plant
        The simulated :class:`~flexjoint.Plant` (its lambda is drawn as force
        arrows), or a :class:`~flexjoint.ConstrainedRobot` (no arrows).
    viewer
        Draw into this viewer; None opens a new one (``port``,
        ``open_browser`` and ``viewer_kwargs`` go to it).
    speed
        Run seconds per wall-clock second: 1 paces the run to real time
        (the simulation waits when it is ahead), 0 or None runs as fast as possible.
    fps
        Most redraws per wall-clock second [1/s]; ticks in between are only
        added to the paths.
    path_interval
        Run time between two path points [s].
    clock, sleep
        Wall-clock functions (replaceable in tests).
    """

    def __init__(
        self,
        plant: Plant | ConstrainedRobot,
        *,
        viewer: Viewer | None = None,
        speed: float | None = 1.0,
        fps: float = 30.0,
        path_interval: float = 0.01,
        port: int | None = None,
        open_browser: bool = True,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
        **viewer_kwargs: Any,
    ) -> None:
        if isinstance(plant, Plant):
            self.plant: Plant | None = plant
            system = plant.system
        elif isinstance(plant, ConstrainedRobot):
            self.plant, system = None, plant
        else:
            raise ViewerError(
                f"LiveView needs a Plant or a ConstrainedRobot, got {type(plant).__name__}"
            )
        if speed is not None and not (np.isfinite(speed) and speed >= 0):
            raise ViewerError(
                "speed must be >= 0 (1 = real time, 0 or None = as fast as possible), "
                f"got {speed!r}"
            )
        if not (np.isfinite(fps) and fps > 0):
            raise ViewerError(f"fps must be finite and > 0 [1/s], got {fps!r}")
        self.n = system.robot.n
        self.speed = float(speed) if speed else 0.0
        self.fps = float(fps)
        self.path_interval = float(path_interval)
        self.clock, self.sleep = clock, sleep
        self.viewer = viewer or Viewer(
            system, port=port, open_browser=open_browser, **viewer_kwargs
        )
        self.frames_drawn = 0
        self._reset()

    def _reset(self) -> None:
        self._t0: float | None = None
        self._w0 = 0.0
        self._last_draw = -np.inf
        self._last_path_t = -np.inf
        self._last_t = -np.inf
        self.actual: list[np.ndarray] = []
        self.desired: list[np.ndarray] = []
        self._pending: np.ndarray | None = None

    @property
    def url(self) -> str | None:
        """Address of the page."""
        return self.viewer.url

    def __call__(self, t: float, x: np.ndarray, output: Any) -> None:
        """``on_tick`` hook: time ``t`` [s], state ``x`` (2 n + 2 n_f,), the tick's output."""
        self._u = np.asarray(getattr(output, "u", np.zeros(self.n)), dtype=float)
        if t < self._last_t:  # a new run into the same view
            self._reset()
        self._last_t = t
        n = self.n
        q = x[:n]
        if self._t0 is None:
            self._t0, self._w0 = t, self.clock()
        if t - self._last_path_t >= self.path_interval - 1e-12:
            self._last_path_t = t
            self.actual.append(self.viewer.path_points(q)[0])
            q_des = getattr(output, "q_des", None)
            if q_des is not None and np.shape(q_des) == (n,):
                self.desired.append(self.viewer.path_points(q_des)[0])
        if self.speed > 0:
            delay = self._w0 + (t - self._t0) / self.speed - self.clock()
            if delay > 0:
                self.sleep(delay)
        now = self.clock()
        if now - self._last_draw >= 1.0 / self.fps:
            self._last_draw = now
            self._draw(x)
            self._pending = None
        else:
            self._pending = np.array(x, dtype=float)

    def _draw(self, x: np.ndarray) -> None:
        n = self.n
        lam = None
        if self.plant is not None:  # a rigid joint's input acts on the links: lambda needs u
            u = getattr(self, "_u", np.zeros(n))
            lam = self.plant.constraint_force(x, u)
            x = self.plant.layout.full_state(x)
        self.viewer.display(x[:n], x[2 * n : 3 * n], lam)
        if len(self.actual) >= 2:
            self.viewer.set_paths(
                np.array(self.actual), np.array(self.desired) if len(self.desired) >= 2 else None
            )
        self.frames_drawn += 1

    def finish(self) -> None:
        """Draw the last state and the whole paths (call after the run); the scene stays."""
        if self._pending is not None:
            self._draw(self._pending)
            self._pending = None
        elif len(self.actual) >= 2:
            self.viewer.set_paths(
                np.array(self.actual), np.array(self.desired) if len(self.desired) >= 2 else None
            )

    def close(self) -> None:
        """Close the viewer (stops its server)."""
        self.viewer.close()


__all__ = ["LiveView"]

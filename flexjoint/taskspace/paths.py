"""Tool paths on a surface, in the world frame [m], timed rest to rest.

Each path is a curve ``X(u)``, u in [0, 1], traversed as ``X(s(t / T))`` with
``s`` the 9th-order smoothstep (:class:`~flexjoint.controllers.trajectories.Polynomial` of
order 9): velocity, acceleration, jerk and snap are zero where the path starts
and stops, so the joint reference computed from it can be C^4 there too
(assumption A2). Give the duration T [s], or ``speed`` [m/s], the *average*
speed along the path (T = length / speed; the peak speed is 315/128 = 2.46
times the average).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy.interpolate import make_interp_spline

from flexjoint.controllers.errors import TrajectoryError
from flexjoint.controllers.trajectories import Polynomial


def _point(value: Any, what: str) -> np.ndarray:
    try:
        if isinstance(value, (str, bytes)):
            raise TypeError(what)
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TrajectoryError(f"{what} must be 3 numbers [m], got {value!r}") from None
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise TrajectoryError(f"{what} must be 3 finite numbers [m], got {value!r}")
    return arr


def _timing(length: float, duration: float | None, speed: float | None, what: str) -> float:
    """The duration [s] from exactly one of ``duration`` [s] or ``speed`` [m/s]."""
    if (duration is None) == (speed is None):
        raise TrajectoryError(
            f"{what}: give exactly one of duration= [s] or speed= [m/s], got "
            f"duration={duration!r}, speed={speed!r}"
        )
    raw = duration if duration is not None else speed
    try:
        value = float(raw)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise TrajectoryError(f"{what}: duration/speed must be a number, got {raw!r}") from None
    if not (np.isfinite(value) and value > 0):
        name = "duration [s]" if duration is not None else "speed [m/s]"
        raise TrajectoryError(f"{what}: {name} must be finite and > 0, got {value!r}")
    if duration is not None:
        return value
    if not length > 0:
        raise TrajectoryError(f"{what} has length 0: give duration= [s] instead of speed=")
    return length / value


class Path:
    """A timed curve on the surface: ``position(t)`` (3,) [m], world frame.

    Attributes
    ----------
    duration
        Time T [s] from rest at the start to rest at the end; the path holds its
        end points outside [0, T].
    length
        Length of the curve [m].
    """

    duration: float
    length: float

    def __init__(self, length: float, duration: float | None, speed: float | None) -> None:
        self.length = float(length)
        self.duration = _timing(self.length, duration, speed, type(self).__name__)
        self._s = Polynomial([0.0], [1.0], self.duration, order=9)

    def curve(self, u: np.ndarray) -> np.ndarray:
        """Points (N, 3) [m] at curve parameters ``u`` (N,) in [0, 1]."""
        raise NotImplementedError

    def position(self, t: float) -> np.ndarray:
        """Tool position (3,) [m] at time ``t`` [s]."""
        return self.positions(np.array([float(t)]))[0]

    def positions(self, times: Any) -> np.ndarray:
        """Tool positions (N, 3) [m] at ``times`` (N,) [s]."""
        times = np.asarray(times, dtype=float).reshape(-1)
        if not np.all(np.isfinite(times)):
            raise TrajectoryError(f"times must be finite [s], got {times.tolist()}")
        return self.curve(self._s.positions(times)[:, 0])


class LinePath(Path):
    """A straight segment from ``start`` to ``end`` (3,) [m]."""

    def __init__(
        self,
        start: Sequence[float] | np.ndarray,
        end: Sequence[float] | np.ndarray,
        *,
        duration: float | None = None,
        speed: float | None = None,
    ) -> None:
        self.start = _point(start, "LinePath start")
        self.end = _point(end, "LinePath end")
        if np.array_equal(self.start, self.end):
            raise TrajectoryError(
                f"LinePath start and end are the same point {self.start.tolist()} m: a segment of "
                "length 0 goes nowhere; give two different points"
            )
        super().__init__(float(np.linalg.norm(self.end - self.start)), duration, speed)

    def curve(self, u: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.start + np.asarray(u, dtype=float).reshape(-1, 1) * (self.end - self.start)

    def __repr__(self) -> str:
        return f"LinePath({self.start.tolist()}, {self.end.tolist()}, duration={self.duration})"


def plane_basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """In-plane unit vectors (e1, e2) with e1 x e2 = n: e1 is world x projected onto the plane.

    (World y where x is within 10 degrees of the normal.)
    """
    n = normal / np.linalg.norm(normal)
    axis = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < np.cos(np.radians(10)) else np.eye(3)[1]
    e1 = axis - (axis @ n) * n
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(n, e1)


class CirclePath(Path):
    """``turns`` of a circle of ``radius`` [m] around ``centre`` (3,) [m], normal ``normal``.

    The point at angle a is ``centre + radius (cos a e1 + sin a e2)``
    (:func:`plane_basis`: e1 is world x projected onto the plane, e2 = n x e1,
    so a horizontal circle with the default normal runs counter-clockwise seen
    from above); a goes from ``start_angle`` [rad] to ``start_angle + 2 pi turns``
    (negative turns: clockwise).
    """

    def __init__(
        self,
        centre: Sequence[float] | np.ndarray,
        radius: float,
        *,
        normal: Sequence[float] | np.ndarray = (0.0, 0.0, 1.0),
        start_angle: float = 0.0,
        turns: float = 1.0,
        duration: float | None = None,
        speed: float | None = None,
    ) -> None:
        self.centre = _point(centre, "CirclePath centre")
        self.normal = _point(normal, "CirclePath normal")
        if not np.linalg.norm(self.normal) > 0:
            raise TrajectoryError("CirclePath normal must be non-zero")
        self.normal = self.normal / np.linalg.norm(self.normal)
        try:
            self.radius, self.start_angle, self.turns = (
                float(radius),
                float(start_angle),
                float(turns),
            )
        except (TypeError, ValueError):
            raise TrajectoryError(
                f"CirclePath radius [m], start_angle [rad] and turns must be numbers, got "
                f"{radius!r}, {start_angle!r}, {turns!r}"
            ) from None
        if not (np.isfinite(self.radius) and self.radius > 0):
            raise TrajectoryError(f"CirclePath radius must be finite and > 0 [m], got {radius!r}")
        if not (np.isfinite(self.turns) and self.turns != 0 and np.isfinite(self.start_angle)):
            raise TrajectoryError(
                f"CirclePath turns must be finite and non-zero, start_angle finite; got "
                f"turns={turns!r}, start_angle={start_angle!r}"
            )
        self.e1, self.e2 = plane_basis(self.normal)
        super().__init__(2 * np.pi * self.radius * abs(self.turns), duration, speed)

    def curve(self, u: np.ndarray) -> np.ndarray:  # noqa: D102
        a = self.start_angle + 2 * np.pi * self.turns * np.asarray(u, dtype=float).reshape(-1, 1)
        return self.centre + self.radius * (np.cos(a) * self.e1 + np.sin(a) * self.e2)

    def __repr__(self) -> str:
        return (
            f"CirclePath({self.centre.tolist()}, {self.radius}, normal={self.normal.tolist()}, "
            f"start_angle={self.start_angle}, turns={self.turns}, duration={self.duration})"
        )


class WaypointPath(Path):
    """A smooth curve through ``points`` (N, 3) [m], in order.

    The curve interpolates the points by a B-spline of degree min(5, N - 1) in
    the cumulative chord length (C^4 from 6 points on; fewer points give one
    polynomial). Points on a plane give a curve on that plane (the interpolant
    reproduces affine functions); on a curved surface only the points lie on it,
    and :func:`~flexjoint.taskspace.task_space_reference` refuses a curve that
    leaves the surface.
    """

    def __init__(
        self,
        points: Any,
        *,
        duration: float | None = None,
        speed: float | None = None,
    ) -> None:
        try:
            P = np.asarray(points, dtype=float)
        except (TypeError, ValueError):
            raise TrajectoryError(
                f"WaypointPath points must be (N, 3) numbers [m], got {points!r}"
            ) from None
        if P.ndim != 2 or P.shape[1] != 3 or P.shape[0] < 2 or not np.all(np.isfinite(P)):
            raise TrajectoryError(
                f"WaypointPath needs >= 2 finite points (N, 3) [m], got shape {P.shape}"
            )
        chords = np.linalg.norm(np.diff(P, axis=0), axis=1)
        if np.any(chords == 0):
            i = int(np.argmin(chords))
            raise TrajectoryError(
                f"WaypointPath points {i} and {i + 1} coincide ({P[i].tolist()}); remove one"
            )
        self.points = P
        u = np.concatenate([[0.0], np.cumsum(chords)]) / np.sum(chords)
        self._curve = make_interp_spline(u, P, k=min(5, len(P) - 1))
        fine = self._curve(np.linspace(0.0, 1.0, 64 * len(P)))
        super().__init__(
            float(np.sum(np.linalg.norm(np.diff(fine, axis=0), axis=1))), duration, speed
        )

    def curve(self, u: np.ndarray) -> np.ndarray:  # noqa: D102
        return np.asarray(self._curve(np.asarray(u, dtype=float).reshape(-1)))

    def __repr__(self) -> str:
        return f"WaypointPath({self.points.tolist()}, duration={self.duration})"


__all__ = ["CirclePath", "LinePath", "Path", "WaypointPath", "plane_basis"]

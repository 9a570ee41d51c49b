"""Desired force profiles ``lambda_d(t)``: constant, ramp, or any function of time."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from flexjoint.controllers.errors import TrajectoryError


def _vector(value: Any, what: str) -> np.ndarray:
    """``value`` as a finite float vector (a scalar becomes (1,)), or a TrajectoryError."""
    try:
        if isinstance(value, (str, bytes)):
            raise TypeError(what)
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise TrajectoryError(f"{what} must be a number or numbers, got {value!r}") from None
    if arr.ndim != 1 or not np.all(np.isfinite(arr)):
        raise TrajectoryError(f"{what} must be finite numbers (k,), got {value!r}")
    return arr


@dataclass(frozen=True)
class ForceProfile:
    """``lambda_d(t)``: the desired multipliers of the constraint rows over time.

    Build one with :meth:`constant`, :meth:`ramp` or :meth:`function`; call it
    with a time [s] to get ``lambda_d`` (k,). Units are those of the
    constraint's multiplier: newtons along the normal for a
    :class:`~flexjoint.system.Plane`, [N/m] for a Sphere. Where a profile is
    expected a plain number (constant) or a callable ``t -> lambda_d`` works too
    (:meth:`of`).

    Attributes
    ----------
    kind
        ``"constant"``, ``"ramp"`` or ``"function"``.
    values
        constant: (lambda,); ramp: (f0, f1) rows of (k,) each; function: empty.
    duration
        Ramp time [s] (0 otherwise).
    fn
        The callable of a ``"function"`` profile.
    """

    kind: str
    values: tuple[np.ndarray, ...] = ()
    duration: float = 0.0
    fn: Callable[[float], Any] | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if self.kind not in ("constant", "ramp", "function"):
            raise TrajectoryError(
                f"unknown force profile kind {self.kind!r}; use ForceProfile.constant, "
                ".ramp or .function"
            )
        if self.kind == "function" and not callable(self.fn):
            raise TrajectoryError(
                f"a function profile needs a callable t -> lambda, got {self.fn!r}"
            )
        if self.kind == "ramp":
            if not (np.isfinite(self.duration) and self.duration > 0):
                raise TrajectoryError(
                    f"ramp duration must be finite and > 0 [s], got {self.duration!r}"
                )
            f0, f1 = self.values
            if f0.shape != f1.shape and min(f0.size, f1.size) != 1:
                raise TrajectoryError(
                    f"ramp ends must have the same size, got {f0.tolist()} and {f1.tolist()}"
                )

    @classmethod
    def constant(cls, f: Any) -> ForceProfile:
        """``lambda_d(t) = f`` for all t; f a number or (k,) numbers."""
        return cls("constant", (_vector(f, "constant force"),))

    @classmethod
    def ramp(cls, f0: Any, f1: Any, duration: float) -> ForceProfile:
        """From ``f0`` at t <= 0 to ``f1`` at t >= ``duration`` [s], C^4 (9th-order smoothstep)."""
        try:
            T = float(duration)
        except (TypeError, ValueError):
            raise TrajectoryError(f"ramp duration must be a number [s], got {duration!r}") from None
        return cls("ramp", (_vector(f0, "ramp start f0"), _vector(f1, "ramp end f1")), T)

    @classmethod
    def function(cls, fn: Callable[[float], Any]) -> ForceProfile:
        """``lambda_d(t) = fn(t)``; ``fn`` takes a time [s] and returns a number or (k,)."""
        return cls("function", (), 0.0, fn)

    @classmethod
    def of(cls, value: Any) -> ForceProfile:
        """A profile as given, a callable as :meth:`function`, else :meth:`constant`."""
        if isinstance(value, ForceProfile):
            return value
        if callable(value):
            return cls.function(value)
        return cls.constant(value)

    @property
    def constant_value(self) -> np.ndarray | None:
        """The value of a constant profile (k,), None for the others."""
        return self.values[0].copy() if self.kind == "constant" else None

    def __call__(self, t: float) -> np.ndarray:
        """``lambda_d`` at time ``t`` [s]: (k,) (1 entry for a scalar profile)."""
        if self.kind == "constant":
            return self.values[0]
        if self.kind == "ramp":
            x = min(max(float(t) / self.duration, 0.0), 1.0)
            s = x**5 * (126 + x * (-420 + x * (540 + x * (-315 + x * 70))))
            f0, f1 = self.values
            return f0 + s * (f1 - f0)
        assert self.fn is not None
        return _vector(self.fn(float(t)), f"force profile value at t = {float(t):.6g} s")


__all__ = ["ForceProfile"]

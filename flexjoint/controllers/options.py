"""Options of the recipe (:mod:`~flexjoint.controllers.recipe`): Adaptation and Robust.

Small frozen dataclasses, validated when made: the adaptive motion stage's gain
and base-parameter choice, and the robust torque stage's law, bounds and layers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from flexjoint.controllers.errors import GainError
from flexjoint.controllers.gains import diagonal, frozen_vector
from flexjoint.controllers.torque import LAWS
from flexjoint.exceptions import ControllerError


def _numbers(value: Any, name: str, error: type[ControllerError]) -> np.ndarray:
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise error(f"{name} must be numbers, got {value!r}") from None


def _bound(value: Any, name: str, *, positive: bool) -> Any:
    """``value`` as a float or a read-only 1-D copy, entries finite and >= 0 (> 0)."""
    arr = _numbers(value, name, GainError)
    if arr.ndim == 0:
        return float(diagonal(arr, 1, name, allow_zero=not positive)[0])
    if arr.ndim > 1 or arr.size == 0:
        raise GainError(
            f"{name} must be a scalar or a non-empty 1-D array, got shape {arr.shape} ({value!r})"
        )
    return frozen_vector(arr, name, allow_zero=not positive)


@dataclass(frozen=True)
class Adaptation:
    """Option of :func:`two_stage`: adapt the link parameters, eq. (25) with (31).

    Attributes
    ----------
    gain
        ``Gamma^-1``: a scalar or the (r,) diagonal, finite and >= 0
        [parameter units^2 / (N m rad)]; r = 10 n, or the number of base
        parameters with ``base``.
    base
        Adapt the identifiable base parameters only
        (:func:`~flexjoint.system.regressors.base_parameters`).
    q_ref
        A configuration (n,) [rad] on the constraint around which the base
        parameters are found; needed with ``base``.
    """

    gain: Any = 1.0
    base: bool = False
    q_ref: Any = None

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "gain", _bound(self.gain, "Adaptation gain (Gamma^-1)", positive=False)
        )
        if not isinstance(self.base, bool):
            raise ControllerError(f"Adaptation base must be True or False, got {self.base!r}")
        if self.q_ref is not None:
            q = _numbers(self.q_ref, "Adaptation q_ref", ControllerError)
            if q.ndim != 1 or not np.all(np.isfinite(q)):
                raise ControllerError(
                    f"Adaptation q_ref must be a finite 1-D configuration [rad], got {self.q_ref!r}"
                )
            q = q.copy()
            q.setflags(write=False)
            object.__setattr__(self, "q_ref", q)
        if self.base and self.q_ref is None:
            raise ControllerError(
                "Adaptation(base=True) needs q_ref, a configuration on the constraint "
                "around which the base parameters are found"
            )


@dataclass(frozen=True)
class Robust:
    """Option of :func:`two_stage`: the robust torque stage (28).

    Attributes
    ----------
    law
        ``"per-parameter"`` (40): a bound and a layer per component of ``P_t``;
        ``"single"`` (30): one bound and one layer.
    rho
        Bounds [units of ``P_t``]: None for the default ``0.5 |P_t_hat|`` per component
        (or ``0.5 ||P_t_hat||`` for ``"single"``, see docs/scenario.md), else a
        scalar or (4 n + 1,) vector, finite and >= 0.
    epsilon
        Boundary layer(s), finite and > 0, a scalar or (4 n + 1,).
    """

    law: str = "per-parameter"
    rho: Any = None
    epsilon: Any = 0.3

    def __post_init__(self) -> None:
        if self.law not in LAWS:
            raise ControllerError(f"unknown robust law {self.law!r}; use one of {LAWS}")
        if self.rho is not None:
            object.__setattr__(self, "rho", _bound(self.rho, "Robust rho", positive=False))
        object.__setattr__(self, "epsilon", _bound(self.epsilon, "Robust epsilon", positive=True))


__all__ = ["Adaptation", "Robust"]

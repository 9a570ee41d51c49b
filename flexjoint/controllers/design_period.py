"""A shorter control period at which the gain design finds gains (after a NoGainsError)."""

from __future__ import annotations

from typing import Any

from ..exceptions import FlexJointError, NoGainsError
from .design import design_gains

#: Shorter periods tried by :func:`period_with_gains`, as fractions of the period.
PERIOD_FRACTIONS = (0.5, 0.25, 0.2, 0.1, 0.05)


def period_with_gains(
    system: Any,
    T: float,
    error: NoGainsError,
    *,
    margin: float = 2.0,
    reference: Any = None,
    q: Any = None,
    derivatives: str = "difference",
    tries: int = 2,
) -> float | None:
    """A shorter period at which :func:`~.design.design_gains` finds gains, or None.

    The candidates are ``T`` times :data:`PERIOD_FRACTIONS`, from the first below the
    Nyquist bound of ``error``'s causes (``T < pi / mode``) if it names one; at most
    ``tries`` of them are designed (with ``reference``, verified, as the run would).
    """
    bound = T if error.below is None else min(T, error.below)
    candidates = [f * T for f in PERIOD_FRACTIONS if f * T < bound] or [PERIOD_FRACTIONS[-1] * T]
    for period in candidates[:tries]:
        try:
            design_gains(system, period, margin=margin, reference=reference, q=q,
                         derivatives=derivatives)  # fmt: skip
        except FlexJointError:
            continue
        return period
    return None


__all__ = ["PERIOD_FRACTIONS", "period_with_gains"]

"""A shorter control period at which the gain design finds gains (after a NoGainsError)."""

from __future__ import annotations

from typing import Any

from flexjoint.controllers.errors import NoGainsError
from flexjoint.controllers.tuning.design import design_gains
from flexjoint.exceptions import FlexJointError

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


def no_gains_at(
    name: str,
    system: Any,
    reference: Any,
    period: float,
    margin: float,
    derivatives: str,
    exc: NoGainsError,
) -> NoGainsError:
    """``exc`` for arm ``name``'s scenario, with a shorter period at which gains exist if found."""
    shorter = period_with_gains(
        system, period, exc, margin=margin, reference=reference, derivatives=derivatives
    )
    if shorter is None:
        tail = "the shorter periods tried have no gains either (see the causes)"
    else:
        tail = f"gains exist at T = {shorter:g} s (--period {shorter:g})"
    return NoGainsError(
        f"{name!r} has no gains at T = {period:g} s: {exc}; {tail}",
        exc.joint,
        exc.loop,
        exc.causes,
        exc.below,
    )


__all__ = ["PERIOD_FRACTIONS", "no_gains_at", "period_with_gains"]

"""The status of a run: what its errors and input did in the final (settle) window.

A run log's metadata key ``status`` says how the *simulation* ended
(``"completed"``, ``"diverged"``, ``"interrupted"``, ``"failed"``; issue 11).
:func:`run_status` turns a completed run into a verdict on the *closed loop*
from the window ``t > settle`` (docs/arms_loading.md, run status):

``"too short"``
    the run ended before ``settle``: nothing to judge (no NaN "stable").
``"saturated"``
    a motor hit its torque limit when it mattered (docs/friction.md): some joint's
    applied torque ``u_applied`` differs from the commanded ``u`` in a tick of the
    window, or in more than ``saturation`` (a fraction) of all the run's ticks.
``"chattering"``
    the input jumps tick to tick: some joint's largest change of ``u`` between
    two ticks exceeds ``chatter`` times the largest ``|u|`` of the window, and
    its total variation exceeds ``chatter_variation`` times its range (it goes
    back and forth, it does not just move fast).
``"stable"``
    every ``|q - q_d|`` is within ``tracking`` and every ``|lambda - lambda_d|``
    within ``force`` times the largest ``|lambda_d|`` of the window (or
    ``force_floor``, whichever is larger).
``"oscillating"``
    an error above its tolerance oscillates without decaying (a limit cycle):
    its peak-to-peak swing in the second half of the window is at least
    ``decay`` times that of the first half and above its tolerance, and it
    crosses its mean at least ``crossings`` times.
``"not settled"``
    any other error above its tolerance (a steady offset, a slow decay or drift).

A stopped run
keeps issue 11's status with its time (``"diverged at t = 0.098 s"``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from flexjoint.exceptions import SimulationError
from flexjoint.loop.runlog import RunLog

#: The verdicts of a completed run (see the module docstring).
STATUSES: tuple[str, ...] = (
    "stable",
    "not settled",
    "oscillating",
    "chattering",
    "saturated",
    "too short",
)
#: Default start of the settle window [s] (the paper's "after 3 s").
DEFAULT_SETTLE = 3.0


@dataclass(frozen=True)
class SettleTolerances:
    """What "settled" means (every value finite and > 0).

    Attributes
    ----------
    tracking
        Largest ``|q - q_d|`` of a settled run [rad, or m for a prismatic joint].
    force
        Largest ``|lambda - lambda_d|`` as a fraction of the window's largest
        ``|lambda_d|`` [-].
    force_floor
        Force tolerance when ``lambda_d`` is (nearly) zero [N].
    chatter
        A tick-to-tick change of ``u`` above this fraction of the window's largest
        ``|u|`` is a jump [-].
    chatter_variation
        ...if the total variation of that ``u`` exceeds its range this many times [-].
    decay
        An error whose swing in the second half of the window is at least this
        fraction of the first half's has not decayed [-].
    crossings
        Crossings of its mean that make a non-decaying error an oscillation.
    saturation
        A run whose joint saturates in more than this fraction of its ticks (or in
        any tick of the window) is "saturated" [-].
    """

    tracking: float = 1e-3
    force: float = 0.01
    force_floor: float = 1e-3
    chatter: float = 0.1
    chatter_variation: float = 20.0
    decay: float = 0.5
    crossings: int = 4
    saturation: float = 0.05

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise SimulationError(f"SettleTolerances.{f.name} must be a number, got {value!r}")
            if not (math.isfinite(value) and value > 0):
                raise SimulationError(
                    f"SettleTolerances.{f.name} must be finite and > 0, got {value!r}"
                )


def check_settle(settle: object) -> float:
    """``settle`` as a float >= 0 [s], or a :class:`SimulationError` naming it."""
    try:
        value = float(settle)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise SimulationError(f"settle must be a time in seconds, got {settle!r}") from None
    if not (math.isfinite(value) and value >= 0):
        raise SimulationError(f"settle must be finite and >= 0 [s], got {settle!r}")
    return value


def _stopped(log: RunLog) -> str | None:
    """Issue 11's status of a run that did not complete, with its time; None if it completed."""
    end = float(log.t[-1]) if len(log) else 0.0
    if log.diverged:
        return f"diverged at t = {float(log.metadata.get('diverged_at', end)):.3f} s"
    if log.status in ("interrupted", "failed"):
        return f"{log.status} at t = {float(log.metadata.get('stopped_at', end)):.3f} s"
    return None


def _swing(e: np.ndarray) -> np.ndarray:
    return np.ptp(e, axis=0) if len(e) else np.zeros(e.shape[1:])


def _oscillating(e: np.ndarray, tol: np.ndarray, tols: SettleTolerances) -> bool:
    """Whether a column of ``e`` (rows: ticks of the window) is a non-decaying oscillation."""
    if len(e) < 4:
        return False
    half = len(e) // 2
    first, second = _swing(e[:half]), _swing(e[half:])
    centred = e - e.mean(axis=0)
    crossings = np.sum(np.diff(np.signbit(centred), axis=0), axis=0)
    return bool(
        np.any((second > tol) & (second >= tols.decay * first) & (crossings >= tols.crossings))
    )


def _saturated(
    log: RunLog, window: np.ndarray, tols: SettleTolerances, settle: float
) -> str | None:
    """Why the run is "saturated" (see the module docstring), or None."""
    applied = log.signals.get("u_applied")
    if applied is None or not len(applied):
        return None
    sat = log.u != applied
    in_window = sat[window].sum(axis=0)
    fraction = sat.mean(axis=0)
    hit = (in_window > 0) | (fraction > tols.saturation)
    if not np.any(hit):
        return None
    j = int(np.argmax(np.where(hit, fraction, -1.0)))
    period = float(log.t[1] - log.t[0]) if len(log) > 1 else 0.0
    return (
        f"u[{j}] saturated in {int(sat[:, j].sum())} ticks ({sat[:, j].sum() * period:.3g} s, "
        f"{fraction[j]:.1%} of the run; tolerance {tols.saturation:.0%}), "
        f"{int(in_window[j])} of them after {settle:g} s"
    )


def input_chatter(u: np.ndarray) -> tuple[float, float]:
    """Largest tick-to-tick change of ``u`` [N m] and its ratio to the largest ``|u|`` [-].

    ``u`` is (ticks, n); an input of fewer than two ticks gives ``(0, 0)``.
    """
    if len(u) < 2:
        return 0.0, 0.0
    step = float(np.max(np.abs(np.diff(u, axis=0))))
    scale = float(np.max(np.abs(u)))
    return step, step / scale if scale > 0 else 0.0


def run_status(
    log: RunLog, settle: float = DEFAULT_SETTLE, tolerances: SettleTolerances | None = None
) -> tuple[str, str]:
    """The status of a run and the reason, in words with the numbers.

    Parameters
    ----------
    log
        A run log (complete, or stopped: then issue 11's status is returned).
    settle
        Start of the settle window [s]: errors and input are judged on ``t > settle``.
    tolerances
        What "settled" means (default :class:`SettleTolerances`).

    Returns
    -------
    tuple[str, str]
        ``(status, reason)``: a status of :data:`STATUSES` (or ``"diverged at
        t = ... s"`` etc.) and a sentence with the measured values and tolerances.
    """
    settle = check_settle(settle)
    tols = SettleTolerances() if tolerances is None else tolerances
    if not isinstance(tols, SettleTolerances):
        raise SimulationError(f"tolerances must be a SettleTolerances, got {tols!r}")
    stopped = _stopped(log)
    if stopped is not None:
        return stopped, str(log.metadata.get("message", "the run did not complete"))
    end = float(log.t[-1]) if len(log) else 0.0
    window = log.t > settle
    if not np.any(window) or end <= settle:
        return "too short", (
            f"the run ends at t = {end:.3f} s, before the settle time {settle:g} s: nothing "
            "to judge (run longer or pass a smaller settle)"
        )
    saturated = _saturated(log, window, tols, settle)
    if saturated is not None:
        return "saturated", saturated
    u = log.u[window]
    if len(u) >= 2:
        scale = float(np.max(np.abs(u)))
        du = np.abs(np.diff(u, axis=0))
        steps, variation, moved = du.max(axis=0), du.sum(axis=0), np.ptp(u, axis=0)
        jumps = (steps > tols.chatter * scale) & (variation > tols.chatter_variation * moved)
        if scale > 0 and np.any(jumps):
            j = int(np.argmax(np.where(jumps, steps, -1.0)))
            return "chattering", (
                f"u[{j}] jumps by up to {steps[j]:.3g} N m between ticks ({steps[j] / scale:.0%} "
                f"of max |u| = {scale:.3g} N m; tolerance {tols.chatter:.0%}) after {settle:g} s"
            )
    e_q = log.q[window] - log.q_des[window]
    e_f = log.lam[window] - log.lam_des[window]
    lam_scale = float(np.max(np.abs(log.lam_des[window]))) if e_f.size else 0.0
    f_tol = max(tols.force * lam_scale, tols.force_floor)
    worst_q = float(np.max(np.abs(e_q))) if e_q.size else 0.0
    worst_f = float(np.max(np.abs(e_f))) if e_f.size else 0.0
    measured = (
        f"after {settle:g} s max |q - q_d| = {worst_q:.3g} (tolerance {tols.tracking:g}), "
        f"max |lambda - lambda_d| = {worst_f:.3g} (tolerance {f_tol:.3g})"
    )
    if worst_q <= tols.tracking and worst_f <= f_tol:
        return "stable", measured
    if _oscillating(e_q, np.full(e_q.shape[1], tols.tracking), tols) or _oscillating(
        e_f, np.full(e_f.shape[1], f_tol), tols
    ):
        return "oscillating", measured + "; an error swings without decaying (a limit cycle)"
    return "not settled", measured


__all__ = [
    "DEFAULT_SETTLE",
    "STATUSES",
    "SettleTolerances",
    "check_settle",
    "input_chatter",
    "run_status",
]

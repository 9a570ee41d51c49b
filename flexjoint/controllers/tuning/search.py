"""The rate search of the gain design: the largest stable rates of each joint's loops.

:func:`~flexjoint.controllers.tuning.design.design_gains` gives each loop both poles at one
rate and takes the largest rate whose sampled loop is stable with the gains times 1,
sqrt(margin) and margin (docs/gain_design.md). The search is a geometric grid of
rates (:data:`GRID`, as multiples of 1/T) up to the first unstable one, then 16
bisections. :func:`largest` runs it for many problems at once (a joint's 14 torque
rates): the grid in one batch, the bisections four levels at a time (every midpoint
the next four steps could visit, then the path they take), so it reaches exactly the
rate the one-at-a-time search reaches (``tests/test_design_search.py``) with a few
stacked eigenvalue calls (:mod:`~.loop_batch`) instead of thousands of small ones.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from flexjoint.controllers.tuning.loop_batch import loop_radii, torque_radii
from flexjoint.controllers.tuning.loops import LoopJoint

#: The rates tried, as multiples of 1/T (a geometric grid, refined by bisection).
GRID = np.geomspace(1e-4, 3.0, 32)
#: Bisection steps after the grid, and how many are evaluated in one batch.
BISECTIONS = 16
LEVELS = 1
#: Grid rates evaluated in one batch (the grid stops at the first unstable rate).
GRID_CHUNK = 4
#: Lemma 1 is met with this factor to spare: K_lD >= spare / (4 Lambda_t^2 K_tD).
LEMMA_SPARE = 1.5
#: Torque-loop rates tried, as fractions of the fastest one the margin allows.
TORQUE_FRACTIONS = tuple(np.geomspace(1.0, 0.01, 14))

#: ``stable(rows, omega)``: problems ``rows`` (R,) at rates (R, K) [1/s] -> (R, K) bool.
Stable = Callable[[np.ndarray, np.ndarray], np.ndarray]


def factors(m: float) -> tuple[float, ...]:
    """The gain factors a loop must be stable at: 1, sqrt(m) and m.

    Stability need not be monotonic in the gains when a link mode lies near the
    Nyquist rate.
    """
    return (1.0, float(np.sqrt(m)), m)


def largest(stable: Stable, T: float, problems: int) -> np.ndarray:
    """Largest rate omega [1/s] of each problem with ``stable`` (grid, then bisected); 0 if none.

    ``stable(rows, omega)`` is called with the indices (R,) of the problems still searched
    and their rates (R, K); it returns (R, K) bools.
    """
    rates = GRID / T
    good, bad = np.zeros(problems), np.zeros(problems)
    active = np.zeros(problems, dtype=bool)
    open_ = np.ones(problems, dtype=bool)  # no grid rate has failed yet
    for k in range(0, rates.size, GRID_CHUNK):  # the grid a few rates at a time, to the first fail
        chunk = rates[k : k + GRID_CHUNK]
        rows = np.flatnonzero(open_)
        ok = np.asarray(stable(rows, np.broadcast_to(chunk, (rows.size, chunk.size)).copy()))
        for r, p in enumerate(map(int, rows)):
            fails = np.flatnonzero(~ok[r])
            if fails.size == 0:
                good[p] = chunk[-1]
                continue
            i = k + int(fails[0])
            good[p] = rates[i - 1] if i > 0 else 0.0
            bad[p], active[p], open_[p] = rates[i], i > 0, False
        if not open_.any():
            break
    if not active.any():
        return good
    rows = np.flatnonzero(active)
    nodes = 2**LEVELS - 1
    for _ in range(BISECTIONS // LEVELS):
        lo, hi, mid = (np.zeros((rows.size, nodes + 1)) for _ in range(3))
        lo[:, 1], hi[:, 1] = good[rows], bad[rows]
        for i in range(1, nodes + 1):  # heap order: node i's children are 2i (unstable), 2i+1
            mid[:, i] = 0.5 * (lo[:, i] + hi[:, i])
            if 2 * i <= nodes:
                lo[:, 2 * i], hi[:, 2 * i] = lo[:, i], mid[:, i]
                lo[:, 2 * i + 1], hi[:, 2 * i + 1] = mid[:, i], hi[:, i]
        res = np.asarray(stable(rows, mid[:, 1:]))
        for r, p in enumerate(map(int, rows)):
            i = 1
            for _ in range(LEVELS):
                if res[r, i - 1]:
                    good[p], i = mid[r, i], 2 * i + 1
                else:
                    bad[p], i = mid[r, i], 2 * i
    return good


def torque_gains(omega: np.ndarray, I_ts: float, B_ts: float) -> tuple[np.ndarray, np.ndarray]:
    """``(K_tD, Lambda_t)`` with both torque-loop poles at ``-omega`` (K_tD kept > 0)."""
    w = np.asarray(omega, dtype=float)
    return np.maximum(w * I_ts - B_ts, 0.1 * w * I_ts), w


def torque_rate(d: LoopJoint, T: float, m: float) -> float:
    """The fastest torque rate omega_t [1/s] whose torque loop is stable at every factor."""
    I_ts, B_ts = d.I_m / d.K_s, d.B_m / d.K_s
    fs = np.array(factors(m))

    def stable(rows: np.ndarray, w: np.ndarray) -> np.ndarray:
        k, lam = torque_gains(w, I_ts, B_ts)
        r = torque_radii(d, k[..., None] * fs, lam[..., None] * fs, T)
        return np.all(r < 1.0, axis=-1)

    return float(largest(stable, T, 1)[0])


def joint_stable(
    ds: tuple[LoopJoint, ...], gains: np.ndarray, T: float, derivatives: str, m: float
) -> np.ndarray:
    """Whether each joint loop of ``gains`` (..., 4) is stable at every factor and damping.

    The largest factor first: a loop it leaves unstable is not tried at the others.
    """
    G = np.asarray(gains, dtype=float)
    ok = np.ones(G.shape[:-1], dtype=bool)
    for f in factors(m)[::-1]:
        for d in ds:
            idx = np.nonzero(ok)
            if idx[0].size:
                ok[idx] = loop_radii(d, G[idx] * f, T, derivatives) < 1.0
    return ok


def motion_rates(
    ds: tuple[LoopJoint, ...], w_t: float, T: float, derivatives: str, m: float
) -> list[tuple[float, float]]:
    """``(omega_l, omega_t)`` for each torque rate ``f w_t`` of :data:`TORQUE_FRACTIONS`.

    ``omega_l`` [1/s] is the fastest motion rate whose whole joint loop is stable with
    ``K_lD = max(omega_l a, Lemma 1's floor)``, ``Lambda_l = omega_l`` and the torque
    gains of that rate, at every factor and link damping of ``ds``.
    """
    d = ds[0]
    I_ts, B_ts = d.I_m / d.K_s, d.B_m / d.K_s
    wt = np.array(TORQUE_FRACTIONS) * w_t
    kt, lt = torque_gains(wt, I_ts, B_ts)
    k_min = LEMMA_SPARE / (4.0 * lt * lt * kt)  # Lemma 1: K_lD > 1/(4 Lambda_t^2 K_tD)

    def stable(rows: np.ndarray, w: np.ndarray) -> np.ndarray:
        K_l = np.maximum(w * d.a, k_min[rows, None])
        G = np.stack(np.broadcast_arrays(K_l, w, kt[rows, None], lt[rows, None]), axis=-1)
        return joint_stable(ds, G, T, derivatives, m)

    omega = largest(stable, T, wt.size)
    return [(float(o), float(f * w_t)) for o, f in zip(omega, TORQUE_FRACTIONS, strict=True)]


__all__ = [
    "BISECTIONS",
    "GRID",
    "GRID_CHUNK",
    "LEMMA_SPARE",
    "LEVELS",
    "TORQUE_FRACTIONS",
    "factors",
    "joint_stable",
    "largest",
    "motion_rates",
    "torque_gains",
    "torque_rate",
]

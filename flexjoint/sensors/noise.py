"""Counter-based Gaussian noise: the same numbers from numpy and from the C++ kernel.

A normal sample is a pure function of ``(seed, tick, lane)``, so it does not depend
on the order of the calls or on the backend:

* ``h(w) = m(m(m(seed) ^ tick) ^ (2 lane + w))`` for ``w = 0, 1``, where ``m`` is
  the splitmix64 step ``m(x) = mix(x + 0x9E3779B97F4A7C15)`` with Stafford's
  "Mix13" finaliser ``mix`` (all arithmetic modulo 2^64);
* ``u_w = ((h(w) >> 12) + 1/2) 2^-52``, a uniform number in (0, 1) (exact in binary64);
* Box-Muller: ``N = sqrt(-2 ln u_0) cos(2 pi u_1)``.

The hashing is exact integer arithmetic (vectorised uint64 numpy here); the
logarithm and cosine are the C library's (:mod:`math` here, ``std::log`` and
``std::cos`` in ``cpp/include/flexjoint/sensors.hpp``), so both backends give the
same bits. ``cpp/include/flexjoint/sensors.hpp`` implements the same formulas.
"""

from __future__ import annotations

import math

import numpy as np

MASK = (1 << 64) - 1
GAMMA = 0x9E3779B97F4A7C15
M1 = 0xBF58476D1CE4E5B9
M2 = 0x94D049BB133111EB
TWO_PI = 2.0 * math.pi
_SCALE = 2.0**-52


def splitmix(x: int) -> int:
    """One splitmix64 step of the integer ``x`` (modulo 2^64)."""
    z = (x + GAMMA) & MASK
    z = ((z ^ (z >> 30)) * M1) & MASK
    z = ((z ^ (z >> 27)) * M2) & MASK
    return z ^ (z >> 31)


def _splitmix_array(x: np.ndarray) -> np.ndarray:
    """:func:`splitmix` of every entry of a uint64 array (wrapping arithmetic)."""
    z = x + np.uint64(GAMMA)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(M1)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(M2)
    return z ^ (z >> np.uint64(31))


def uniforms(seed: int, tick: int, lanes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The two uniform numbers in (0, 1) of each lane (m,) at ``tick``: ``(u_0, u_1)``."""
    base = np.uint64(splitmix(splitmix(seed & MASK) ^ (tick & MASK)))
    stream = 2 * np.asarray(lanes, dtype=np.uint64)
    out = []
    for w in (0, 1):
        with np.errstate(over="ignore"):
            h = _splitmix_array(base ^ (stream + np.uint64(w)))
        out.append(((h >> np.uint64(12)).astype(np.float64) + 0.5) * _SCALE)
    return out[0], out[1]


def normals(seed: int, tick: int, lanes: np.ndarray) -> np.ndarray:
    """Standard normal samples (m,) of ``lanes`` at ``tick`` (see the module docstring)."""
    u0, u1 = uniforms(seed, tick, lanes)
    log, sqrt, cos = math.log, math.sqrt, math.cos
    return np.array(
        [
            sqrt(-2.0 * log(a)) * cos(TWO_PI * b)
            for a, b in zip(u0.tolist(), u1.tolist(), strict=True)
        ],
        dtype=float,
    )


__all__ = ["normals", "splitmix", "uniforms"]

"""The sensors of one system as per-lane arrays: what both backends of the pipeline run.

The truth of one tick is one vector ``z`` (6 n + 2 kappa,) with the signals of
:data:`~flexjoint.sensors.settings.SIGNALS` in order,
``(q, q', tau_s, tau_s', lambda, lambda', q_m, q_m')``; each entry is a *lane*.
:class:`Lanes` holds, per lane, the noise, bias, quantisation step, filter pole,
delay and (for a differenced rate) the lane it is formed from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from flexjoint.sensors.errors import SensorError
from flexjoint.sensors.settings import RATE_OF, SIGNALS, Channel, PerElement, Sensors

#: ``Lanes.source`` of a lane read by a sensor of its own.
MEASURED = -1


def pole(cutoff: float | None, period: float) -> float:
    """``a = exp(-2 pi f_c T)`` of a first-order low-pass at period ``T`` [s] (0: no filter)."""
    return 0.0 if cutoff is None else math.exp(-2.0 * math.pi * cutoff * period)


@dataclass(frozen=True, eq=False)
class Lanes:
    """Per-lane settings (L = 6 n + 2 kappa,) of a :class:`Sensors` on an (n, kappa) system.

    Attributes
    ----------
    sizes
        Number of lanes of each signal, in :data:`SIGNALS` order.
    noise, bias, step
        Standard deviation, offset and quantisation step (0: none) [unit of the lane].
    pole
        ``a`` of the sensor's first-order filter (0: none).
    delay
        Ticks of delay (int64).
    source
        :data:`MEASURED`, or the lane a differenced rate is formed from (int64).
    rate_pole
        ``a`` of the filter on a differenced rate (0: none).
    period
        Control period T [s].
    seed
        Seed of the noise.
    """

    sizes: tuple[int, ...]
    noise: np.ndarray
    bias: np.ndarray
    step: np.ndarray
    pole: np.ndarray
    delay: np.ndarray
    source: np.ndarray
    rate_pole: np.ndarray
    period: float
    seed: int

    @property
    def size(self) -> int:
        """L, the number of lanes."""
        return int(sum(self.sizes))

    def offsets(self) -> dict[str, tuple[int, int]]:
        """``{signal: (first lane, end)}``."""
        out, start = {}, 0
        for name, size in zip(SIGNALS, self.sizes, strict=True):
            out[name] = (start, start + size)
            start += size
        return out

    def arrays(self) -> dict[str, Any]:
        """The arrays by name, as the C++ pipeline's constructor takes them."""
        return {
            "noise": self.noise,
            "bias": self.bias,
            "step": self.step,
            "pole": self.pole,
            "delay": self.delay,
            "source": self.source,
            "rate_pole": self.rate_pole,
        }


def _broadcast(value: PerElement, size: int, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return np.full(size, float(arr))
    if arr.shape != (size,):
        raise SensorError(
            f"{what} has {arr.size} values {tuple(arr.tolist())}; the signal has {size} "
            f"elements: give one number or {size}"
        )
    return arr.copy()


def lanes(sensors: Sensors, n: int, kappa: int, period: float) -> Lanes:
    """The per-lane arrays of ``sensors`` on a system of ``n`` joints and ``kappa`` constraints.

    Raises
    ------
    SensorError
        A per-element setting has the wrong length, or ``period`` is not > 0.
    """
    if not isinstance(sensors, Sensors):
        raise SensorError(f"sensors must be a flexjoint.sensors.Sensors, got {sensors!r}")
    if not (period > 0 and math.isfinite(period)):
        raise SensorError(f"the control period must be > 0 [s], got {period!r}")
    sizes = tuple(kappa if name in ("lam", "dlam") else n for name in SIGNALS)
    L = sum(sizes)
    noise, bias, step = np.zeros(L), np.zeros(L), np.zeros(L)
    poles, rate_poles = np.zeros(L), np.zeros(L)
    delay = np.zeros(L, dtype=np.int64)
    source = np.full(L, MEASURED, dtype=np.int64)
    start: dict[str, int] = {}
    offset = 0
    for name, size in zip(SIGNALS, sizes, strict=True):
        start[name] = offset
        offset += size
    for name, size in zip(SIGNALS, sizes, strict=True):
        a, b = start[name], start[name] + size
        spec = getattr(sensors, name)
        if not isinstance(spec, Channel):  # a Difference of the signal it is the rate of
            base = start[RATE_OF[name]]
            source[a:b] = np.arange(base, base + size)
            rate_poles[a:b] = pole(spec.cutoff, period)
            continue
        where = f"sensors.{name}"
        noise[a:b] = _broadcast(spec.noise, size, f"{where}.noise")
        bias[a:b] = _broadcast(spec.bias, size, f"{where}.bias")
        if spec.counts is not None:
            gear = _broadcast(spec.gear_ratio, size, f"{where}.gear_ratio")
            step[a:b] = 2.0 * math.pi / (spec.counts * gear)
        else:
            step[a:b] = _broadcast(spec.step, size, f"{where}.step")
        poles[a:b] = pole(spec.bandwidth, period)
        delay[a:b] = spec.delay
    return Lanes(
        sizes, noise, bias, step, poles, delay, source, rate_poles, float(period), sensors.seed
    )


__all__ = ["MEASURED", "Lanes", "lanes", "pole"]

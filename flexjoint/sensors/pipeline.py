"""One tick of the sensors, in Python (the reference; ``_native_sensors`` mirrors it).

At tick k, for every lane read by a sensor (``source == MEASURED``), with truth ``z_k``:

1. bandwidth: ``f_k = a f_{k-1} + (1 - a) z_k``, ``f_0 = z_0`` (the sensor starts
   settled), ``a = exp(-2 pi f_c T)``; no filter: ``f_k = z_k``;
2. bias and noise: ``s_k = (f_k + bias) + sigma N(seed, k, lane)``;
3. quantisation (step ``d`` > 0): ``s_k = d rint(s_k / d)`` (round half to even);
4. delay of D ticks: the controller gets ``y_k = s_{k-D}`` (``s_0`` while k < D).

A differenced rate lane j of signal lane p gets ``r_k = (y_k[p] - y_{k-1}[p]) / T``
(``r_0 = 0``), filtered as ``g_k = b g_{k-1} + (1 - b) r_k`` (``g_{-1} = 0``).
"""

from __future__ import annotations

import numpy as np

from flexjoint.sensors.lanes import MEASURED, Lanes
from flexjoint.sensors.noise import normals


class PythonPipeline:
    """The sensors' state over a run: filters, delay lines, the previous readings.

    Parameters
    ----------
    lanes
        From :func:`~flexjoint.sensors.lanes.lanes`.
    """

    backend = "python"

    def __init__(self, lanes: Lanes) -> None:
        self.lanes = lanes
        L = lanes.size
        sensed = lanes.source == MEASURED
        self._sensed = np.flatnonzero(sensed)
        self._filtered = np.flatnonzero(sensed & (lanes.pole > 0))
        self._noisy = np.flatnonzero(sensed & (lanes.noise > 0))
        self._quantised = np.flatnonzero(sensed & (lanes.step > 0))
        self._rates = np.flatnonzero(~sensed)
        self._depth = int(lanes.delay.max(initial=0)) + 1
        self._lane_index = np.arange(L)
        self.reset()

    def reset(self) -> None:
        """Forget the run: the next :meth:`step` is tick 0."""
        L = self.lanes.size
        self._f = np.zeros(L)
        self._ring = np.zeros((self._depth, L))
        self._previous = np.zeros(L)
        self._rate = np.zeros(L)

    def step(self, tick: int, z: np.ndarray) -> np.ndarray:
        """The readings y (L,) the controller gets at ``tick`` from the truth ``z`` (L,)."""
        ln = self.lanes
        filt, noisy, quant, rates = self._filtered, self._noisy, self._quantised, self._rates
        if tick == 0:
            self._f[:] = z
        elif filt.size:
            a = ln.pole[filt]
            self._f[filt] = a * self._f[filt] + (1.0 - a) * z[filt]
        s = np.where(ln.pole > 0, self._f, z) + ln.bias
        if noisy.size:
            s[noisy] = s[noisy] + ln.noise[noisy] * normals(ln.seed, tick, noisy)
        if quant.size:
            d = ln.step[quant]
            s[quant] = d * np.rint(s[quant] / d)
        depth = self._depth
        if tick == 0:
            self._ring[:] = s
        else:
            self._ring[tick % depth] = s
        y = self._ring[(tick - ln.delay) % depth, self._lane_index]
        if rates.size:
            src = ln.source[rates]
            r = np.zeros(rates.size) if tick == 0 else (y[src] - self._previous[src]) / ln.period
            b = ln.rate_pole[rates]
            self._rate[rates] = b * self._rate[rates] + (1.0 - b) * r
            y[rates] = self._rate[rates]
            self._previous[:] = y
        return y


__all__ = ["PythonPipeline"]

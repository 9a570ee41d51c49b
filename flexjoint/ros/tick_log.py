"""What ``ros-sim`` keeps of its ticks: a :class:`~flexjoint.loop.RunLog` of the plant's side.

The simulator knows the truth and the commands it applied, not the controller's
desired values: ``q_des``, ``lam_des`` and ``tau_sd`` are NaN in its log.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flexjoint.loop.runlog import RunLog
from flexjoint.plant.measurement import Measurement
from flexjoint.plant.plant import Plant


class TickLog:
    """The rows of ``N`` ticks of a plant, filled as the simulator runs.

    Parameters
    ----------
    plant
        The simulated plant (for its sizes and state layout).
    rows
        Ticks to keep room for (the run's ticks + 1).
    period
        The control period [s].
    """

    def __init__(self, plant: Plant, rows: int, period: float) -> None:
        n, k = plant.n, plant.kappa
        self._plant = plant
        self.period = period
        ts = n if plant.layout.mixed else plant.n_flexible
        #: the width of each signal; NaN: what the simulator does not know
        self._widths = {
            **{s: (n, 0.0) for s in ("q", "dq", "qm", "dqm", "u", "u_applied")},
            **{"q_des": (n, np.nan), "tau_sd": (n, np.nan), "lam_des": (k, np.nan)},
            **{"lam": (k, 0.0), "psi": (k, 0.0), "tau_s": (ts, 0.0)},
        }
        self.signals: dict[str, np.ndarray] = {}
        self._grow(min(rows, 10_001))  # more as the run goes on (a long run is not preallocated)
        self._x = np.zeros(plant.size)  # the state of the last row (mixed layouts)
        self.rows = 0  # rows with a state
        self.commands = 0  # rows with their command too

    def _grow(self, capacity: int) -> None:
        old = self.signals
        self.signals = {"t": np.arange(capacity) * self.period}
        for name, (width, fill) in self._widths.items():
            arr = np.full((capacity, width), fill)
            if name in old:
                arr[: len(old[name])] = old[name]
            self.signals[name] = arr

    def _room(self, i: int) -> None:
        if i >= len(self.signals["t"]):
            self._grow(2 * (i + 1))

    def state(self, i: int, x: np.ndarray, meas: Measurement) -> None:
        """Row ``i``: the state ``x``, its measurement and ``Psi``.

        With rigid joints the row's ``tau_s`` are the joint torques (n,) of the state
        and the row's command (as :func:`~flexjoint.loop.simulation.simulate` logs them), set
        by :meth:`command`.
        """
        self._room(i)
        p, s = self._plant, self.signals
        n = p.n
        full = p.layout.full_state(x) if p.layout.mixed else x
        s["q"][i], s["dq"][i] = full[:n], full[n : 2 * n]
        s["qm"][i], s["dqm"][i] = full[2 * n : 3 * n], full[3 * n :]
        s["lam"][i] = meas.lam
        if p.layout.mixed:  # as simulate: the joint torques of the command of this tick
            self._x = x
        else:
            s["tau_s"][i] = meas.tau_s
        s["psi"][i] = p.psi(full[:n])
        self.rows = i + 1

    def command(self, i: int, u: np.ndarray) -> None:
        """Row ``i``'s command ``u`` (n,) [N m] (the torque applied over the next period)."""
        self._room(i)
        self.signals["u"][i] = u
        if self._plant.layout.mixed:
            self.signals["tau_s"][i] = self._plant.joint_torque(self._x, u)
        self.signals["u_applied"][i] = self._plant.applied_torque(u)
        self.commands = i + 1

    def runlog(self, metadata: dict[str, Any]) -> RunLog:
        """The rows that have a state and a command, as a run log with ``metadata``."""
        rows = min(self.rows, self.commands)
        return RunLog({k: v[:rows] for k, v in self.signals.items()}, {}, metadata)


__all__ = ["TickLog"]

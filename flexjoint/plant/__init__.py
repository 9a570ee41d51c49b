"""The plant layer: the truth, eqs. (1)-(3) and (8), integrated between control ticks.

* :mod:`.plant` -- :class:`Plant` (KKT link dynamics, rotors, springs; measurements limited to A1);
* :mod:`.integrators` -- RK4, rk8, dopri5 / DOP853 between ticks;
* :mod:`.state_layout` -- the state vector ``x = (q_l, q_l', q_m, q_m')`` by name;
* :mod:`.measurement` -- :class:`Measurement` and :class:`RotorMeasurement`.
"""

from flexjoint.plant.measurement import Measurement, RotorMeasurement
from flexjoint.plant.plant import Plant

__all__ = ["Measurement", "Plant", "RotorMeasurement"]

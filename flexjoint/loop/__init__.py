"""The loop layer: the closed loop of plant and controller, and what it records.

* :mod:`.simulation` -- :func:`simulate` (ticks, zero-order hold, divergence);
* :mod:`.checks` -- the loop's argument checks; :mod:`.progress` -- progress lines;
* :mod:`.native_loop` -- the whole run in the compiled core;
* :mod:`.runlog` -- :class:`RunLog` (arrays at the control rate + metadata, ``.npz``).
"""

from flexjoint.loop.errors import RunLogError
from flexjoint.loop.runlog import RunLog
from flexjoint.loop.simulation import simulate

__all__ = [
    "RunLog",
    "RunLogError",
    "simulate",
]

"""Benchmarks of ``flexjoint bench``, outside the core: nothing in the core imports this.

In one run: **step**, ``controller.step`` replayed (after ``reset()``) on measurements
recorded from a short closed loop, for the two-stage known, adaptive + robust and rigid
controllers on IRIS (circle), UR5 and Panda (plane); **floor**, interleaved on the same
measurements, the Pinocchio calls a step cannot avoid, and the ratio step / floor;
**sim**, wall time of the IRIS scenarios (ratio = simulated / wall); **scaling**, step
and floor on generated chains of 2 to 30 joints. Medians, IQRs and 90th percentiles
[us]; the machine is shared: compare ratios from one run only.

By role:

* :mod:`.cases` -- the robots and controllers to time (built with
  :mod:`flexjoint.controllers.recipe`);
* :mod:`.timing` -- summary statistics, timed loops, recorded measurements, the floor;
* :mod:`.report` -- Markdown tables and the scaling figure;
* :mod:`.command` -- the ``bench`` sub-command's options and :func:`~.command.run`.

``flexjoint.cli`` imports :mod:`.command` only when it builds its parser.
"""

from __future__ import annotations

__all__: list[str] = []

"""Tuning of the controllers: the sampled torque loop, its stability margin, gain design.

* :mod:`.loops`, :mod:`.loop_batch` -- one joint's sampled torque loop as a tick matrix
  (the plain reference and its batched, fast twin);
* :mod:`.sampled`, :mod:`.sampled_split` -- the sampled loop's margin (:func:`sampled_margin`);
* :mod:`.design`, :mod:`.search`, :mod:`.period`, :mod:`.explain`, :mod:`.cache` -- gain
  design (:func:`design_gains`, docs/gain_design.md), its explanations and its cache.

The package imports nothing itself: :mod:`flexjoint.controllers.gains` needs
:mod:`.loops` while :mod:`.design` needs the stages, so the names are imported from
their modules (or from :mod:`flexjoint.controllers`).
"""

__all__: list[str] = []

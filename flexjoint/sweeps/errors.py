"""The errors of parameter sweeps.

Each derives from :class:`~flexjoint.exceptions.FlexJointError`; the common ones
(caught around loading and :func:`~flexjoint.loop.simulation.simulate`) are in
:mod:`flexjoint.exceptions` and at the top level.
"""

from __future__ import annotations

from flexjoint.exceptions import FlexJointError


class SweepError(FlexJointError):
    """A parameter sweep (``flexjoint sweep``) cannot run: its spec, database or cluster."""


class SweepSpecError(SweepError):
    """A sweep spec is invalid: an unknown axis or option, bad bounds, an empty grid."""


class SweepStoreError(SweepError):
    """A sweep database cannot be used: unwritable, foreign, or of another spec."""


class SchedulerError(SweepError):
    """The Dask scheduler of a sweep cannot be reached (nothing was written)."""


__all__ = ["SchedulerError", "SweepError", "SweepSpecError", "SweepStoreError"]

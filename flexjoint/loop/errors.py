"""The errors of run logs.

Each derives from :class:`~flexjoint.exceptions.FlexJointError`; the common ones
(caught around loading and :func:`~flexjoint.loop.simulation.simulate`) are in
:mod:`flexjoint.exceptions` and at the top level.
"""

from __future__ import annotations

from flexjoint.exceptions import FlexJointError


class RunLogError(FlexJointError):
    """A run log file is damaged, of another format version, or inconsistent."""


__all__ = ["RunLogError"]

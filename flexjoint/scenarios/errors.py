"""The errors of the named scenarios.

Each derives from :class:`~flexjoint.exceptions.FlexJointError`; the common ones
(caught around loading and :func:`~flexjoint.loop.simulation.simulate`) are in
:mod:`flexjoint.exceptions` and at the top level.
"""

from __future__ import annotations

from flexjoint.exceptions import FlexJointError


class ScenarioError(FlexJointError):
    """A named scenario does not exist or cannot be built."""


__all__ = ["ScenarioError"]

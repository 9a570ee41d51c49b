"""The errors of the browser viewer.

Each derives from :class:`~flexjoint.exceptions.FlexJointError`; the common ones
(caught around loading and :func:`~flexjoint.loop.simulation.simulate`) are in
:mod:`flexjoint.exceptions` and at the top level.
"""

from __future__ import annotations

from flexjoint.exceptions import FlexJointError


class ViewerError(FlexJointError):
    """The browser viewer cannot start or show what was asked."""


__all__ = ["ViewerError"]

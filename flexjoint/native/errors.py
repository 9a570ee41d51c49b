"""The errors of the compiled kernels' seam.

Each derives from :class:`~flexjoint.exceptions.FlexJointError`; the common ones
(caught around loading and :func:`~flexjoint.loop.simulation.simulate`) are in
:mod:`flexjoint.exceptions` and at the top level.
"""

from __future__ import annotations

from flexjoint.exceptions import FlexJointError


class NativeUnavailableError(FlexJointError):
    """``backend="native"`` was asked for, but the compiled kernels cannot run this case."""


__all__ = ["NativeUnavailableError"]

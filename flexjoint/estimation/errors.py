"""The errors of the estimators.

Each derives from :class:`~flexjoint.exceptions.FlexJointError`; the common ones
(caught around loading and :func:`~flexjoint.loop.simulation.simulate`) are in
:mod:`flexjoint.exceptions` and at the top level.
"""

from __future__ import annotations

from flexjoint.exceptions import ControllerError


class EstimatorError(ControllerError):
    """An estimator's settings do not fit its sensors, its delay or the controller's model."""


__all__ = ["EstimatorError"]

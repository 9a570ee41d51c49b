"""The errors of task-space references, beyond the common ones.

Each derives from :class:`~flexjoint.exceptions.FlexJointError`; what a user sees of a
failed inverse kinematics is a :class:`~flexjoint.system.errors.UnreachableConstraintError`
or a :class:`~flexjoint.controllers.errors.TrajectoryError` naming the time and the point.
"""

from __future__ import annotations

import numpy as np

from flexjoint.exceptions import ConstraintError


class IKFailure(ConstraintError):
    """A sample the IK could not solve: its index, why, and the last iterate.

    Internal: :func:`~flexjoint.taskspace.reference.task_space_reference` turns it into
    the error a user sees.

    Attributes
    ----------
    index
        The sample's index along the path.
    reason
        ``"unreachable"`` or ``"singular"``.
    error
        The last iterate's task error (position [m], with the orientation's [rad] if held).
    sigma_min
        The smallest singular value of the task Jacobian there.
    q
        The last iterate, shape (nq,) [rad].
    """

    def __init__(
        self, index: int, reason: str, error: float, sigma_min: float, q: np.ndarray
    ) -> None:
        super().__init__(
            f"IK sample {index}: {reason} (error {error:.3g}, sigma_min {sigma_min:.3g})"
        )
        self.index = index
        self.reason = reason
        self.error = error
        self.sigma_min = sigma_min
        self.q = q


__all__ = ["IKFailure"]

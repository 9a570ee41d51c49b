"""The errors of the ROS 2 nodes.

Each derives from :class:`~flexjoint.exceptions.FlexJointError`; the common ones
(caught around loading and :func:`~flexjoint.loop.simulation.simulate`) are in
:mod:`flexjoint.exceptions` and at the top level.
"""

from __future__ import annotations

from flexjoint.exceptions import FlexJointError


class RosError(FlexJointError):
    """A ROS 2 node (``flexjoint ros-sim``, ``ros-control``) cannot start or run as asked."""


class RosUnavailableError(RosError):
    """The ROS 2 wheels (``rclpy`` and the message packages) are not installed."""


__all__ = ["RosError", "RosUnavailableError"]

"""Where the ROS nodes talk: the domain id, the loopback setting, and whether rclpy is there.

The nodes use only the loopback by default: :func:`configure` sets
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (ROS 2 Iron and later; Kilted's
wheels read it) unless the caller set it; it must be set before
``rclpy.init``, which takes the domain id.
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping
from types import ModuleType

from flexjoint.ros.errors import RosError, RosUnavailableError

#: The pip command that brings the ROS 2 wheels.
INSTALL_HINT = "pip install 'flexjoint[ros]'"
#: Domain ids ROS 2 accepts on Linux (0..101 and 215..232 are the documented safe ranges).
DOMAIN_MAX = 232
#: The discovery setting the nodes default to: this machine only.
DISCOVERY_VARIABLE = "ROS_AUTOMATIC_DISCOVERY_RANGE"


def require_rclpy() -> ModuleType:
    """``rclpy``, or a :class:`RosUnavailableError` saying how to install it.

    The message packages (``std_msgs``, ``sensor_msgs``, ``geometry_msgs``,
    ``rosgraph_msgs``) are checked too.
    """
    try:
        import geometry_msgs.msg  # noqa: F401
        import rclpy
        import rosgraph_msgs.msg  # noqa: F401
        import sensor_msgs.msg  # noqa: F401
        import std_msgs.msg  # noqa: F401
    except ImportError as exc:
        raise RosUnavailableError(
            f"the ROS 2 nodes need rclpy and the message packages, which are not installed "
            f"({exc}); install them with `{INSTALL_HINT}` (ROS 2 Kilted wheels from PyPI)"
        ) from None
    return rclpy


def check_domain(domain_id: object) -> int:
    """The domain id as an int in ``0..232``, or a :class:`RosError` naming it."""
    if isinstance(domain_id, bool) or not isinstance(domain_id, int):
        raise RosError(f"--domain-id must be an integer 0..{DOMAIN_MAX}, got {domain_id!r}")
    if not 0 <= domain_id <= DOMAIN_MAX:
        raise RosError(
            f"--domain-id must be in 0..{DOMAIN_MAX} (ROS 2's range on Linux), got {domain_id}"
        )
    return domain_id


def configure(
    domain_id: int | None,
    *,
    localhost: bool = True,
    environ: MutableMapping[str, str] | None = None,
) -> dict[str, str]:
    """Limit discovery to this machine in ``environ`` (default ``os.environ``); the settings.

    The domain is given to ``rclpy.init(domain_id=...)``, not written to the
    environment.

    Parameters
    ----------
    domain_id
        The ROS domain; None: ``ROS_DOMAIN_ID`` of the environment (ROS's default 0).
    localhost
        Set ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` unless it is already set
        (a user's choice wins).

    Returns
    -------
    dict
        The two settings in force, e.g. ``{"ROS_DOMAIN_ID": "7",
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}``.
    """
    env = os.environ if environ is None else environ
    if localhost:
        env.setdefault(DISCOVERY_VARIABLE, "LOCALHOST")
    domain = env.get("ROS_DOMAIN_ID", "0") if domain_id is None else str(check_domain(domain_id))
    return {"ROS_DOMAIN_ID": domain, DISCOVERY_VARIABLE: env.get(DISCOVERY_VARIABLE, "SUBNET")}


__all__ = [
    "DISCOVERY_VARIABLE",
    "DOMAIN_MAX",
    "INSTALL_HINT",
    "check_domain",
    "configure",
    "require_rclpy",
]

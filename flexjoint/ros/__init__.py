"""flexjoint on ROS 2: ``flexjoint ros-sim`` and ``flexjoint ros-control`` (docs/ros.md).

Optional: the nodes need the ROS 2 wheels (``pip install 'flexjoint[ros]'``).
Importing this package does not import rclpy; :mod:`.environment` and
:mod:`.description` work without it, the node modules need it.

* :mod:`.environment` -- domain id, loopback discovery, whether rclpy is there;
* :mod:`.description` -- :class:`~.description.RunDescription`, the run options
  as a JSON file or ROS parameters;
* :mod:`.messages` -- topics, QoS, and the messages of one tick;
* :mod:`.tick_log` -- the simulator's ticks as a run log;
* :mod:`.sim_node` -- the simulator node (lockstep, real time);
* :mod:`.control_node` -- the controller node;
* :mod:`.command` -- the two commands.
"""

from __future__ import annotations

from flexjoint.ros.errors import RosError, RosUnavailableError

__all__ = [
    "RosError",
    "RosUnavailableError",
]

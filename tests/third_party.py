"""Paths of the third-party-shaped test URDFs (tests/data/third_party/README.md).

``IIWA``: a KUKA LBR iiwa as bullet3 ships it (meshes by relative path, no sidecar).
``XARM6``: a UFactory xArm6 as xarm_ros ships it, inside a folder named like its ROS
package (``package://xarm_description/...`` meshes, ``<transmission>`` elements, one
with an unexpanded xacro reduction, ``<gazebo>`` tags, two links whose published
inertias violate the triangle inequality, no sidecar).
"""

from __future__ import annotations

from pathlib import Path

THIRD_PARTY = Path(__file__).parent / "data" / "third_party"
IIWA = THIRD_PARTY / "iiwa_like" / "model.urdf"
XARM6_PACKAGE = THIRD_PARTY / "xarm6_like" / "xarm_description"
XARM6 = XARM6_PACKAGE / "urdf" / "xarm6.urdf"
#: The links of XARM6 whose published inertia violates the triangle inequality.
XARM6_BAD_LINKS = ("link2", "link3")

"""A closed loop on a task-space reference, on both backends: UR5 draws a line on a table.

The plant is UR5 on the table (its own robot), the controller the paper's two-stage
controller on a separate copy (known model) with a reference from
:func:`flexjoint.task_space_reference` (a 2 cm line in 0.4 s, a force ramp 5 -> 10 N).
Measured (both backends, agreeing to 1e-7 relative) with ``ARM_GAINS = "auto"`` (designed
for UR5): after 0.5 s the tool is within 1.5e-8 m of the path and lambda within 2e-5 N
of 10 N (with the former fixed arm gains: 1.5e-5 m and 0.086 N).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from conftest import SLOW_ON_PYTHON

import flexjoint as fj
from flexjoint.benchmarking.cases import ARMS
from flexjoint.scenarios.constants import ARM_GAINS
from flexjoint.scenarios.table import table_under


@SLOW_ON_PYTHON
def test_ur5_line_closed_loop(backend: str) -> None:
    frame, q = ARMS["ur5"]
    q0 = np.array(q)

    def system() -> fj.ConstrainedRobot:
        robot = fj.load_example_robot("ur5")
        plane, _ = table_under(robot, frame, q0)
        return fj.ConstrainedRobot(robot, plane, q_ref=q0)

    truth, model = system(), system()
    p = np.array(truth.constraints[0].point)
    path = fj.LinePath(p, p + [0.02, 0.01, 0.0], duration=0.4)
    force = fj.ForceProfile.ramp(5.0, 10.0, 0.3)
    ref = fj.task_space_reference(model, path, force, q_start=q0)
    plant = fj.Plant(truth, backend=backend)
    controller = fj.two_stage(model, ref, ARM_GAINS, backend=backend)
    assert controller.native == (backend == "native")
    log = fj.simulate(plant, controller, plant.state(truth.project(q0)), 0.7, progress=False)
    assert log.status == "completed", log.status
    data = truth.robot.model.createData()
    fid = truth.robot.frame_id(frame)
    late = log.t >= 0.5
    tool = []
    for qk in log.q[late]:
        pin.framesForwardKinematics(truth.robot.model, data, qk)
        tool.append(np.array(data.oMf[fid].translation))
    path_error = np.max(np.linalg.norm(np.array(tool) - path.positions(log.t[late]), axis=1))
    force_error = np.max(np.abs(log.lam[late] - 10.0))
    assert path_error < 1e-6, path_error
    assert force_error < 1e-2, force_error
    np.testing.assert_allclose(log.lam_des[late], 10.0)

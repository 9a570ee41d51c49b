"""Named, documented scenarios: the paper's Section 4 on IRIS, and Panda on a table.

Each scenario builds a fresh plant (the truth), a controller with its *own*
model (a separate robot object; wrong as docs/scenario.md, parameter
uncertainty, says where the scenario says so) through
:mod:`~flexjoint.controllers.recipe`, and the initial state.
``flexjoint scenarios`` lists them.

* :mod:`.constants` -- every number of the scenarios and benchmark cases;
* :mod:`.base` -- :class:`Scenario`, :class:`Built`;
* :mod:`.iris` -- IRIS on its circle; :mod:`.panda` -- Panda on its table;
  :mod:`.ur5` -- UR5 with a rigid wrist on its table;
* :mod:`.table` -- a plane under a frame.
"""

from __future__ import annotations

from typing import Any

from flexjoint.scenarios.base import Built, Scenario
from flexjoint.scenarios.constants import (
    ARM_GAINS,
    IRIS_ADAPTATION_GAIN,
    IRIS_GAINS,
    IRIS_L1,
    IRIS_L2,
    IRIS_Q0,
    IRIS_Q2_STAR,
    IRIS_RADIUS,
    IRIS_WRONG,
    PANDA_ADAPTATION_GAIN,
    PANDA_CIRCLE_RADIUS,
    PANDA_DRIVES,
    PANDA_FORCE,
    PANDA_Q_START,
)
from flexjoint.scenarios.errors import ScenarioError
from flexjoint.scenarios.iris import build_iris, iris_reference, iris_system, iris_trajectory
from flexjoint.scenarios.panda import build_panda, panda_circle_reference, panda_robot, panda_table
from flexjoint.scenarios.sensing import iris_sensors, panda_sensors
from flexjoint.scenarios.table import frame_position, table_under
from flexjoint.scenarios.ur5 import build_ur5_rigid_wrist

#: The builder keywords each kind of scenario uses (:attr:`Scenario.options`).
_TWO_STAGE = ("derivatives", "order", "backend", "model_error", "gains")
_ADAPTIVE = (*_TWO_STAGE, "adaptation_gain", "base")
_RIGID = ("order", "backend", "model_error", "gains")
_PANDA = ("derivatives", "backend", "model_error", "gains")
#: The gains a rigid-model baseline uses (its motion stage only).
_MOTION_GAINS = ("K_lD", "Lambda_l", "k_I")

SCENARIOS: dict[str, Scenario] = {
    s.name: s
    for s in [
        Scenario(
            "iris-known",
            "IRIS, all parameters known: two-stage (17) + (20)",
            5.0,
            "Fig. 3",
            lambda **o: build_iris("known", **o),
            options=_TWO_STAGE,
        ),
        Scenario(
            "iris-nonadaptive",
            "IRIS, wrong model (docs/scenario.md), no adaptation, no robust term",
            10.0,
            "Fig. 6",
            lambda **o: build_iris("nonadaptive", **o),
            options=_TWO_STAGE,
        ),
        Scenario(
            "iris-adaptive-robust",
            "IRIS, wrong model: adaptive (25),(31) + robust (28),(40)",
            10.0,
            "Figs. 4-5",
            lambda **o: build_iris("adaptive-robust", **o),
            options=_ADAPTIVE,
        ),
        Scenario(
            "iris-adaptive-robust-single",
            "IRIS, wrong model: adaptive (25),(31) + robust (28) with the single bound (30)",
            10.0,
            "Figs. 4-5 (law 30)",
            lambda **o: build_iris("adaptive-robust-single", **o),
            options=_ADAPTIVE,
        ),
        Scenario(
            "iris-adaptive-robust-v1",
            "IRIS, wrong model: adaptive + robust (40), the first version's bounds (rho 0.5 on "
            "the constant of P_t too; it chatters)",
            10.0,
            "Figs. 4-5 (first version)",
            lambda **o: build_iris("adaptive-robust-v1", **o),
            options=_ADAPTIVE,
        ),
        Scenario(
            "iris-adaptive-robust-single-v1",
            "IRIS, wrong model: adaptive + robust (30), the first version's single bound "
            "(0.5 ||P_t_hat||, the constant included)",
            10.0,
            "Figs. 4-5 (law 30, first version)",
            lambda **o: build_iris("adaptive-robust-single-v1", **o),
            options=_ADAPTIVE,
        ),
        Scenario(
            "iris-rigid-link",
            "IRIS, rigid-model controller fed link angles",
            5.0,
            "Fig. 7",
            lambda **o: build_iris("rigid-link", **o),
            options=_RIGID,
            gain_names=_MOTION_GAINS,
        ),
        Scenario(
            "iris-rigid-rotor",
            "IRIS, rigid-model controller fed rotor angles",
            5.0,
            "Fig. 8",
            lambda **o: build_iris("rigid-rotor", **o),
            options=_RIGID,
            gain_names=_MOTION_GAINS,
        ),
        Scenario(
            "iris-known-sensors",
            "IRIS, all parameters known, two-stage, with realistic sensors (docs/sensors.md)",
            5.0,
            "",
            lambda **o: build_iris("known", **o),
            iris_sensors,
            "kalman",
            options=_TWO_STAGE,
        ),
        Scenario(
            "iris-adaptive-robust-sensors",
            "IRIS, wrong model: adaptive + robust (40), with realistic sensors (docs/sensors.md)",
            10.0,
            "",
            lambda **o: build_iris("adaptive-robust", **o),
            iris_sensors,
            "kalman",
            (("acceleration_bias", 0.05),),  # its model is wrong: estimate the error in q''
            options=_ADAPTIVE,
        ),
        Scenario(
            "panda-table",
            "Panda pressing 10 N on a table while tracing a 5 cm circle, known",
            5.0,
            "",
            lambda **o: build_panda(False, **o),
            options=_PANDA,
        ),
        Scenario(
            "panda-table-adaptive",
            "Panda on the table with a wrong model: adaptive + robust",
            5.0,
            "",
            lambda **o: build_panda(True, **o),
            options=_PANDA,
        ),
        Scenario(
            "panda-table-sensors",
            "Panda on the table, known, with realistic sensors (docs/sensors.md)",
            5.0,
            "",
            lambda **o: build_panda(False, **o),
            panda_sensors,
            "kalman",
            options=_PANDA,
        ),
        Scenario(
            "ur5-rigid-wrist",
            "UR5, flexible shoulder and elbow, rigid wrist, 10 N on a table, 5 cm circle",
            5.0,
            "",
            lambda **o: build_ur5_rigid_wrist(**o),
            options=("derivatives", "backend"),
        ),
    ]
}
#: The paper's Section 4 (exact A1 signals): what ``flexjoint reproduce`` runs.
IRIS_SCENARIOS: tuple[str, ...] = tuple(
    n for n, s in SCENARIOS.items() if n.startswith("iris-") and s.sensors is None
)
#: The scenarios with realistic sensors (docs/sensors.md).
SENSOR_SCENARIOS: tuple[str, ...] = tuple(n for n, s in SCENARIOS.items() if s.sensors)


def get_scenario(name: str) -> Scenario:
    """The scenario called ``name``, or a :class:`ScenarioError` listing the known ones."""
    try:
        return SCENARIOS[name]
    except KeyError:
        raise ScenarioError(
            f"unknown scenario {name!r}; known scenarios are {sorted(SCENARIOS)} "
            "(see `flexjoint scenarios`)"
        ) from None


def build(name: str, duration: float | None = None, **options: Any) -> Built:
    """Build the named scenario (see :data:`SCENARIOS`)."""
    return get_scenario(name).build(duration, **options)


__all__ = [
    "ARM_GAINS",
    "IRIS_ADAPTATION_GAIN",
    "IRIS_GAINS",
    "IRIS_L1",
    "IRIS_L2",
    "IRIS_Q0",
    "IRIS_Q2_STAR",
    "IRIS_RADIUS",
    "IRIS_SCENARIOS",
    "IRIS_WRONG",
    "PANDA_ADAPTATION_GAIN",
    "PANDA_CIRCLE_RADIUS",
    "PANDA_DRIVES",
    "PANDA_FORCE",
    "PANDA_Q_START",
    "SCENARIOS",
    "SENSOR_SCENARIOS",
    "Built",
    "Scenario",
    "ScenarioError",
    "build",
    "build_iris",
    "build_panda",
    "build_ur5_rigid_wrist",
    "frame_position",
    "get_scenario",
    "iris_reference",
    "iris_sensors",
    "iris_system",
    "iris_trajectory",
    "panda_circle_reference",
    "panda_robot",
    "panda_sensors",
    "panda_table",
    "table_under",
]

"""The paper's Section 4 on IRIS: the arm on its circle, the reference, and the controllers.

The values are in :mod:`~flexjoint.scenarios.constants` (derived in docs/iris.md;
the scenario and its wrong model in docs/scenario.md).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from flexjoint.controllers.base import Controller
from flexjoint.controllers.recipe import Adaptation, Robust, rigid_baseline, two_stage
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.torque import default_rho
from flexjoint.controllers.trajectories import Polynomial
from flexjoint.model.loading import load_iris
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.plant.plant import Plant
from flexjoint.scenarios.constants import (
    IRIS_ADAPTATION_GAIN,
    IRIS_FORCE,
    IRIS_GAINS,
    IRIS_MOVE_TIME,
    IRIS_Q0,
    IRIS_Q1_GOAL,
    IRIS_Q1_START,
    IRIS_RADIUS,
    IRIS_WRONG,
)
from flexjoint.scenarios.errors import ScenarioError
from flexjoint.scenarios.model_error import ModelError
from flexjoint.system.constrained_robot import ConstrainedRobot
from flexjoint.system.regressors import torque_parameters
from flexjoint.system.shapes import Sphere

#: The IRIS scenario kinds (``iris-<kind>``) that :func:`build_iris` builds.
IRIS_KINDS: tuple[str, ...] = (
    "known",
    "nonadaptive",
    "adaptive-robust",
    "adaptive-robust-single",
    "adaptive-robust-v1",
    "adaptive-robust-single-v1",
    "rigid-link",
    "rigid-rotor",
)
#: The kinds whose controller has the wrong model (docs/scenario.md, parameter uncertainty).
WRONG_KINDS: tuple[str, ...] = (
    "nonadaptive",
    "adaptive-robust",
    "adaptive-robust-single",
    "adaptive-robust-v1",
    "adaptive-robust-single-v1",
)
#: What the robust bounds of each version are (the scenarios' metadata).
ROBUST_BOUNDS: dict[str, str] = {
    "amended": "0.5 |P_t_hat_i|, 0 on the constant (per component) or 0.5 ||P_t_hat[:-1]||",
    "v1": "0.5 |P_t_hat| (per component) or 0.5 ||P_t_hat|| (first version)",
}


def iris_system(robot: FlexibleJointRobot | None = None) -> ConstrainedRobot:
    """IRIS on its circle (docs/iris.md): a sphere of radius r about joint 1 on frame ``tool``.

    ``robot`` defaults to a fresh :func:`~flexjoint.model.loading.load_iris`; pass a
    separate one (e.g. ``robot.scaled(**IRIS_WRONG)``) for a controller's model.
    """
    robot = load_iris() if robot is None else robot
    return ConstrainedRobot(robot, Sphere("tool", (0.0, 0.0, 0.0), IRIS_RADIUS), q_ref=IRIS_Q0)


def iris_trajectory(order: int = 5) -> Polynomial:
    """``q1_d``: -90 deg to 10 deg over 2 s, rest to rest (order 5 or 9)."""
    return Polynomial([IRIS_Q1_START], [IRIS_Q1_GOAL], IRIS_MOVE_TIME, order=order)


def iris_reference(system: ConstrainedRobot, order: int = 5) -> ConstrainedReference:
    """:func:`iris_trajectory` on ``system`` (the controller's model), ``lam_d = 10``."""
    return ConstrainedReference(system, iris_trajectory(order), IRIS_FORCE, q_guess=IRIS_Q0)


def build_iris(
    kind: str,
    *,
    derivatives: str = "difference",
    order: int = 5,
    adaptation_gain: float = IRIS_ADAPTATION_GAIN,
    base: bool = False,
    backend: str = "auto",
    model_error: ModelError | None = None,
    gains: Mapping[str, Any] | None = None,
    estimator: Any = None,
) -> tuple[Plant, Controller, np.ndarray, dict[str, Any]]:
    """Plant, controller, x0 and metadata of the scenario ``iris-<kind>`` (see :data:`IRIS_KINDS`).

    The plant and the controller's model are separate robot objects; the
    controller comes from :mod:`~flexjoint.controllers.recipe`. ``model_error``
    (a :class:`~flexjoint.scenarios.model_error.ModelError`) replaces the wrong
    model of every kind (the known kinds too); ``gains`` overrides entries of
    :data:`~flexjoint.scenarios.constants.IRIS_GAINS` (``K_lD``, ``Lambda_l``,
    ``k_I``, ``K_tD``, ``Lambda_t``; scalars broadcast). None: the scenario's own.
    ``estimator`` is the two-stage controller's (``two_stage(..., estimator=...)``).
    """
    truth = iris_system()
    plant = Plant(truth, backend=backend)
    x0 = plant.state(IRIS_Q0)
    wrong_kw: dict[str, Any] | None = IRIS_WRONG if kind in WRONG_KINDS else None
    if model_error is not None:
        wrong_kw = model_error.keywords(truth.robot.n)
    model_robot = load_iris()
    if wrong_kw is not None:
        model_robot = model_robot.scaled(**wrong_kw)
    model = iris_system(model_robot)
    ref = iris_reference(model, order)
    gain_set = dict(IRIS_GAINS, **(gains or {}))
    meta: dict[str, Any] = {
        "gains": gain_set,
        "wrong_model": wrong_kw,
        "derivatives": derivatives,
        "trajectory_order": order,
    }
    controller: Controller
    if kind in ("rigid-link", "rigid-rotor"):
        if estimator not in (None, "none"):
            raise ScenarioError(f"iris-{kind} is the rigid baseline: it has no estimation stage")
        feedback = "link" if kind == "rigid-link" else "rotor"
        controller = rigid_baseline(model, ref, gain_set, feedback=feedback, backend=backend)
    elif kind.startswith("adaptive"):
        law = "single" if "single" in kind else "per-parameter"
        version = "v1" if kind.endswith("-v1") else "amended"
        meta.update(adaptation_gain=adaptation_gain, base_parameters=base)
        meta.update(robust_law=law, robust_bounds=version, rho=ROBUST_BOUNDS[version], epsilon=0.3)
        rho = default_rho(torque_parameters(model.robot), law, version)
        controller = two_stage(
            model,
            ref,
            gain_set,
            adaptive=Adaptation(adaptation_gain, base=base, q_ref=IRIS_Q0),
            robust=Robust(law, rho=rho),
            derivatives=derivatives,
            backend=backend,
            estimator=estimator,
        )
    else:
        controller = two_stage(
            model, ref, gain_set, derivatives=derivatives, backend=backend, estimator=estimator
        )
    meta["true_parameters"] = truth.robot.inertial_parameters()
    return plant, controller, x0, meta


__all__ = [
    "IRIS_KINDS",
    "ROBUST_BOUNDS",
    "WRONG_KINDS",
    "build_iris",
    "iris_reference",
    "iris_system",
    "iris_trajectory",
]

"""flexjoint.model.inertia: every violation in one error, and the nearest physical tensor."""

from __future__ import annotations

import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hostile_fixtures import two_link_urdf
from scipy.optimize import minimize
from third_party import XARM6, XARM6_BAD_LINKS

import flexjoint as fj
from flexjoint.model.inertia import check_inertias, inertia_problem, nearest_physical_inertia

CONE = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 1, 1], [1, -1, 1], [1, 1, -1]], float)


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    return Q * np.sign(np.diag(R))


def _reference_projection(d: np.ndarray) -> np.ndarray:
    """A slow reference: SLSQP on ||x - d||^2 subject to the six cone inequalities."""
    result = minimize(
        lambda x: float(np.sum((x - d) ** 2)),
        np.abs(d),
        jac=lambda x: 2 * (x - d),
        constraints=[{"type": "ineq", "fun": lambda x: CONE @ x, "jac": lambda x: CONE}],
        method="SLSQP",
        options={"ftol": 1e-16, "maxiter": 500},
    )
    return np.asarray(result.x)


@pytest.mark.parametrize("seed", range(12))
def test_nearest_matches_a_slow_reference_and_is_physical(seed):
    rng = np.random.default_rng(seed)
    d = rng.normal(size=3) * np.array([1.0, 0.5, 2.0])  # mostly unphysical moments
    R = _random_rotation(rng)
    tensor = R @ np.diag(d) @ R.T
    repaired = nearest_physical_inertia(tensor)
    assert inertia_problem(repaired) is None
    ref = _reference_projection(np.sort(d))
    np.testing.assert_allclose(np.linalg.eigvalsh(repaired), np.sort(ref), atol=1e-7)
    # no physical tensor nearby is nearer (random ones around the answer)
    best = np.linalg.norm(repaired - tensor)
    for _ in range(200):
        M = rng.normal(size=(3, 3)) * 0.05 * (1 + best)
        other = repaired + 0.5 * (M + M.T)
        if inertia_problem(other) is None:
            assert np.linalg.norm(other - tensor) >= best - 1e-12


def test_a_physical_tensor_is_unchanged():
    tensor = np.diag([0.2, 0.3, 0.4])
    np.testing.assert_array_equal(nearest_physical_inertia(tensor), tensor)


def test_every_violation_of_every_link_in_one_error():
    root = ET.parse(XARM6).getroot()
    with pytest.raises(fj.RobotModelError) as info:
        fj.load_urdf(XARM6)
    msg = str(info.value)
    assert "2 physical problems" in msg
    assert all(f"link {name!r}" in msg for name in XARM6_BAD_LINKS)
    assert "repair_inertia=True" in msg and "--repair-inertia" in msg
    # masses too, with the inertias, in the same error
    root.find("link[@name='link4']/inertial/mass").set("value", "-1")  # type: ignore[union-attr]
    with pytest.raises(fj.RobotModelError, match="3 physical problems.*'link4' has mass '-1'"):
        check_inertias(root.findall("link"), "x")
    with pytest.raises(fj.RobotModelError, match="masses cannot be repaired"):
        check_inertias(root.findall("link"), "x", repair=True)


def test_repair_inertia_says_how_far_each_link_moved():
    with pytest.warns(fj.AssumptionWarning) as record:
        robot = fj.load_urdf(XARM6, repair_inertia=True, default_drives=True)
    said = [str(w.message) for w in record if "inertias repaired" in str(w.message)]
    assert len(said) == 1
    assert "link2 moved 0.000114 kg m^2 (0.32 %)" in said[0] and "link3 moved" in said[0]
    assert robot.source is not None and robot.source.repair_inertia
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        again = fj.model.load_robot(robot.source)  # the rebuild repairs the same way
    np.testing.assert_allclose(again.inertial_parameters(), robot.inertial_parameters())
    # mass and centre of mass are kept: only the rotational inertia moved
    root = ET.parse(XARM6).getroot()
    repairs = check_inertias(root.findall("link"), "x", repair=True)
    assert [r.link for r in repairs] == list(XARM6_BAD_LINKS)
    for r in repairs:
        assert 0 < r.moved < 1e-3 and r.to_dict()["moved"] == r.moved
        assert inertia_problem(r.after) is None


def test_negative_definite_message_keeps_the_diagonal():
    urdf = two_link_urdf().replace('ixx="0.01"', 'ixx="-0.01"', 1)
    with pytest.raises(fj.RobotModelError, match="semi-definite.*ixx=-0.01"):
        fj.load_urdf(urdf, default_drives=True)

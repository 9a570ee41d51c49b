"""Tool paths (line, circle, waypoints; duration or speed) and force profiles."""

from __future__ import annotations

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.scenarios.constants import IRIS_Q0
from flexjoint.scenarios.iris import iris_system, iris_trajectory
from flexjoint.taskspace.paths import plane_basis


def test_line_is_rest_to_rest_with_duration_or_speed() -> None:
    a, b = np.array([0.1, 0.2, 0.3]), np.array([0.4, -0.2, 0.3])
    line = fj.LinePath(a, b, duration=2.0)
    np.testing.assert_array_equal(line.position(0.0), a)
    np.testing.assert_array_equal(line.position(2.0), b)
    np.testing.assert_array_equal(line.position(5.0), b)  # held after the end
    np.testing.assert_allclose(line.position(1.0), (a + b) / 2, atol=1e-15)  # s(1/2) = 1/2
    assert line.length == pytest.approx(0.5)
    # speed: the average along the path, T = length / speed
    assert fj.LinePath(a, b, speed=0.25).duration == pytest.approx(2.0)
    # rest at both ends: the first positions after the start barely move (s ~ x^5)
    assert np.linalg.norm(line.position(1e-3) - a) < 1e-12
    P = line.positions(np.linspace(0, 2, 7))
    assert P.shape == (7, 3)


def test_circle_geometry() -> None:
    c = np.array([0.5, 0.0, 0.2])
    circle = fj.CirclePath(c, 0.05, duration=4.0)
    P = circle.positions(np.linspace(0.0, 4.0, 101))
    np.testing.assert_allclose(np.linalg.norm(P - c, axis=1), 0.05, atol=1e-15)
    np.testing.assert_allclose(P[:, 2], 0.2, atol=1e-15)
    np.testing.assert_allclose(P[0], c + [0.05, 0, 0], atol=1e-15)  # start_angle 0: along x
    np.testing.assert_allclose(circle.position(2.0), c - [0.05, 0, 0], atol=1e-15)  # half a turn
    quarter = np.array([0.25])
    np.testing.assert_allclose(circle.curve(quarter)[0], c + [0, 0.05, 0], atol=1e-15)  # ccw
    assert circle.length == pytest.approx(2 * np.pi * 0.05)
    cw = fj.CirclePath(c, 0.05, start_angle=np.pi, turns=-1.0, duration=4.0)
    np.testing.assert_allclose(cw.curve(quarter)[0], c + [0, 0.05, 0], atol=1e-15)  # -x, +y
    tilted = fj.CirclePath(c, 0.05, normal=(0, 1, 1), turns=0.5, speed=0.1)
    n = np.array([0, 1, 1]) / np.sqrt(2)
    Q = tilted.positions(np.linspace(0, tilted.duration, 50))
    np.testing.assert_allclose((Q - c) @ n, 0.0, atol=1e-15)
    assert tilted.duration == pytest.approx(np.pi * 0.05 / 0.1)
    e1, e2 = plane_basis(np.array([1.0, 0.0, 0.0]))  # normal along x: e1 from world y
    np.testing.assert_allclose(np.cross(e1, e2), [1, 0, 0], atol=1e-15)


def test_waypoints_pass_through_their_points_on_a_plane() -> None:
    pts = np.array([[0.4, 0.0, 0.1], [0.45, 0.03, 0.1], [0.5, 0.0, 0.1], [0.55, -0.04, 0.1],
                    [0.6, 0.0, 0.1], [0.62, 0.05, 0.1], [0.6, 0.1, 0.1]])  # fmt: skip
    path = fj.taskspace.WaypointPath(pts, duration=3.0)
    chords = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    u = np.concatenate([[0.0], np.cumsum(chords)]) / chords.sum()
    np.testing.assert_allclose(path.curve(u), pts, atol=1e-14)
    P = path.positions(np.linspace(0, 3, 301))
    np.testing.assert_allclose(P[:, 2], 0.1, atol=1e-14)  # coplanar points, a curve on the plane
    assert path.length > chords.sum() * 0.999
    two = fj.taskspace.WaypointPath(pts[:2], speed=0.1)  # two points: the segment
    np.testing.assert_allclose(two.position(two.duration / 2), pts[:2].mean(axis=0), atol=1e-15)


def test_bad_paths_are_named() -> None:
    with pytest.raises(
        fj.controllers.TrajectoryError, match="exactly one of duration= .s. or speed="
    ):
        fj.LinePath([0, 0, 0], [1, 0, 0], duration=1.0, speed=1.0)
    with pytest.raises(fj.controllers.TrajectoryError, match="exactly one of duration"):
        fj.LinePath([0, 0, 0], [1, 0, 0])
    with pytest.raises(
        fj.controllers.TrajectoryError, match=r"speed \[m/s\] must be finite and > 0"
    ):
        fj.LinePath([0, 0, 0], [1, 0, 0], speed=-1.0)
    with pytest.raises(fj.controllers.TrajectoryError, match=r"same point \[0.0, 0.0, 0.0\] m"):
        fj.LinePath([0, 0, 0], [0, 0, 0], speed=1.0)
    with pytest.raises(
        fj.controllers.TrajectoryError, match="LinePath end must be 3 finite numbers"
    ):
        fj.LinePath([0, 0, 0], [1, np.nan, 0], duration=1.0)
    with pytest.raises(fj.controllers.TrajectoryError, match="radius must be finite and > 0"):
        fj.CirclePath([0, 0, 0], 0.0, duration=1.0)
    with pytest.raises(fj.controllers.TrajectoryError, match="turns must be finite and non-zero"):
        fj.CirclePath([0, 0, 0], 0.1, turns=0.0, duration=1.0)
    with pytest.raises(fj.controllers.TrajectoryError, match="normal must be non-zero"):
        fj.CirclePath([0, 0, 0], 0.1, normal=(0, 0, 0), duration=1.0)
    with pytest.raises(fj.controllers.TrajectoryError, match="points 1 and 2 coincide"):
        fj.taskspace.WaypointPath([[0, 0, 0], [1, 0, 0], [1, 0, 0]], duration=1.0)
    with pytest.raises(fj.controllers.TrajectoryError, match=r">= 2 finite points \(N, 3\)"):
        fj.taskspace.WaypointPath([[0, 0, 0]], duration=1.0)
    with pytest.raises(fj.controllers.TrajectoryError, match="times must be finite"):
        fj.LinePath([0, 0, 0], [1, 0, 0], duration=1.0).positions([np.nan])


def test_force_profiles() -> None:
    const = fj.ForceProfile.constant(10.0)
    np.testing.assert_array_equal(const(3.0), [10.0])
    assert const.constant_value is not None and const.constant_value.tolist() == [10.0]
    ramp = fj.ForceProfile.ramp(2.0, 10.0, 0.5)
    assert ramp(-1.0).tolist() == [2.0] and ramp(0.0).tolist() == [2.0]
    assert ramp(0.5).tolist() == [10.0] and ramp(9.0).tolist() == [10.0]
    assert ramp(0.25)[0] == pytest.approx(6.0)  # the smoothstep is symmetric: s(1/2) = 1/2
    h = 1e-3  # C^4 at the start: f - f0 ~ t^5
    assert abs(ramp(h)[0] - 2.0) < 8.0 * 126 * (h / 0.5) ** 5 * 1.01
    fn = fj.ForceProfile.function(lambda t: 10.0 + np.sin(t))
    assert fn(0.5)[0] == pytest.approx(10.0 + np.sin(0.5))
    assert fj.ForceProfile.of(3.0) == fj.ForceProfile.constant(3.0)
    assert fj.ForceProfile.of(ramp) is ramp
    assert fj.ForceProfile.of(np.cos).kind == "function"
    with pytest.raises(
        fj.controllers.TrajectoryError, match="ramp duration must be finite and > 0"
    ):
        fj.ForceProfile.ramp(0.0, 1.0, 0.0)
    with pytest.raises(fj.controllers.TrajectoryError, match="constant force must be a number"):
        fj.ForceProfile.constant("ten")
    with pytest.raises(fj.controllers.TrajectoryError, match=r"force profile value at t = 2 s"):
        fj.ForceProfile.function(lambda t: np.nan)(2.0)


def test_constrained_reference_takes_a_profile() -> None:
    """A profile or a plain callable as lam_d; the constant stays a constant."""
    system = iris_system()
    traj = iris_trajectory()
    guess = IRIS_Q0
    ramp = fj.ForceProfile.ramp(0.0, 20.0, 1.0)
    ref = fj.ConstrainedReference(system, traj, ramp, q_guess=guess)
    assert ref.force(0.0).tolist() == [0.0] and ref.force(1.0).tolist() == [20.0]
    ref = fj.ConstrainedReference(system, traj, lambda t: 5.0 * t, q_guess=guess)
    assert ref.force(0.4).tolist() == [2.0]
    ref = fj.ConstrainedReference(system, traj, fj.ForceProfile.constant(7.0), q_guess=guess)
    assert ref._lam_fn is None and ref.force(3.0).tolist() == [7.0]
    with pytest.raises(
        fj.controllers.TrajectoryError, match=r"at t = 0 s must be a number.*got \[1.0, 2.0\]"
    ):
        fj.ConstrainedReference(system, traj, lambda t: [1.0, 2.0], q_guess=guess)
    bad = fj.ConstrainedReference(system, traj, lambda t: 1.0 if t < 1 else np.inf, q_guess=guess)
    with pytest.raises(
        fj.controllers.TrajectoryError, match=r"value at t = 1.5 s must be finite, got inf"
    ):
        bad.force(1.5)

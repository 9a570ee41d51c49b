"""Constraint surfaces: Phi, its gradient and Hessian; the plant's fast drift terms."""

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.system import Constraint


def ellipsoid(with_hessian: bool) -> fj.system.UserConstraint:
    """(x/a)^2 + (y/b)^2 + (z/c)^2 - 1 around a centre, written out by hand."""
    c = np.array([0.4, -0.1, 0.3])
    w = 1.0 / np.array([0.3, 0.4, 0.5]) ** 2

    def fun(X):
        d = X - c
        return [d @ (w * d) - 1.0]

    def grad(X):
        return [2.0 * w * (X - c)]

    def hess(X):
        return [2.0 * np.diag(w)]

    return fj.system.UserConstraint("tool", fun=fun, grad=grad, hess=hess if with_hessian else None)


SHAPES = {
    "sphere": fj.Sphere("tool", center=(0.1, -0.2, 0.3), radius=0.4),
    "plane": fj.Plane("tool", point=(0.1, 0.2, 0.3), normal=(1.0, 2.0, -0.5)),
    "line": fj.Line("tool", point=(0.0, 0.1, 0.2), direction=(0.3, -1.0, 0.2)),
    "user": ellipsoid(True),
    "user-fd": ellipsoid(False),
}


@pytest.fixture(params=sorted(SHAPES))
def shape(request):
    return SHAPES[request.param]


def test_gradient_and_hessian_by_finite_differences(shape):
    rng = np.random.default_rng(3)
    h = 1e-6
    for _ in range(5):
        X = rng.normal(size=3) * 0.5
        G = np.column_stack(
            [(shape.residual(X + h * e) - shape.residual(X - h * e)) / (2 * h) for e in np.eye(3)]
        )
        np.testing.assert_allclose(shape.gradient(X), G, atol=1e-7)
        H = np.stack(
            [(shape.gradient(X + h * e) - shape.gradient(X - h * e)) / (2 * h) for e in np.eye(3)],
            axis=-1,
        )
        np.testing.assert_allclose(shape.hessian(X), H, atol=1e-5)
        assert shape.residual(X).shape == (shape.dim,)
        assert shape.gradient(X).shape == (shape.dim, 3)
        assert shape.hessian(X).shape == (shape.dim, 3, 3)


def test_fast_terms_equal_the_generic_formula(shape):
    # the shapes' hand-written hot path against the base class's generic one
    rng = np.random.default_rng(5)
    for _ in range(5):
        X, Xd, acc = rng.normal(size=(3, 3))
        Jp = rng.normal(size=(3, 4))
        J, gamma = shape.stabilized_terms(X, Jp, Xd, acc, 37.0)
        Jg, gamma_g = Constraint.stabilized_terms(shape, X, Jp, Xd, acc, 37.0)
        g = shape.gradient(X)
        by_hand = (
            np.einsum("kij,i,j->k", shape.hessian(X), Xd, Xd)
            + g @ acc
            + 2 * 37.0 * g @ Xd
            + 37.0**2 * shape.residual(X)
        )
        assert J.shape == (shape.dim, 4) and gamma.shape == (shape.dim,)
        np.testing.assert_allclose(J, g @ Jp, atol=1e-12)
        np.testing.assert_allclose(J, Jg, atol=1e-12)
        np.testing.assert_allclose(gamma, by_hand, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(gamma, gamma_g, rtol=1e-12, atol=1e-9)


def test_sphere_values():
    s = fj.Sphere("tool", center=(1.0, 0.0, 0.0), radius=2.0)
    assert s.residual(np.array([1.0, 2.0, 0.0]))[0] == pytest.approx(0.0)
    assert s.residual(np.array([1.0, 0.0, 0.0]))[0] == pytest.approx(-4.0)
    assert s.describe() == {
        "type": "sphere",
        "frame": "tool",
        "dim": 1,
        "center": [1.0, 0.0, 0.0],
        "radius": 2.0,
    }


def test_plane_normal_is_normalised():
    p = fj.Plane("tool", point=(0, 0, 1), normal=(0, 0, 5))
    np.testing.assert_allclose(p.normal, [0, 0, 1])
    assert p.residual(np.array([3.0, 4.0, 3.0]))[0] == pytest.approx(2.0)  # signed distance [m]


def test_line_rows_are_orthonormal_and_orthogonal_to_direction():
    line = SHAPES["line"]
    G = line.gradient(np.zeros(3))
    np.testing.assert_allclose(G @ G.T, np.eye(2), atol=1e-14)
    np.testing.assert_allclose(G @ line.direction, 0.0, atol=1e-14)
    on = line.point + 2.5 * line.direction
    np.testing.assert_allclose(line.residual(on), 0.0, atol=1e-14)
    assert line.describe()["type"] == "line"


def test_user_constraint_fd_hessian_is_accurate():
    exact, fd = ellipsoid(True), ellipsoid(False)
    X = np.array([0.2, 0.1, -0.3])
    np.testing.assert_allclose(fd.hessian(X), exact.hessian(X), atol=1e-7)


@pytest.mark.parametrize(
    ("make", "pattern"),
    [
        (lambda: fj.Sphere("tool", radius=0.0), "radius must be finite and > 0.*0.0"),
        (lambda: fj.Sphere("tool", radius=-1.0), "radius.*-1.0"),
        (lambda: fj.Sphere("tool", center=(0, 0)), "sphere center must be 3 finite numbers"),
        (lambda: fj.Plane("tool", normal=(0, 0, 0)), "plane normal must be non-zero"),
        (lambda: fj.Plane("tool", point=(0, np.nan, 0)), "plane point must be 3 finite"),
        (lambda: fj.Line("tool", direction=(0, 0, 0)), "line direction must be non-zero"),
        (
            lambda: fj.system.UserConstraint("tool", dimension=0),
            "dimension must be an int >= 1, got 0",
        ),
        (lambda: fj.system.UserConstraint("tool", fun=3), "needs callables"),  # type: ignore[arg-type]
    ],
)
def test_bad_constraints(make, pattern):
    with pytest.raises(fj.ConstraintError, match=pattern):
        make()


def test_user_constraint_checks_what_the_user_returns():
    bad_shape = fj.system.UserConstraint(
        "tool", fun=lambda X: [1.0, 2.0], grad=lambda X: np.zeros((1, 3))
    )
    with pytest.raises(fj.ConstraintError, match="fun\\(X\\) must have shape \\(1,\\), got 2"):
        bad_shape.residual(np.zeros(3))
    nan_grad = fj.system.UserConstraint(
        "tool", fun=lambda X: [0.0], grad=lambda X: np.full((1, 3), np.nan)
    )
    with pytest.raises(fj.ConstraintError, match="grad\\(X\\) returned non-finite"):
        nan_grad.gradient(np.zeros(3))

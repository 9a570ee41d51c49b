"""ModelError: the wrong model by size, sign pattern and group scales; the builders' keywords."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SLOW_ON_PYTHON

from flexjoint.scenarios import build
from flexjoint.scenarios.errors import ScenarioError
from flexjoint.scenarios.model_error import ModelError

# docs/scenario.md, parameter uncertainty: link 1 x1.3, link 2 x0.7, J_m x1.3, b_m x0.7, K_s x1.3
DOC_WRONG = {"link_factors": [1.3, 0.7], "inertia": 1.3, "damping": 0.7, "stiffness": 1.3}


def test_size_03_pattern_0_is_the_documented_wrong_model() -> None:
    kw = ModelError(size=0.3).keywords(2)
    assert kw["link_factors"].tolist() == DOC_WRONG["link_factors"]
    assert {k: kw[k] for k in ("inertia", "damping", "stiffness")} == {
        "inertia": 1.3,
        "damping": 0.7,
        "stiffness": 1.3,
    }
    # seven links: alternately x1.3 and x0.7 from joint 1 (the arms' wrong model)
    assert ModelError(size=0.3).keywords(7)["link_factors"].tolist() == [1.3, 0.7] * 3 + [1.3]


def test_scales_multiply_and_patterns_are_seeded() -> None:
    kw = ModelError(size=0.2, links=2.0, inertia=0.5, damping=3.0).keywords(2)
    assert np.allclose(kw["link_factors"], [2.4, 1.6])
    assert kw["inertia"] == pytest.approx(0.6) and kw["damping"] == pytest.approx(2.4)
    assert kw["stiffness"] == pytest.approx(1.2)
    a, b = ModelError(0.1, pattern=5).signs(4), ModelError(0.1, pattern=5).signs(4)
    assert a[0].tolist() == b[0].tolist() and a[1] == b[1]
    signs = {tuple(ModelError(0.1, pattern=p).signs(4)[0]) for p in range(1, 30)}
    assert len(signs) > 5  # patterns differ
    assert all(set(s) <= {-1.0, 1.0} for s in signs)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"size": 1.0}, r"size must be in \[0, 1\).*1.0"),
        ({"size": -0.1}, "size must be in"),
        ({"size": "big"}, "size must be a number.*'big'"),
        ({"pattern": -1}, "pattern must be >= 0"),
        ({"pattern": 1.5}, "pattern must be an integer"),
        ({"links": 0.0}, "links must be a number > 0, got 0.0"),
        ({"stiffness": float("nan")}, "stiffness must be a number > 0"),
    ],
)
def test_bad_model_error(kwargs, match) -> None:
    with pytest.raises(ScenarioError, match=match):
        ModelError(**kwargs)


def _u(name: str, backend: str, **options) -> np.ndarray:
    log = build(name, 0.2, backend=backend, **options).simulate(progress=False)
    return log.u


@SLOW_ON_PYTHON
def test_builders_unchanged_without_the_new_keywords(backend: str) -> None:
    """model_error=ModelError(0.3) is the scenarios' wrong model; ModelError() the truth."""
    nonadaptive = _u("iris-nonadaptive", backend)
    assert np.array_equal(nonadaptive, _u("iris-nonadaptive", backend, model_error=ModelError(0.3)))
    assert np.array_equal(nonadaptive, _u("iris-known", backend, model_error=ModelError(0.3)))
    known = _u("iris-known", backend)
    assert np.array_equal(known, _u("iris-known", backend, model_error=ModelError()))
    assert np.array_equal(known, _u("iris-known", backend, gains={}))
    assert not np.array_equal(known, _u("iris-known", backend, gains={"K_lD": 3.0}))
    ar = _u("iris-adaptive-robust", backend)
    assert np.array_equal(ar, _u("iris-adaptive-robust", backend, model_error=ModelError(0.3)))


def test_panda_model_error_is_the_arms_wrong_model() -> None:
    a = build("panda-table-adaptive", 0.02).simulate(progress=False)
    b = build("panda-table-adaptive", 0.02, model_error=ModelError(0.3)).simulate(progress=False)
    assert np.array_equal(a.u, b.u)

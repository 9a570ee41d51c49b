"""Sweep axes: grids, seeded distributions (against the stdlib by hand), bad bounds."""

from __future__ import annotations

import math
import random
import statistics

import pytest

from flexjoint.sweeps.axes import Distribution, Grid, expand, parse_axis
from flexjoint.sweeps.errors import SweepSpecError


def test_grids() -> None:
    assert parse_axis("model.size", {"values": [0, 0.5, 1]}).values == (0, 0.5, 1)
    assert parse_axis("gains.K_lD", {"linspace": [1, 2, 3]}).values == (1.0, 1.5, 2.0)
    g = parse_axis("gains.K_lD", {"logspace": [1, 100, 3]}).values
    assert g == pytest.approx((1.0, 10.0, 100.0), rel=1e-12)
    assert parse_axis("option.derivatives", {"values": ["difference", "model"]}).values == (
        "difference",
        "model",
    )


@pytest.mark.parametrize(
    ("table", "match"),
    [
        ({"values": []}, "'model.size': the grid is empty"),
        ({"linspace": [0, 1, 0]}, "num must be an integer >= 1, got 0"),
        ({"linspace": [0, 1]}, r"linspace must be \[start, stop, num\]"),
        ({"logspace": [0, 1, 3]}, "logspace needs start and stop > 0"),
        ({"values": [[1]]}, "a value must be a number, string or boolean"),
        ({"values": [1], "distribution": "uniform"}, "exactly one of"),
        ({}, "exactly one of"),
        ({"distribution": "uniform", "low": 1.0, "high": 1.0}, "low < high, got low = 1.0"),
        ({"distribution": "uniform", "low": 2.0, "high": 1.0}, "low < high"),
        ({"distribution": "log-uniform", "low": 0.0, "high": 1.0}, "log-uniform needs low > 0"),
        ({"distribution": "normal", "mean": 1.0, "std": 0.0}, "normal std must be > 0, got 0.0"),
        ({"distribution": "normal", "mean": 1.0}, r"needs \['std'\]"),
        ({"distribution": "gamma", "low": 1, "high": 2}, "unknown distribution 'gamma'"),
        (
            {"distribution": "uniform", "low": 0, "high": 1, "mean": 3},
            r"unknown key\(s\) \['mean'\]",
        ),
        ({"distribution": "uniform", "low": "a", "high": 1}, "low must be a number, got 'a'"),
        ({"distribution": "uniform", "low": 0, "high": math.inf}, "must be finite"),
    ],
)
def test_bad_axes(table, match) -> None:
    with pytest.raises(SweepSpecError, match=match):
        parse_axis("model.size", table)


def _uniforms(seed: int, name: str, n: int) -> list[float]:
    rng = random.Random(f"flexjoint-sweep/{seed}/{name}")
    return [rng.random() for _ in range(n)]


def test_draws_are_the_stdlib_stream_through_the_inverse_cdf() -> None:
    u = _uniforms(7, "x", 50)
    assert Distribution("x", "uniform", 2.0, 4.0).draw(7, 50) == pytest.approx(
        [2 + 2 * v for v in u], rel=1e-15
    )
    assert Distribution("x", "log-uniform", 1e-3, 1e-1).draw(7, 50) == pytest.approx(
        [1e-3 * 100**v for v in u], rel=1e-12
    )
    nd = statistics.NormalDist(1.0, 0.5)
    assert Distribution("x", "normal", 1.0, 0.5).draw(7, 50) == pytest.approx(
        [nd.inv_cdf(v) for v in u], rel=1e-15
    )
    # another seed or another axis name: another stream
    assert Distribution("x", "uniform", 0, 1).draw(8, 5) != Distribution("x", "uniform", 0, 1).draw(
        7, 5
    )
    assert Distribution("y", "uniform", 0, 1).draw(7, 5) != Distribution("x", "uniform", 0, 1).draw(
        7, 5
    )


def test_draw_statistics() -> None:
    n = 4000
    v = Distribution("x", "uniform", -1.0, 3.0).draw(1, n)
    assert min(v) >= -1.0 and max(v) < 3.0
    assert statistics.fmean(v) == pytest.approx(1.0, abs=4 * 4 / math.sqrt(12 * n))
    v = Distribution("x", "normal", 2.0, 0.5).draw(1, n)
    assert statistics.fmean(v) == pytest.approx(2.0, abs=4 * 0.5 / math.sqrt(n))
    assert statistics.stdev(v) == pytest.approx(0.5, rel=0.05)
    v = Distribution("x", "log-uniform", 0.01, 100.0).draw(1, n)
    logs = [math.log10(x) for x in v]
    assert min(v) >= 0.01 and max(v) < 100.0
    assert statistics.fmean(logs) == pytest.approx(0.0, abs=4 * 4 / math.sqrt(12 * n))


def test_expand_grid_order_and_common_random_numbers() -> None:
    axes = [Grid("a", (1, 2)), Distribution("r", "uniform", 0.0, 1.0), Grid("b", ("x", "y"))]
    runs = expand(axes, 3, 5)
    assert len(runs) == 2 * 2 * 3
    assert [(p["a"], p["b"]) for p in runs[:6]] == [(1, "x")] * 3 + [(1, "y")] * 3
    draws = Distribution("r", "uniform", 0.0, 1.0).draw(5, 3)
    assert [p["r"] for p in runs] == draws * 4  # sample i: the same draw at every grid point
    assert list(runs[0]) == ["a", "r", "b"]


def test_samples_without_a_random_axis_refused() -> None:
    with pytest.raises(SweepSpecError, match="samples = 3 but no axis is random"):
        expand([Grid("a", (1, 2))], 3, 0)

"""The axes of a sweep: grids of values and seeded random distributions.

A :class:`Grid` lists its values (``values = [...]``, ``linspace = [start, stop,
num]`` or ``logspace = [start, stop, num]``); a :class:`Distribution` draws one
value per sample (``distribution = "uniform" | "log-uniform"`` with ``low``,
``high``; ``"normal"`` with ``mean``, ``std``). The runs of a sweep are every
combination of the grids' values, each with ``samples`` random draws
(:func:`expand`).

The draws come from the standard library's :class:`random.Random` seeded with
the string ``"flexjoint-sweep/<seed>/<axis name>"``, turned into the distribution
by its inverse CDF (:class:`statistics.NormalDist` for the normal). Python
guarantees that ``random()`` gives the same sequence for the same seed in every
version (the ``random`` module's documentation); numpy's ``Generator`` makes no
such promise, and a resumed sweep must draw exactly the same parameters as the
one it resumes. Each axis has its own stream, so adding an axis leaves the other
axes' draws unchanged; sample ``i`` has the same draws at every grid point
(common random numbers: two grid points differ only in their grid values).
"""

from __future__ import annotations

import itertools
import math
import random
from collections.abc import Hashable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from statistics import NormalDist
from typing import Any

import numpy as np

from flexjoint.sweeps.errors import SweepSpecError

#: The random distributions and their two parameters.
DISTRIBUTIONS: dict[str, tuple[str, str]] = {
    "uniform": ("low", "high"),
    "log-uniform": ("low", "high"),
    "normal": ("mean", "std"),
}
#: The keys that make a TOML table an axis.
AXIS_KEYS: tuple[str, ...] = ("values", "linspace", "logspace", "distribution")

Value = bool | int | float | str


def same_value(value: Value) -> tuple[str, Any]:
    """What makes two values the same run: numbers by value (``0 == 0.0``), else type and value.

    A boolean is not a number here (``true`` and ``1`` differ).
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return (type(value).__name__, value)
    return ("number", float(value))


def repeated(keys: Iterable[Hashable]) -> tuple[int, int] | None:
    """The positions (earlier, later) of the first key equal to an earlier one, or None.

    The one duplicate check of a sweep: a grid's values (by :func:`same_value`) and
    the runs of a spec (by ``run_id``, :func:`~flexjoint.sweeps.validate.check_runs`).
    """
    seen: dict[Hashable, int] = {}
    for i, key in enumerate(keys):
        if key in seen:
            return seen[key], i
        seen[key] = i
    return None


@dataclass(frozen=True)
class Grid:
    """An axis with listed values (each run takes one).

    Attributes
    ----------
    name
        The parameter (e.g. ``"model.size"``).
    values
        The values, in order (at least one).
    """

    name: str
    values: tuple[Value, ...]

    def __post_init__(self) -> None:
        if not self.values:
            raise SweepSpecError(f"axis {self.name!r}: the grid is empty; give at least one value")
        for i, v in enumerate(self.values):
            if isinstance(v, float) and not math.isfinite(v):
                raise SweepSpecError(
                    f"axis {self.name!r}: value {i} is {v!r}; a parameter must be finite"
                )
        twice = repeated(same_value(v) for v in self.values)
        if twice is not None:
            i, j = twice
            raise SweepSpecError(
                f"axis {self.name!r}: values {i} and {j} are the same value "
                f"({self.values[i]!r} and {self.values[j]!r}): the runs would be identical; list "
                "each value once"
            )

    def as_dict(self) -> dict[str, Any]:
        """The axis as stored with the spec."""
        return {"name": self.name, "values": list(self.values)}


@dataclass(frozen=True)
class Distribution:
    """An axis drawn at random, one value per sample.

    Attributes
    ----------
    name
        The parameter.
    kind
        ``"uniform"``, ``"log-uniform"`` (``a`` = low, ``b`` = high) or ``"normal"``
        (``a`` = mean, ``b`` = standard deviation).
    a, b
        The two parameters of the distribution.
    """

    name: str
    kind: str
    a: float
    b: float

    def __post_init__(self) -> None:
        if self.kind not in DISTRIBUTIONS:
            raise SweepSpecError(
                f"axis {self.name!r}: unknown distribution {self.kind!r}; use one of "
                f"{sorted(DISTRIBUTIONS)}"
            )
        p, q = DISTRIBUTIONS[self.kind]
        if not (math.isfinite(self.a) and math.isfinite(self.b)):
            raise SweepSpecError(
                f"axis {self.name!r}: {p} and {q} must be finite, got {self.a!r}, {self.b!r}"
            )
        if self.kind == "normal" and not self.b > 0:
            raise SweepSpecError(f"axis {self.name!r}: normal std must be > 0, got {self.b!r}")
        if self.kind != "normal" and not self.a < self.b:
            raise SweepSpecError(
                f"axis {self.name!r}: {self.kind} needs low < high, got low = {self.a!r}, "
                f"high = {self.b!r}"
            )
        if self.kind == "log-uniform" and not self.a > 0:
            raise SweepSpecError(
                f"axis {self.name!r}: log-uniform needs low > 0, got low = {self.a!r}"
            )

    def draw(self, seed: int, count: int) -> list[float]:
        """``count`` values, the same for the same ``seed`` and axis name."""
        rng = random.Random(f"flexjoint-sweep/{seed}/{self.name}")
        u = [rng.random() or 2.0**-54 for _ in range(count)]  # in (0, 1)
        if self.kind == "uniform":
            return [self.a + (self.b - self.a) * x for x in u]
        if self.kind == "log-uniform":
            lo, hi = math.log(self.a), math.log(self.b)
            return [math.exp(lo + (hi - lo) * x) for x in u]
        normal = NormalDist(self.a, self.b)
        return [normal.inv_cdf(x) for x in u]

    def as_dict(self) -> dict[str, Any]:
        """The axis as stored with the spec."""
        p, q = DISTRIBUTIONS[self.kind]
        return {"name": self.name, "distribution": self.kind, p: self.a, q: self.b}


Axis = Grid | Distribution


def _number(name: str, key: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SweepSpecError(f"axis {name!r}: {key} must be a number, got {value!r}")
    return float(value)


def _spaced(name: str, key: str, value: object) -> tuple[float, ...]:
    if not (isinstance(value, Sequence) and not isinstance(value, str) and len(value) == 3):
        raise SweepSpecError(f"axis {name!r}: {key} must be [start, stop, num], got {value!r}")
    start, stop = _number(name, key, value[0]), _number(name, key, value[1])
    num = value[2]
    if isinstance(num, bool) or not isinstance(num, int) or num < 1:
        raise SweepSpecError(f"axis {name!r}: {key}'s num must be an integer >= 1, got {num!r}")
    if key == "logspace":
        if not (start > 0 and stop > 0):
            raise SweepSpecError(
                f"axis {name!r}: logspace needs start and stop > 0, got {start!r}, {stop!r}"
            )
        return tuple(float(v) for v in np.geomspace(start, stop, num))
    return tuple(float(v) for v in np.linspace(start, stop, num))


def parse_axis(name: str, table: Mapping[str, Any]) -> Axis:
    """An axis from its TOML table (see the module docstring), or a :class:`SweepSpecError`."""
    given = [k for k in AXIS_KEYS if k in table]
    if len(given) != 1:
        raise SweepSpecError(
            f"axis {name!r} needs exactly one of {list(AXIS_KEYS)}, got keys {sorted(table)}"
        )
    key = given[0]
    if key == "distribution" and table["distribution"] not in DISTRIBUTIONS:
        raise SweepSpecError(
            f"axis {name!r}: unknown distribution {table['distribution']!r}; use one of "
            f"{sorted(DISTRIBUTIONS)}"
        )
    allowed = {key, *DISTRIBUTIONS.get(str(table.get("distribution")), ())}
    extra = sorted(set(table) - allowed)
    if extra:
        raise SweepSpecError(f"axis {name!r}: unknown key(s) {extra} (allowed: {sorted(allowed)})")
    if key == "values":
        values = table["values"]
        if not isinstance(values, list):
            raise SweepSpecError(f"axis {name!r}: values must be a list, got {values!r}")
        for v in values:
            if not isinstance(v, (bool, int, float, str)):
                raise SweepSpecError(
                    f"axis {name!r}: a value must be a number, string or boolean, got {v!r}"
                )
        return Grid(name, tuple(values))
    if key in ("linspace", "logspace"):
        return Grid(name, _spaced(name, key, table[key]))
    kind = table["distribution"]
    p, q = DISTRIBUTIONS[kind]
    missing = [k for k in (p, q) if k not in table]
    if missing:
        raise SweepSpecError(f"axis {name!r}: the {kind} distribution needs {missing}")
    return Distribution(name, kind, _number(name, p, table[p]), _number(name, q, table[q]))


def check_samples(axes: Sequence[Axis], samples: int) -> None:
    """A sweep without random axes must have ``samples == 1`` (else identical runs)."""
    if samples > 1 and not any(isinstance(a, Distribution) for a in axes):
        raise SweepSpecError(
            f"samples = {samples} but no axis is random: the samples would be identical runs; "
            "set samples = 1 or add a distribution"
        )


def iter_points(axes: Sequence[Axis], samples: int, seed: int) -> Iterator[dict[str, Value]]:
    """Every combination of the grids' values, each with ``samples`` random draws, one by one.

    The grids vary in the order given (the last fastest), then the sample index;
    a sweep without random axes must have ``samples == 1``.
    """
    check_samples(axes, samples)
    grids = [a for a in axes if isinstance(a, Grid)]
    dists = [a for a in axes if isinstance(a, Distribution)]
    draws = {d.name: d.draw(seed, samples) for d in dists}
    for point in itertools.product(*(g.values for g in grids)):
        for i in range(samples):
            params: dict[str, Value] = dict(zip((g.name for g in grids), point, strict=True))
            params.update({name: values[i] for name, values in draws.items()})
            yield {a.name: params[a.name] for a in axes}


def expand(axes: Sequence[Axis], samples: int, seed: int) -> list[dict[str, Value]]:
    """:func:`iter_points` as a list."""
    return list(iter_points(axes, samples, seed))


__all__ = [
    "AXIS_KEYS",
    "DISTRIBUTIONS",
    "Axis",
    "Distribution",
    "Grid",
    "check_samples",
    "expand",
    "iter_points",
    "parse_axis",
    "repeated",
    "same_value",
]

"""A sweep spec: its TOML schema (docs/sweeps.md), validation, and the runs it names.

::

    [sweep]
    scenario = "iris-adaptive-robust"   # a name, a list of names, or "module:function"
    duration = 4.0                      # simulated time of each run [s]
    settle = 3.0                        # errors and status judged after it [s]
    samples = 4                         # random draws per grid point (default 1)
    seed = 1                            # of the random axes (default 0)

    [fixed]                             # parameters held in every run
    "option.backend" = "auto"

    [axes."model.size"]                 # a grid
    values = [0.0, 0.15, 0.3, 0.45]

    [axes."option.adaptation_gain"]     # a random axis
    distribution = "log-uniform"
    low = 0.03
    high = 0.3

Parameter names are :mod:`~flexjoint.sweeps.params`' ``NAMESPACE.NAME``; axis
tables are :mod:`~flexjoint.sweeps.axes`'. Tables may also nest
(``[axes.model.size]``, ``[fixed.option]``).
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from flexjoint.sweeps.axes import AXIS_KEYS, Axis, Grid, check_samples, iter_points, parse_axis
from flexjoint.sweeps.errors import SweepSpecError
from flexjoint.sweeps.params import check_name

#: The most runs a spec may name unless raised (``--max-runs``, ``max_runs=``).
MAX_RUNS = 100_000
SWEEP_KEYS: tuple[str, ...] = ("scenario", "duration", "settle", "samples", "seed")
TOP_KEYS: tuple[str, ...] = ("sweep", "fixed", "axes")

#: ``flexjoint sweep --example``: 16 runs on IRIS (4 model-error sizes x 4 adaptation gains).
EXAMPLE_TOML = """\
# flexjoint sweep spec (docs/sweeps.md): 4 x 4 = 16 runs of IRIS, adaptive + robust
[sweep]
scenario = "iris-adaptive-robust"
duration = 4.0       # [s] of each run
settle = 3.0         # [s] errors and status judged after it
samples = 4          # random draws per grid point
seed = 1

[fixed]
"option.backend" = "auto"

[axes."model.size"]              # the controller's model error: factors 1 +- size
values = [0.0, 0.15, 0.3, 0.45]

[axes."option.adaptation_gain"]  # Gamma^-1, drawn at random
distribution = "log-uniform"
low = 0.03
high = 0.3
"""


@dataclass(frozen=True)
class Run:
    """One run of a sweep.

    Attributes
    ----------
    run_id
        A stable hash of the scenario, duration and parameters (16 hex digits).
    index
        Its position in the sweep (0-based).
    scenario
        A scenario name or ``"module:function"``.
    params
        Every parameter (the axes' and the fixed ones) by name.
    """

    run_id: str
    index: int
    scenario: str
    params: dict[str, Any] = field(default_factory=dict)


def run_id(scenario: str, duration: float, params: Mapping[str, Any]) -> str:
    """The stable hash of a run: scenario, duration and parameters (JSON, keys sorted)."""
    text = json.dumps(
        {"scenario": scenario, "duration": float(duration), "params": dict(params)},
        sort_keys=True,
        separators=(",", ":"),
    )
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep spec (see the module docstring).

    Attributes
    ----------
    scenarios
        The scenarios (several: a grid axis of their own).
    duration
        Simulated time of each run [s].
    settle
        Start of the window the metrics and the status are judged on [s].
    axes
        The grid and random axes, in order.
    fixed
        Parameters held in every run, by name.
    samples
        Random draws per grid point.
    seed
        Seed of the random axes.
    """

    scenarios: tuple[str, ...]
    duration: float
    settle: float
    axes: tuple[Axis, ...] = ()
    fixed: tuple[tuple[str, Any], ...] = ()
    samples: int = 1
    seed: int = 0

    def __post_init__(self) -> None:
        if not self.scenarios:
            raise SweepSpecError("sweep.scenario: give a scenario name (`flexjoint scenarios`)")
        for s in self.scenarios:
            if not isinstance(s, str) or not s:
                raise SweepSpecError(f"sweep.scenario: a scenario is a name, got {s!r}")
        twice = sorted({s for s in self.scenarios if self.scenarios.count(s) > 1})
        if twice:
            raise SweepSpecError(
                f"sweep.scenario lists {twice} more than once: its runs would be identical; "
                "list each scenario once"
            )
        for key, value in (("duration", self.duration), ("settle", self.settle)):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise SweepSpecError(f"sweep.{key} must be a number of seconds, got {value!r}")
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise SweepSpecError(f"sweep.duration must be > 0 [s], got {self.duration!r}")
        if not (math.isfinite(self.settle) and 0 <= self.settle < self.duration):
            raise SweepSpecError(
                f"sweep.settle must be >= 0 and < duration = {self.duration:g} s (else every run "
                f"is 'too short'), got {self.settle!r}"
            )
        for key, value, low in (("samples", self.samples, 1), ("seed", self.seed, 0)):
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise SweepSpecError(f"sweep.{key} must be an integer >= {low}, got {value!r}")
        names = [a.name for a in self.axes] + [k for k, _ in self.fixed]
        for name in names:
            check_name(name)
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise SweepSpecError(f"parameter(s) {twice} given more than once (axes and fixed)")
        check_samples(self.axes, self.samples)

    @property
    def parameters(self) -> tuple[str, ...]:
        """Every parameter name: the axes', then the fixed ones."""
        return tuple(a.name for a in self.axes) + tuple(k for k, _ in self.fixed)

    def runs(self, limit: int | None = None) -> list[Run]:
        """The runs, in order (scenarios slowest, then the grids, then the samples).

        Refused (:meth:`check_size`) when there are more than ``limit`` (default
        :data:`MAX_RUNS`), before any is made.
        """
        self.check_size(limit)
        return list(self.iter_runs())

    def iter_runs(self) -> Iterator[Run]:
        """The runs one by one (:meth:`runs` without the list: the first few of a big sweep)."""
        fixed = dict(self.fixed)
        index = 0
        for scenario in self.scenarios:
            for point in iter_points(self.axes, self.samples, self.seed):
                params = {**point, **fixed}
                yield Run(run_id(scenario, self.duration, params), index, scenario, params)
                index += 1

    def check_size(self, limit: int | None = None) -> int:
        """The number of runs, or a :class:`SweepSpecError` when it is above ``limit``.

        ``limit`` defaults to :data:`MAX_RUNS` (``--max-runs`` raises it).
        """
        limit = MAX_RUNS if limit is None else limit
        if isinstance(limit, bool) or not isinstance(limit, int) or limit < 1:
            raise SweepSpecError(f"max_runs (--max-runs) must be an integer >= 1, got {limit!r}")
        n = self.size()
        if n > limit:
            factors = [f"{len(self.scenarios)} scenario(s)"]
            factors += [f"{len(a.values)} {a.name}" for a in self.axes if isinstance(a, Grid)]
            factors += [f"{self.samples} samples"] if self.samples > 1 else []
            raise SweepSpecError(
                f"the spec names {n} runs ({' x '.join(factors)}), more than the limit {limit}; "
                "check the grids (a typo in num?), or raise the limit with --max-runs "
                "(max_runs=)"
            )
        return n

    def as_dict(self) -> dict[str, Any]:
        """The spec as plain data (what the database stores and compares)."""
        return {
            "scenarios": list(self.scenarios),
            "duration": float(self.duration),
            "settle": float(self.settle),
            "samples": self.samples,
            "seed": self.seed,
            "axes": [a.as_dict() for a in self.axes],
            "fixed": dict(self.fixed),
        }

    def canonical(self) -> str:
        """:meth:`as_dict` as canonical JSON (keys sorted): equal specs give equal text."""
        return json.dumps(self.as_dict(), sort_keys=True, separators=(",", ":"))

    def size(self) -> int:
        """The number of runs."""
        n = self.samples * len(self.scenarios)
        for a in self.axes:
            if isinstance(a, Grid):
                n *= len(a.values)
        return n


def _flatten(table: Mapping[str, Any], prefix: str, leaf) -> dict[str, Any]:
    """Dotted names of a nested TOML table's leaves (``leaf(value)`` says what one is)."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, Mapping) and not leaf(value):
            out.update(_flatten(value, name, leaf))
        else:
            out[name] = value
    return out


def parse_spec(data: Mapping[str, Any], source: str = "the spec") -> SweepSpec:
    """A :class:`SweepSpec` from parsed TOML, or a :class:`SweepSpecError` naming the value."""
    extra = sorted(set(data) - set(TOP_KEYS))
    if extra:
        raise SweepSpecError(f"{source}: unknown table(s) {extra}; a spec has {list(TOP_KEYS)}")
    sweep = data.get("sweep")
    if not isinstance(sweep, Mapping):
        raise SweepSpecError(f"{source}: no [sweep] table (scenario, duration, settle, ...)")
    extra = sorted(set(sweep) - set(SWEEP_KEYS))
    if extra:
        raise SweepSpecError(f"{source}: unknown key(s) {extra} in [sweep]; it takes {SWEEP_KEYS}")
    for key in ("scenario", "duration", "settle"):
        if key not in sweep:
            raise SweepSpecError(f"{source}: [sweep] needs {key!r}")
    scenario = sweep["scenario"]
    scenarios = tuple(scenario) if isinstance(scenario, list) else (scenario,)
    axes_table = data.get("axes", {})
    fixed_table = data.get("fixed", {})
    for key, value in (("axes", axes_table), ("fixed", fixed_table)):
        if not isinstance(value, Mapping):
            raise SweepSpecError(f"{source}: [{key}] must be a table, got {value!r}")
    axes_flat = _flatten(
        axes_table,
        "",
        lambda t: (
            any(k in t for k in AXIS_KEYS) or any(not isinstance(v, Mapping) for v in t.values())
        ),
    )
    axes: list[Axis] = []
    for name, table in axes_flat.items():
        check_name(name)
        if not isinstance(table, Mapping):
            raise SweepSpecError(
                f"axis {name!r} must be a table (values = [...] or distribution = ...), got "
                f"{table!r}"
            )
        axes.append(parse_axis(name, table))
    fixed = _flatten(fixed_table, "", lambda t: False)
    for name, value in fixed.items():
        check_name(name)
        if not isinstance(value, (bool, int, float, str)) or (
            isinstance(value, float) and not math.isfinite(value)
        ):
            raise SweepSpecError(
                f"fixed parameter {name!r} must be a number, string or boolean (numbers "
                f"finite), got {value!r}"
            )
    return SweepSpec(
        scenarios=scenarios,
        duration=sweep["duration"],
        settle=sweep["settle"],
        axes=tuple(axes),
        fixed=tuple(fixed.items()),
        samples=sweep.get("samples", 1),
        seed=sweep.get("seed", 0),
    )


def parse_spec_dict(data: Mapping[str, Any]) -> SweepSpec:
    """The spec of :meth:`SweepSpec.as_dict` (as a database stores it)."""
    try:
        axes = tuple(
            parse_axis(a["name"], {k: v for k, v in a.items() if k != "name"}) for a in data["axes"]
        )
        return SweepSpec(
            scenarios=tuple(data["scenarios"]),
            duration=data["duration"],
            settle=data["settle"],
            axes=axes,
            fixed=tuple(dict(data["fixed"]).items()),
            samples=data["samples"],
            seed=data["seed"],
        )
    except (KeyError, TypeError) as exc:
        raise SweepSpecError(f"a stored sweep spec is incomplete ({exc!r}): {data!r}") from None


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a TOML spec file."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise SweepSpecError(f"cannot read the sweep spec {str(p)!r}: {exc.strerror}") from None
    if raw.startswith(b"SQLite format 3\x00"):
        raise SweepSpecError(
            f"{str(p)!r} is a SQLite database (a sweep's results?), not a TOML sweep spec; give "
            "the spec (SWEEP.toml) first and the database with --out"
        )
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        bad = raw[exc.start : exc.start + 1]
        raise SweepSpecError(
            f"{str(p)!r} is not UTF-8 text: byte {bad!r} at line {line} "
            "(Latin-1 or another encoding?); a TOML spec is UTF-8: save it as UTF-8"
        ) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SweepSpecError(f"{str(p)!r} is not valid TOML: {exc}") from None
    return parse_spec(data, repr(str(p)))


def spec_from_text(text: str) -> SweepSpec:
    """Validate a spec given as TOML text (e.g. :data:`EXAMPLE_TOML`)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SweepSpecError(f"the sweep spec is not valid TOML: {exc}") from None
    return parse_spec(data)


__all__ = [
    "EXAMPLE_TOML",
    "MAX_RUNS",
    "SWEEP_KEYS",
    "TOP_KEYS",
    "Run",
    "SweepSpec",
    "load_spec",
    "parse_spec",
    "parse_spec_dict",
    "run_id",
    "spec_from_text",
]

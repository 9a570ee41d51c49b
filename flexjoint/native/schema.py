"""The packed layouts that cross the Python/C++ seam, each declared once, by name.

A :class:`Schema` is an ordered list of named :class:`Field` objects whose sizes are
functions of a system's :class:`Dims` (joints ``n``, flexible joints ``nf``,
constraint rows ``kappa``, adaptive parameters ``r``, robust terms ``du``). For one
system it gives a :class:`Layout`: ``{name: (start, stop)}`` over a flat float64
vector or a table row. The Python side reads and writes through the layout's names;
the kernels get the same layout by name (``Layout.to_native``: ``fj::Layout`` of
``cpp/include/flexjoint/layout.hpp``), check each field's size where they take it, and
index nothing by hand. Adding a field here adds it on both sides.

The schemas:

- :data:`MEASUREMENT`: what ``NativePlant.measure`` returns (``Plant.measure``).
- :data:`ROW`: the bounded row the loops log per tick (``simulate``'s signals).
- :data:`OUTPUT`, :data:`EXTRAS`, :data:`MEMORY`: a controller tick's output
  (``u``, ``tau_sd``), its logged extras, and the controller memory carried to the
  next tick (``ControllerState``); a compiled step returns the three blocks in turn.
- :data:`COUNTERS`: the whole-run loop's counters (int64).
- :data:`SENSOR_LANES`: the truth a sensor pipeline reads and the readings it writes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from flexjoint.exceptions import FlexJointError

#: The size names a field may have (attributes of :class:`Dims`).
SIZES: tuple[str, ...] = ("one", "n", "nf", "kappa", "r", "du")


@dataclass(frozen=True)
class Dims:
    """The sizes one system gives the schemas.

    Attributes
    ----------
    n, nf, kappa
        Joints, flexible joints, constraint rows.
    r
        Entries of the adaptive parameter estimate ``P_hat`` (0: not adaptive).
    du
        Entries of the robust term ``delta_u`` (0: no robust term).
    two_stage
        The controller has a torque stage (fields marked ``when="two_stage"`` exist).
    """

    n: int
    nf: int = -1
    kappa: int = 0
    r: int = 0
    du: int = 0
    two_stage: bool = False

    def __post_init__(self) -> None:
        if self.nf < 0:
            object.__setattr__(self, "nf", self.n)
        for name in ("n", "nf", "kappa", "r", "du"):
            if int(getattr(self, name)) < 0:
                raise FlexJointError(f"Dims.{name} must be >= 0, got {getattr(self, name)!r}")

    @property
    def one(self) -> int:
        """1: a scalar field."""
        return 1


@dataclass(frozen=True)
class Field:
    """One named entry of a schema.

    Attributes
    ----------
    name
        The name both sides use.
    size
        One of :data:`SIZES`: the attribute of :class:`Dims` that gives its length.
    when
        A boolean attribute of :class:`Dims` the field needs (None: always there).
    optional
        The field is left out when its size is 0.
    doc
        What it holds, with units.
    """

    name: str
    size: str
    doc: str
    when: str | None = None
    optional: bool = False

    def __post_init__(self) -> None:
        if self.size not in SIZES:
            raise FlexJointError(f"field {self.name!r}: size {self.size!r} is not one of {SIZES}")

    def length(self, dims: Dims) -> int | None:
        """Its length for ``dims``, or None when the field is absent."""
        if self.when is not None and not getattr(dims, self.when):
            return None
        size = int(getattr(dims, self.size))
        return None if self.optional and size == 0 else size


@dataclass(frozen=True)
class Layout:
    """A schema laid out for one system: ``{name: (start, stop)}`` and the width.

    ``layout[name]`` is the field's ``slice``; :meth:`unpack` gives views by name.
    """

    schema: str
    fields: Mapping[str, tuple[int, int]]
    width: int

    def __getitem__(self, name: str) -> slice:
        try:
            return slice(*self.fields[name])
        except KeyError:
            raise FlexJointError(
                f"{self.schema} has no field {name!r}; it has {list(self.fields)}"
            ) from None

    def __contains__(self, name: object) -> bool:
        return name in self.fields

    def size(self, name: str) -> int:
        """The length of field ``name``."""
        a, b = self.fields[name]
        return b - a

    def unpack(self, flat: np.ndarray) -> dict[str, np.ndarray]:
        """Views ``{name: flat[..., field]}`` of a vector or table of this width."""
        if np.shape(flat)[-1] != self.width:
            raise FlexJointError(
                f"{self.schema} is {self.width} wide, got an array of shape {np.shape(flat)}"
            )
        return {name: flat[..., a:b] for name, (a, b) in self.fields.items()}

    def slices(self) -> list[tuple[str, slice]]:
        """``(name, slice)`` of each field, in order."""
        return [(name, slice(a, b)) for name, (a, b) in self.fields.items()]

    def pack(self, values: Mapping[str, Any], out: np.ndarray | None = None) -> np.ndarray:
        """A flat (width,) vector (``out`` if given) with each field's value."""
        flat = np.zeros(self.width) if out is None else out
        for name, (a, b) in self.fields.items():
            flat[a:b] = values[name]
        return flat

    def to_native(self, module: Any) -> Any:
        """The kernels' ``Layout`` (named slices, checked by the kernel that takes it)."""
        return module.Layout(self.schema, {k: (a, b - a) for k, (a, b) in self.fields.items()})


@dataclass(frozen=True)
class Schema:
    """An ordered list of named fields (see the module docstring)."""

    name: str
    fields: tuple[Field, ...]

    def __post_init__(self) -> None:
        names = [f.name for f in self.fields]
        if len(set(names)) != len(names):
            raise FlexJointError(f"schema {self.name!r} repeats a field name: {names}")

    @property
    def names(self) -> tuple[str, ...]:
        """Every field's name, in order (present or not)."""
        return tuple(f.name for f in self.fields)

    def layout(self, dims: Dims) -> Layout:
        """The fields present for ``dims``, one after the other."""
        out: dict[str, tuple[int, int]] = {}
        at = 0
        for f in self.fields:
            size = f.length(dims)
            if size is not None:
                out[f.name] = (at, at + size)
                at += size
        return Layout(self.name, out, at)


MEASUREMENT = Schema(
    "measurement",
    (
        Field("tau_s", "nf", "spring torques K_s (q_m - q_l) (3) [N m]"),
        Field("dtau_s", "nf", "their rate [N m/s]"),
        Field("lam", "kappa", "constraint force lambda of (8) [N]"),
        Field("dlam", "kappa", "lambda' by a central difference along x' [N/s]"),
        Field("psi", "kappa", "Psi(q) of (6) [units of Phi]"),
    ),
)

ROW = Schema(
    "row",
    (
        Field("q", "n", "link angles q_l [rad]"),
        Field("dq", "n", "link rates q_l' [rad/s]"),
        Field("qm", "n", "rotor angles q_m (a rigid joint's: its link's) [rad]"),
        Field("dqm", "n", "rotor rates q_m' [rad/s]"),
        Field("tau_s", "n", "link torques: springs, and u - B_m q' on rigid joints [N m]"),
        Field("lam", "kappa", "constraint force lambda [N]"),
        Field("u", "n", "motor command u [N m]"),
        Field("psi", "kappa", "constraint residual Psi(q) [units of Phi]"),
    ),
)

OUTPUT = Schema(
    "output",
    (
        Field("u", "n", "motor command u [N m] (the rigid baseline's is tau_sd)", "two_stage"),
        Field("tau_sd", "n", "desired spring torque tau_sd of (17)/(25) [N m]"),
    ),
)

EXTRAS = Schema(
    "extras",
    (
        Field("z", "kappa", "force integral z at the tick [N s]"),
        Field("tau_sd_dot", "n", "tau_sd' by backward differences [N m/s]", "two_stage"),
        Field("tau_sd_ddot", "n", "tau_sd'' by backward differences [N m/s^2]", "two_stage"),
        Field("delta_u", "du", "robust term of (28) [N m]", "two_stage", optional=True),
        Field("P_hat", "r", "parameter estimate at the tick (25)", optional=True),
    ),
)

MEMORY = Schema(
    "memory",
    (
        Field("z", "kappa", "force integral z [N s] (ControllerState.z)"),
        Field("P_hat", "r", "parameter estimate (ControllerState.P_hat)"),
        Field("tau_sd_prev", "n", "the previous tick's tau_sd [N m]"),
        Field("tau_sd_dot_prev", "n", "the previous tick's tau_sd' [N m/s]"),
    ),
)

COUNTERS = Schema(
    "counters",
    (
        Field("done", "one", "ticks complete (rows logged)"),
        Field("has_differences", "one", "1 once the memory's previous tau_sd, tau_sd' are set"),
        Field("status", "one", "what stopped the run (RunStatus of run.hpp)"),
    ),
)

SENSOR_LANES = Schema(
    "sensor_lanes",
    (
        Field("q", "n", "link angles [rad]"),
        Field("dq", "n", "link rates [rad/s]"),
        Field("tau_s", "n", "spring torques [N m]"),
        Field("dtau_s", "n", "their rates [N m/s]"),
        Field("lam", "kappa", "constraint force [N]"),
        Field("dlam", "kappa", "its rate [N/s]"),
        Field("qm", "n", "rotor angles [rad]"),
        Field("dqm", "n", "rotor rates [rad/s]"),
    ),
)

#: Every schema by name (the kernels' ``Layout`` names).
SCHEMAS: dict[str, Schema] = {
    s.name: s for s in (MEASUREMENT, ROW, OUTPUT, EXTRAS, MEMORY, COUNTERS, SENSOR_LANES)
}

__all__ = [
    "COUNTERS",
    "EXTRAS",
    "MEASUREMENT",
    "MEMORY",
    "OUTPUT",
    "ROW",
    "SCHEMAS",
    "SENSOR_LANES",
    "SIZES",
    "Dims",
    "Field",
    "Layout",
    "Schema",
]

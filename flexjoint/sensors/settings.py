"""What each sensor does: :class:`Channel`, :class:`Difference`, :class:`Sensors`.

Every default is the ideal sensor of assumption A1 (no noise, no bias, no
quantisation, no bandwidth limit, no delay, rates measured exactly), so
``Sensors()`` reproduces the run without sensors; every effect is opt-in.
The formulas are in docs/sensors.md.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any

from flexjoint.sensors.errors import SensorError

#: A number, or one number per element of the signal (e.g. per joint).
PerElement = float | tuple[float, ...]

#: The signals a controller receives, in the order of the sensors' lanes.
SIGNALS: tuple[str, ...] = ("q", "dq", "tau_s", "dtau_s", "lam", "dlam", "qm", "dqm")
#: The rate slot of each measured signal: ``rate: signal``.
RATE_OF: dict[str, str] = {"dq": "q", "dtau_s": "tau_s", "dlam": "lam", "dqm": "qm"}


def _per_element(value: Any, name: str, low: float, strict: bool) -> PerElement:
    """``value`` as a float or a tuple of floats, each finite and >= ``low`` (> if ``strict``)."""
    items = list(value) if isinstance(value, Sequence) and not isinstance(value, str) else [value]
    out = []
    for item in items:
        if isinstance(item, (bool, str)) or not isinstance(item, (int, float)):
            raise SensorError(f"sensor {name} must be a number or numbers, got {value!r}")
        v = float(item)
        ok = math.isfinite(v) and (v > low if strict else v >= low)
        if not ok:
            bound = f"> {low:g}" if strict else f">= {low:g}"
            raise SensorError(f"sensor {name} must be finite and {bound}, got {value!r}")
        out.append(v)
    if not out:
        raise SensorError(f"sensor {name} must be a number or numbers, got an empty {value!r}")
    return out[0] if len(items) == 1 and not isinstance(value, Sequence) else tuple(out)


def _cutoff(value: Any, name: str) -> float | None:
    """A cut-off frequency [Hz] > 0, or None (no filter)."""
    if value is None:
        return None
    if isinstance(value, (bool, str)) or not isinstance(value, (int, float)):
        raise SensorError(f"{name} must be a frequency [Hz] > 0 or None, got {value!r}")
    v = float(value)
    if not (v > 0 and not math.isnan(v)):
        raise SensorError(
            f"{name} must be > 0 [Hz] (None for no filter), got {value!r}; a sensor with no "
            "bandwidth measures nothing"
        )
    return None if math.isinf(v) else v


class _Settings:
    """Refuses an unknown setting (``Sensors(qq=...)``) with a :class:`SensorError`.

    (A dataclass's own ``__init__`` would raise a bare ``TypeError``.)
    """

    def __new__(cls, *args: Any, **kwargs: Any) -> Any:
        names = [f.name for f in fields(cls)]  # type: ignore[arg-type]
        unknown = sorted(set(kwargs) - set(names))
        if unknown or len(args) > len(names):
            what = f"unknown setting(s) {unknown}" if unknown else f"{len(args)} positional values"
            raise SensorError(f"{cls.__name__}() got {what}; its settings are {names}")
        return super().__new__(cls)


@dataclass(frozen=True)
class Channel(_Settings):
    """One measured signal: y = Q(F(x) + bias + noise), read ``delay`` ticks late.

    Attributes
    ----------
    noise
        Standard deviation of the white Gaussian noise [unit of the signal], >= 0;
        one number or one per element.
    bias
        Constant offset [unit of the signal]; one number or one per element.
    counts
        Encoder counts per revolution (an int > 0), or None (no encoder). With it the
        reading is quantised to ``2 pi / (counts * gear_ratio)`` [rad] (link side).
    gear_ratio
        Gear ratio gamma [-] > 0 between the encoder and the link: 1 for a link-side
        encoder, gamma for a motor encoder behind the gear (q_m of a rotor
        measurement); one number or one per joint.
    step
        Quantisation step of an ADC [unit of the signal], >= 0 (0: none); not with ``counts``.
    bandwidth
        First-order sensor cut-off f_c [Hz] > 0, or None (no filter).
    delay
        Whole control ticks between the reading and the controller, >= 0.
    """

    noise: PerElement = 0.0
    bias: PerElement = 0.0
    counts: int | None = None
    gear_ratio: PerElement = 1.0
    step: PerElement = 0.0
    bandwidth: float | None = None
    delay: int = 0

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "noise", _per_element(self.noise, "noise (standard deviation)", 0.0, False))
        set_(self, "bias", _per_element(self.bias, "bias", -math.inf, False))
        set_(self, "gear_ratio", _per_element(self.gear_ratio, "gear_ratio", 0.0, True))
        set_(self, "step", _per_element(self.step, "quantisation step", 0.0, False))
        set_(self, "bandwidth", _cutoff(self.bandwidth, "sensor bandwidth"))
        if isinstance(self.counts, numbers.Integral) and not isinstance(self.counts, bool):
            set_(self, "counts", int(self.counts))  # numpy integers too
        if self.counts is not None:
            if isinstance(self.counts, bool) or not isinstance(self.counts, int):
                raise SensorError(
                    f"encoder counts per revolution must be a whole number > 0, got "
                    f"{self.counts!r}; e.g. counts=2**17"
                )
            if self.counts <= 0:
                raise SensorError(
                    f"encoder resolution must be > 0 counts per revolution, got {self.counts!r}; "
                    "use counts=None for an ideal angle"
                )
            if self.step != 0.0:
                raise SensorError(
                    f"give either counts (an encoder) or step (an ADC), not both: counts="
                    f"{self.counts!r}, step={self.step!r}"
                )
        delay: Any = self.delay
        if isinstance(delay, numbers.Integral) and not isinstance(delay, bool):
            set_(self, "delay", int(delay))  # numpy integers too
        elif isinstance(delay, bool) or not isinstance(delay, int):
            if isinstance(delay, float) and delay.is_integer():
                set_(self, "delay", int(delay))
            else:
                raise SensorError(
                    f"sensor delay must be a whole number of control ticks >= 0, got "
                    f"{self.delay!r}; round it to ticks of the control period"
                )
        if self.delay < 0:
            raise SensorError(f"sensor delay must be >= 0 control ticks, got {delay!r}")

    @property
    def ideal(self) -> bool:
        """True when the channel passes the truth through unchanged."""
        return self == Channel()

    def to_dict(self) -> dict[str, Any]:
        """The settings as JSON-ready values (``kind: "measured"``)."""
        return {"kind": "measured", **asdict(self)}


@dataclass(frozen=True)
class Difference(_Settings):
    """A rate formed from the measured signal: backward difference, then a first-order filter.

    ``r_k = (y_k - y_{k-1}) / T`` (0 at the first tick), filtered by a first-order
    low-pass of cut-off ``cutoff`` [Hz] (None: unfiltered).
    """

    cutoff: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "cutoff", _cutoff(self.cutoff, "difference filter cutoff"))

    def to_dict(self) -> dict[str, Any]:
        """The settings as JSON-ready values (``kind: "difference"``)."""
        return {"kind": "difference", "cutoff": self.cutoff}


Rate = Channel | Difference


@dataclass(frozen=True)
class Sensors(_Settings):
    """The sensors of every signal a controller receives (A1, and q_m, q_m' for a rotor baseline).

    Attributes
    ----------
    q, tau_s, lam, qm
        The measured signals: link encoders [rad], joint torque sensors [N m], the
        force sensor [units of lambda], the motor encoders (link side) [rad].
    dq, dtau_s, dlam, dqm
        Their rates: a :class:`Channel` (measured by a sensor of their own) or a
        :class:`Difference` (formed from the measured signal).
    seed
        Seed of the counter-based noise generator (an int in [0, 2^64)).
    """

    q: Channel = field(default_factory=Channel)
    dq: Rate = field(default_factory=Channel)
    tau_s: Channel = field(default_factory=Channel)
    dtau_s: Rate = field(default_factory=Channel)
    lam: Channel = field(default_factory=Channel)
    dlam: Rate = field(default_factory=Channel)
    qm: Channel = field(default_factory=Channel)
    dqm: Rate = field(default_factory=Channel)
    seed: int = 0

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name == "seed":
                continue
            value = getattr(self, f.name)
            allowed: tuple[type, ...] = (Channel, Difference) if f.name in RATE_OF else (Channel,)
            if not isinstance(value, allowed):
                what = "a Channel or a Difference" if f.name in RATE_OF else "a Channel"
                raise SensorError(f"sensors.{f.name} must be {what}, got {value!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int):
            raise SensorError(f"sensor seed must be a whole number in [0, 2^64), got {self.seed!r}")
        if not 0 <= self.seed < 2**64:
            raise SensorError(f"sensor seed must be in [0, 2^64), got {self.seed!r}")

    @property
    def ideal(self) -> bool:
        """True when every signal reaches the controller exactly (the run without sensors)."""
        return all(getattr(self, s) == Channel() for s in SIGNALS)

    def scaled(self, noise: float = 1.0) -> Sensors:
        """A copy with every noise standard deviation and bias times ``noise`` (>= 0)."""
        if isinstance(noise, bool) or not isinstance(noise, (int, float)) or not noise >= 0:
            raise SensorError(f"the noise factor must be a number >= 0, got {noise!r}")

        def scale(c: Rate) -> Rate:
            if isinstance(c, Difference):
                return c
            return replace(c, noise=_times(c.noise, noise), bias=_times(c.bias, noise))

        changes: dict[str, Any] = {s: scale(getattr(self, s)) for s in SIGNALS}
        return replace(self, **changes)

    def with_delay(self, ticks: int) -> Sensors:
        """A copy with every measured channel ``ticks`` control ticks late."""
        changes: dict[str, Any] = {}
        for s in SIGNALS:
            c = getattr(self, s)
            changes[s] = replace(c, delay=ticks) if isinstance(c, Channel) else c
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """The settings as JSON-ready values (the run log's ``metadata["sensors"]``)."""
        return {"seed": self.seed, **{s: getattr(self, s).to_dict() for s in SIGNALS}}


def _times(value: PerElement, factor: float) -> PerElement:
    if isinstance(value, tuple):
        return tuple(v * factor for v in value)
    return value * factor


__all__ = ["RATE_OF", "SIGNALS", "Channel", "Difference", "PerElement", "Rate", "Sensors"]

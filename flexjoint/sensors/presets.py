"""Realistic sensor levels (sources in docs/sensors.md); the scenarios' in scenarios/sensing.py.

Not tuned: the levels are those of common hardware, fixed before any run.

* encoders: 17-bit (2^17 counts per revolution) on the link side for ``q_l``, and
  a 17-bit motor encoder behind the gear for ``q_m`` (link-side step
  ``2 pi / (2^17 gamma)``);
* joint torque sensors: 0.01 N m rms white noise;
* force sensor: 0.06 N rms (the resolution class of an ATI Mini45);
* one control tick of delay on every measured signal;
* rates ``q_l'``, ``tau_s'``, ``lambda'``, ``q_m'`` formed by backward
  differences filtered at 100 Hz (a tenth of the 1 kHz control rate), since a
  real arm measures the signals and forms their rates.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from flexjoint.sensors.errors import SensorError
from flexjoint.sensors.settings import Channel, Difference, Sensors

#: Counts per revolution of the encoders (17 bits).
ENCODER_COUNTS = 2**17
#: Joint torque sensor noise [N m rms].
TORQUE_NOISE = 0.01
#: Force sensor noise [N rms].
FORCE_NOISE = 0.06
#: Delay of every measured signal [control ticks].
DELAY_TICKS = 1
#: Cut-off of the filter on the differenced rates [Hz].
RATE_CUTOFF = 100.0
#: Gear ratios of the Panda's drives assumed for its motor encoders [-] (not published).
PANDA_GEAR_RATIO = 100.0


def sidecar_gear_ratios(path: str | Path, joint_names: tuple[str, ...]) -> tuple[float, ...]:
    """The ``gear_ratio`` of each joint in a drive sidecar (``<urdf>.drives.toml``).

    Raises
    ------
    SensorError
        The file cannot be read or a joint has no ``gear_ratio``.
    """
    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise SensorError(f"cannot read gear ratios from {str(path)!r}: {exc}") from None
    joints = data.get("joints", {})
    out = []
    for name in joint_names:
        ratio = joints.get(name, {}).get("gear_ratio")
        if ratio is None:
            raise SensorError(
                f"{str(path)!r} gives no gear_ratio for joint {name!r}; pass gear_ratio= to the "
                "motor encoder's Channel"
            )
        out.append(float(ratio))
    return tuple(out)


def urdf_gear_ratios(path: str | Path, joint_names: tuple[str, ...]) -> tuple[float, ...]:
    """The ``<transmission>`` ``mechanicalReduction`` of each joint in a URDF file.

    Raises
    ------
    SensorError
        The file cannot be read or parsed, or a joint has no transmission.
    """
    import xml.etree.ElementTree as ET

    from flexjoint.model.urdf_content import transmission_ratios

    try:
        root = ET.fromstring(Path(path).read_text(encoding="utf-8"))
    except (OSError, ET.ParseError) as exc:
        raise SensorError(f"cannot read gear ratios from {str(path)!r}: {exc}") from None
    ratios = transmission_ratios(root)
    missing = [name for name in joint_names if not isinstance(ratios.get(name), float)]
    if missing:
        raise SensorError(
            f"{str(path)!r} has no numeric <transmission> reduction for joints {missing}; pass "
            "gear_ratio= to the motor encoder's Channel"
        )
    return tuple(float(ratios[name]) for name in joint_names)


def realistic(force_noise: float, gear_ratio: float | tuple[float, ...], seed: int = 0) -> Sensors:
    """The levels of the module docstring; ``lambda``'s noise ``force_noise`` [units of lambda]."""
    if not force_noise >= 0:
        raise SensorError(f"force_noise must be >= 0, got {force_noise!r}")
    rate = Difference(RATE_CUTOFF)
    return Sensors(
        q=Channel(counts=ENCODER_COUNTS, delay=DELAY_TICKS),
        dq=rate,
        tau_s=Channel(noise=TORQUE_NOISE, delay=DELAY_TICKS),
        dtau_s=rate,
        lam=Channel(noise=force_noise, delay=DELAY_TICKS),
        dlam=rate,
        qm=Channel(counts=ENCODER_COUNTS, gear_ratio=gear_ratio, delay=DELAY_TICKS),
        dqm=rate,
        seed=seed,
    )


__all__ = [
    "DELAY_TICKS",
    "ENCODER_COUNTS",
    "FORCE_NOISE",
    "PANDA_GEAR_RATIO",
    "RATE_CUTOFF",
    "TORQUE_NOISE",
    "realistic",
    "sidecar_gear_ratios",
    "urdf_gear_ratios",
]

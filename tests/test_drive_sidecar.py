"""One joint's table of a drive sidecar (flexjoint.model.drive_sidecar.entry_drive)."""

from __future__ import annotations

import pytest

import flexjoint as fj
from flexjoint.model.drive_sidecar import KNOWN_KEYS, entry_drive


def _drive(entry: dict) -> fj.JointDrive:  # type: ignore[type-arg]
    return entry_drive("j1", entry, "arm.drives.toml", "gamma^2", {"j1": 10.0}, fj.JointDrive)


def test_link_side_motor_side_and_rigid_tables() -> None:
    assert _drive({"inertia": 0.2, "damping": 0.1, "stiffness": 50.0}) == fj.JointDrive(
        0.2, 0.1, 50.0
    )
    # the URDF's transmission gives the gear ratio 10: gamma^2 J_m
    assert _drive({"motor_inertia": 1e-3, "stiffness": 50.0}).inertia == pytest.approx(0.1)
    assert _drive({"inertia": 0.2, "rigid": True}) == fj.JointDrive.rigid_drive(0.2)
    assert "rigid" in KNOWN_KEYS


@pytest.mark.parametrize(
    ("entry", "match"),
    [
        ({"inertia": 0.2}, r"joints.j1 needs a stiffness .*or rigid = true"),
        ({"inertia": 0.2, "rigid": 1}, r"joints.j1.rigid must be true or false, got 1"),
        ({"inertia": -0.2, "rigid": True}, r"arm.drives.toml: joints.j1: .*-0.2"),
        ({"inertia": 0.2, "stiffness": "x"}, r"joints.j1.stiffness must be a number, got 'x'"),
        ({"inertia": 0.2, "spring": 3.0}, r"unknown keys \['spring'\]"),
    ],
)
def test_bad_tables_name_the_key(entry: dict, match: str) -> None:  # type: ignore[type-arg]
    with pytest.raises(fj.DriveError, match=match):
        _drive(entry)

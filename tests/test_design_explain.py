"""When no gains exist (flexjoint.controllers.tuning.explain): the joint, the loop, the cause.

The case built to have no gains at 1 ms: a three-link arm whose drives have a light rotor
(I_m = 1e-3 kg m^2) on a stiff spring (K_s = 5e4 N m/rad): the last link's spring mode
sqrt(K_s (1/a + 1/I_m)) = 7.8e3 rad/s is far above the Nyquist rate pi / T = 3.1e3 rad/s.
"""

from __future__ import annotations

import shutil
import time

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.benchmarking.arms import urdf_file
from flexjoint.cli import main
from flexjoint.controllers.tuning.explain import causes, no_gains

JOINTS = ("joint1", "joint2", "joint3")


def light_rotor_arm(folder) -> str:
    """planar3_continuous.urdf with a sidecar of light rotors on stiff springs."""
    shutil.copy(urdf_file("planar3_continuous.urdf"), folder / "arm.urdf")
    lines = ['formula = "gamma^2"']
    for j in JOINTS:
        lines += [f"[joints.{j}]", "inertia = 0.001", "damping = 0.5", "stiffness = 50000.0"]
    (folder / "arm.drives.toml").write_text("\n".join(lines) + "\n")
    return str(folder / "arm.urdf")


def test_the_causes_carry_their_numbers() -> None:
    robot = fj.load_urdf(urdf_file("planar3_continuous.urdf"))
    a = np.array([0.5, 0.05, 4.4e-3])
    found, below = causes(robot, a, 2, 1e-3)  # I_m 0.05, K_s 1000: modes far below Nyquist
    assert found == [] and below is None
    light = robot.with_drives(fj.Drives.uniform(JOINTS, fj.JointDrive(1e-3, 0.5, 5e4)))
    found, below = causes(light, a, 2, 1e-3)
    mode = np.sqrt(5e4 * (1 / 4.4e-3 + 1 / 1e-3))
    assert len(found) == 1 and "spring mode above the Nyquist rate" in found[0]
    assert f"{mode:.4g} rad/s" in found[0] and f"{np.pi / 1e-3:.4g} rad/s" in found[0]
    assert below == pytest.approx(np.pi / mode)
    heavy = robot.with_drives(fj.Drives.uniform(JOINTS, fj.JointDrive(5.0, 0.5, 10.0)))
    found, _ = causes(heavy, a, 2, 1e-3)  # I_m / a = 1136: a light link on a heavy rotor
    assert [c.split(":")[0] for c in found] == ["rotor inertia ratio I_m / a = 1.14e+03"]
    err = no_gains(light, a, 2, 1e-3, 2.0, "torque", "no torque rate is stable")
    assert (
        isinstance(err, fj.controllers.NoGainsError)
        and err.joint == "joint3"
        and err.loop == "torque"
    )
    for option in ("--period", "--margin", "--drives", "--rigid joint3"):
        assert option in str(err)


@pytest.mark.parametrize("backend", [pytest.param("python", marks=pytest.mark.slow), "native"])
def test_the_cli_names_joint_cause_and_a_period_with_gains(tmp_path, capsys, backend) -> None:
    urdf = light_rotor_arm(tmp_path)
    start = time.perf_counter()
    assert main(["simulate", "--robot", urdf, "--duration", "1", "--backend", backend]) == 2
    elapsed = time.perf_counter() - start
    err = capsys.readouterr().err
    assert elapsed < 30.0, elapsed  # issue 19: said within 30 s
    last = err.strip().splitlines()[-1]
    assert last.startswith("flexjoint: error:") and "no gains for joint 'joint3'" in last
    assert "spring mode above the Nyquist rate" in last and "rad/s, above pi/T = 3142" in last
    assert "gains exist at T = 0.00025 s (--period 0.00025)" in last
    assert "designing gains" in err and "trying shorter periods" in err  # the progress lines
    # the period it names works
    out = tmp_path / "run.npz"
    args = ["--duration", "1", "--period", "0.00025", "--backend", backend, "--out", str(out)]
    assert main(["simulate", "--robot", urdf, *args]) == 0
    assert "status: stable" in capsys.readouterr().out
    meta = fj.RunLog.load(out).metadata
    assert meta["plant_backend"] == meta["controller_backend"] == backend


@pytest.mark.parametrize(
    ("option", "value", "word"),
    [
        ("--margin", "0.5", "margin must be"),
        ("--period", "-1", "period"),
        ("--period", "0", "period"),
    ],
)
def test_bad_period_or_margin_is_named_before_any_design(capsys, option, value, word) -> None:
    assert main(["simulate", "--robot", "ur5", option, value]) == 2
    err = capsys.readouterr().err
    assert word in err and value in err and "designing" not in err

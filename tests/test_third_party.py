"""The third-party-shaped URDFs (tests/third_party.py) as a new user meets them."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from third_party import IIWA, XARM6, XARM6_BAD_LINKS, XARM6_PACKAGE

import flexjoint as fj
from flexjoint.cli import build_parser, main
from flexjoint.loop.runlog import RunLog


def _principal(link: ET.Element) -> np.ndarray:
    el = link.find("inertial/inertia")
    assert el is not None
    v = {k: float(el.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    inertia = np.array(
        [
            [v["ixx"], v["ixy"], v["ixz"]],
            [v["ixy"], v["iyy"], v["iyz"]],
            [v["ixz"], v["iyz"], v["izz"]],
        ]
    )
    return np.linalg.eigvalsh(inertia)


def _violates_triangle(moments: np.ndarray) -> bool:
    return bool(moments[0] + moments[1] < moments[2])


def test_fixtures_have_the_published_shape():
    iiwa = ET.parse(IIWA).getroot()
    meshes = [m.get("filename", "") for m in iiwa.iter("mesh")]
    assert meshes and all(m.startswith("meshes/") for m in meshes)
    assert all((IIWA.parent / m).is_file() for m in meshes)
    assert not IIWA.with_name("model.drives.toml").exists()

    xarm = ET.parse(XARM6).getroot()
    assert (XARM6_PACKAGE / "package.xml").is_file()
    meshes = [m.get("filename", "") for m in xarm.iter("mesh")]
    assert meshes and all(m.startswith("package://xarm_description/") for m in meshes)
    assert all((XARM6_PACKAGE / m.split("/", 3)[3]).is_file() for m in meshes)
    reductions = [t.findtext("actuator/mechanicalReduction") for t in xarm.iter("transmission")]
    assert len(reductions) == 6 and "${reduction}" in reductions
    assert xarm.find("gazebo") is not None
    assert not XARM6.with_name("xarm6.drives.toml").exists()
    with_inertia = [link for link in xarm.iter("link") if link.find("inertial/inertia") is not None]
    bad = [link.get("name") for link in with_inertia if _violates_triangle(_principal(link))]
    assert tuple(bad) == XARM6_BAD_LINKS
    sizes = [p.stat().st_size for p in XARM6_PACKAGE.rglob("*.stl")]
    assert sizes and max(sizes) < 10_000  # small stand-ins, not the vendor's meshes


# ---------------------------------------------------------------- as a user runs them
def _simulate(capsys, tmp_path, urdf, *extra):
    """``flexjoint simulate --robot URDF --out run.npz`` (plus ``extra``): (status, out, log)."""
    out = tmp_path / "run.npz"
    status = main(["simulate", "--robot", str(urdf), "--out", str(out), *extra])
    printed = capsys.readouterr().out
    return status, printed, RunLog.load(out) if out.exists() else None


def _replay(capsys, tmp_path):
    html = tmp_path / "run.html"
    status = main(["replay", str(tmp_path / "run.npz"), "--html", str(html)])
    printed = capsys.readouterr().out
    return status, printed, html


@pytest.mark.slow  # a design, a run and a replay page
def test_iiwa_from_the_cli_to_a_replay(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # meshes are found from the URDF's folder, not the cwd
    status, printed, log = _simulate(capsys, tmp_path, IIWA)
    assert status == 0 and "status: stable" in printed
    assert "drives: generic on all 7 joints (I_m 0.05 kg m^2" in printed
    assert "URDF <dynamics> in use on the links: damping 0.5 N m s/rad" in printed
    assert "URDF effort limits (300..300 N m): not applied" in printed
    assert log is not None
    drives = log.metadata["drives"]
    assert drives["origin"] == "generic" and set(drives["joints"]) == set(
        log.metadata["joint_names"]
    )
    for joint in drives["joints"].values():
        assert (joint["I_m"], joint["B_m"], joint["source"]) == (0.05, 0.5, "generic")
        assert 0 < joint["K_s"] <= 5000.0 and joint["gear_ratio"] is None
    surface = log.metadata["surface"]
    assert (
        surface["kind"] in ("table", "wall") and abs(np.linalg.norm(surface["normal"]) - 1) < 1e-12
    )
    status, printed, html = _replay(capsys, tmp_path)
    assert status == 0 and html.stat().st_size > 10_000 and "HTML replay" in printed
    assert "meshes not found" not in printed


@pytest.mark.slow  # a design and a run of a third-party arm
def test_xarm6_as_published_says_what_to_do_then_runs(capsys, tmp_path):
    status = main(["simulate", "--robot", str(XARM6), "--duration", "0.1"])
    err = capsys.readouterr().err
    assert status == 2  # every violation at once, and the way past it
    assert "2 physical problems" in err and "'link2'" in err and "'link3'" in err
    assert "--repair-inertia" in err
    status, printed, log = _simulate(capsys, tmp_path, XARM6, "--repair-inertia")
    assert status == 0 and "status: stable" in printed, printed
    said = [line for line in printed.splitlines() if line.startswith("assumed: ")]
    assert any("link2 moved 0.000114 kg m^2 (0.32 %)" in line for line in said)
    assert any("8 <gazebo> elements" in line and "tran2" in line for line in said)
    assert "K_s lowered to keep spring modes <= 0.9 x Nyquist" in printed
    assert log is not None
    repairs = {r["link"]: r["moved"] for r in log.metadata["inertia_repairs"]}
    assert set(repairs) == set(XARM6_BAD_LINKS) and all(0 < m < 1e-3 for m in repairs.values())
    joints = log.metadata["drives"]["joints"]
    assert joints["joint1"]["gear_ratio"] == 100.0 and joints["joint2"]["gear_ratio"] is None
    assert joints["joint6"]["K_s"] < 5000.0 and joints["joint1"]["K_s"] == 5000.0
    status, printed, html = _replay(capsys, tmp_path)  # package:// meshes, no flag
    assert status == 0 and html.exists() and "meshes not found" not in printed


def test_a_drive_table_that_needs_the_unexpanded_reduction_names_it(capsys, tmp_path):
    table = tmp_path / "xarm6.drives.toml"
    lines = ['formula = "gamma^2"']
    for k in range(1, 7):
        lines += [f"[joints.joint{k}]", "motor_inertia = 2e-5", "stiffness = 3000.0"]
    table.write_text("\n".join(lines) + "\n")
    status = main(["simulate", "--robot", str(XARM6), "--repair-inertia", "--drives", str(table)])
    err = capsys.readouterr().err
    assert status == 2
    assert "joints.joint2.gear_ratio must be a number" in err and "tran2" in err


@pytest.mark.slow  # arms and bench commands on third-party arms
def test_arms_and_bench_take_repair_inertia(capsys, tmp_path):
    page = tmp_path / "arms.md"
    assert main(["arms", "--robots", str(XARM6), "--repair-inertia", "--out", str(page)]) == 0
    printed = capsys.readouterr().out
    assert "1 of 1 arms stable" in printed and "xarm6" in page.read_text()
    args = build_parser().parse_args(["bench", "--robots", str(XARM6), "--repair-inertia"])
    assert args.repair_inertia  # bench passes it to load_arm and the any-arm case


def test_replay_repairs_on_request(capsys, tmp_path):
    with pytest.warns(fj.AssumptionWarning):
        robot = fj.load_urdf(XARM6, repair_inertia=True, default_drives=True)
    system = fj.ConstrainedRobot(robot, fj.Plane("link_eef", (0, 0, 0.1), (0, 0, 1)))
    plant = fj.Plant(system)
    q = system.project(np.zeros(robot.n))
    log = fj.simulate(plant, fj.ConstantTorque(np.zeros(robot.n), kappa=1), plant.state(q), 0.002)
    log.metadata["robot"]["repair_inertia"] = False  # as if the URDF were fixed after the run
    run = tmp_path / "run.npz"
    log.save(run)
    html = tmp_path / "r.html"
    assert main(["replay", str(run), "--html", str(html)]) == 2
    assert "--repair-inertia" in capsys.readouterr().err
    assert main(["replay", str(run), "--html", str(html), "--repair-inertia"]) == 0
    assert html.exists()


@pytest.mark.slow  # the CLI on the Python backend, designs of third-party arms
def test_the_options_on_the_python_backend(capsys, tmp_path):
    status, printed, log = _simulate(
        capsys, tmp_path, XARM6, "--repair-inertia", "--backend", "python", "--duration", "0.2"
    )
    assert status == 0 and log is not None, printed
    assert log.metadata["plant_backend"] == "python"
    assert {r["link"] for r in log.metadata["inertia_repairs"]} == set(XARM6_BAD_LINKS)
    assert log.metadata["drives"]["joints"]["joint6"]["K_s"] < 5000.0
    status, printed, html = _replay(capsys, tmp_path)
    assert status == 0 and html.exists()


def test_drives_and_repair_go_with_robot(capsys):
    assert main(["simulate", "--scenario", "iris-known", "--drives", "x.drives.toml"]) == 2
    assert "--drives and --repair-inertia go with --robot" in capsys.readouterr().err
    assert main(["simulate", "--scenario", "iris-known", "--repair-inertia"]) == 2
    with pytest.raises(SystemExit) as info:  # argparse refuses it: usage error, status 2
        main(["replay", "run.npz", "--force-scale", "0"])
    assert info.value.code == 2
    assert "force scale must be finite and > 0" in capsys.readouterr().err

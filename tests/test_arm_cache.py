"""What an any-arm scenario reuses when built again (flexjoint.scenarios.arm_cache)."""

from __future__ import annotations

import shutil

import numpy as np

from flexjoint.benchmarking.arms import urdf_file
from flexjoint.controllers.tuning import cache as design_cache
from flexjoint.scenarios import arm_cache
from flexjoint.scenarios.any_arm import arm_scenario


def test_a_second_build_reuses_the_arm_the_start_and_the_gains(tmp_path, monkeypatch) -> None:
    # memory only: the session's disk cache (tests/conftest.py) may hold this design already
    monkeypatch.delenv(design_cache.ENV, raising=False)
    design_cache.set_cache_folder(None)
    arm_cache.clear()
    design_cache.clear_memory()
    planar = urdf_file("planar3_continuous.urdf")
    shutil.copy(planar, tmp_path / "arm.urdf")
    shutil.copy(planar.with_name("planar3_continuous.drives.toml"), tmp_path / "arm.drives.toml")
    path = str(tmp_path / "arm.urdf")
    first = arm_scenario(path, duration=1.0)
    second = arm_scenario(path, duration=1.0)
    assert design_cache.stats()["hits"] == 1
    for key in ("start", "q0", "gains", "surface_normal", "tool", "starts_rejected"):
        assert first.metadata[key] == second.metadata[key]
    assert second.plant.robot is not first.plant.robot  # each build its own robot and model
    assert second.plant.robot.model is not first.plant.robot.model
    # an edited URDF (every link 10 % heavier) is loaded and designed again
    text = (tmp_path / "arm.urdf").read_text()
    masses = [s.split('"')[0] for s in text.split('<mass value="')[1:]]
    for m in masses:
        text = text.replace(f'<mass value="{m}"', f'<mass value="{float(m) * 1.1!r}"', 1)
    (tmp_path / "arm.urdf").write_text(text)
    third = arm_scenario(path, duration=1.0)
    assert design_cache.stats()["misses"] == 2
    assert not np.allclose(third.metadata["gains"]["K_lD"], first.metadata["gains"]["K_lD"])

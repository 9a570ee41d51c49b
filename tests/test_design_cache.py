"""The cache of designed gains (flexjoint.controllers.tuning.cache).

A second design of the same case is a hit and gives the same gains; anything the design
reads changed (a drive, the URDF's text, the start, the period, the margin) is a miss;
on disk, a foreign, stale or broken file is never used, and a folder that cannot be
written is refused by name.
"""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from design_cases import design_case
from third_party import IIWA

import flexjoint as fj
from flexjoint.controllers.errors import GainError
from flexjoint.controllers.tuning import cache as design_cache
from flexjoint.controllers.tuning.design import design_gains
from flexjoint.scenarios.table import table_under


@pytest.fixture(autouse=True)
def fresh(monkeypatch):
    monkeypatch.delenv(design_cache.ENV, raising=False)
    design_cache.set_cache_folder(None)
    design_cache.clear_memory()
    yield
    design_cache.set_cache_folder(None)
    design_cache.clear_memory()


def _design(system, q0, **kw):
    return design_gains(system, kw.pop("period", 1e-3), q=q0, verify=False, **kw)


def test_a_second_design_is_a_hit_and_anything_changed_a_miss() -> None:
    system, ref, q0 = design_case("kinova")
    first = _design(system, q0)
    assert design_cache.stats() == {"hits": 0, "misses": 1, "disk_hits": 0, "stale": 0}
    assert _design(system, q0) is first
    assert design_cache.stats()["hits"] == 1
    _design(system, q0 + 0.01)  # another start
    _design(system, q0, period=5e-4)
    _design(system, q0, margin=2.5)
    stiffer = system.robot.with_drives(system.robot.drives.scaled(stiffness=1.1))
    other = fj.ConstrainedRobot(stiffer, system.constraints, q_ref=q0)
    g = _design(other, q0)  # one drive changed: another design
    assert design_cache.stats()["misses"] == 5 and design_cache.stats()["hits"] == 1
    assert not np.array_equal(g.torque.K_tD, first.torque.K_tD)
    with_ref = design_gains(system, 1e-3, reference=ref)  # verified about the reference
    assert design_gains(system, 1e-3, reference=ref) is with_ref
    assert design_gains(system, 1e-3, reference=ref, cache=False) is not with_ref


def test_an_edited_urdf_is_a_miss(tmp_path) -> None:
    shutil.copytree(IIWA.parent, tmp_path / "iiwa")
    path = tmp_path / "iiwa" / IIWA.name
    keys = []
    for mass in (None, "3.9"):
        if mass is not None:  # one link's mass edited, as a user would
            text = path.read_text()
            i = text.index('<mass value="', text.index('name="lbr_iiwa_link_7"'))
            j = text.index('"', i + 13)
            path.write_text(text[: i + 13] + mass + text[j:])
        robot = fj.load_urdf(path, default_drives=True)
        q0 = np.full(robot.n, 0.3)
        plane, _ = table_under(robot, robot.model.frames[-1].name, q0)
        system = fj.ConstrainedRobot(robot, plane, q_ref=q0)
        keys.append(design_cache.design_key(system, system.project(q0)[None], None, [], {}))
    assert keys[0] != keys[1]


def test_on_disk_a_hit_survives_memory_and_a_bad_file_is_never_used(tmp_path) -> None:
    system, _, q0 = design_case("kinova")
    folder = tmp_path / "cache"
    design_cache.set_cache_folder(folder)
    first = _design(system, q0)
    (entry,) = folder.glob("*.json")
    design_cache.clear_memory()
    again = _design(system, q0)
    assert design_cache.stats()["disk_hits"] == 1
    assert np.array_equal(again.motion.K_lD, first.motion.K_lD)
    record = json.loads(entry.read_text())
    bad = {
        "foreign": {**record, "key": "0" * 64},
        "stale": {**record, "flexjoint": "0.0.0"},
        "wrong size": {**record, "gains": {**record["gains"], "K_tD": [1.0, 2.0]}},
    }
    for text in [json.dumps(b) for b in bad.values()] + ["{not json"]:
        entry.write_text(text)
        design_cache.clear_memory()
        got = _design(system, q0)  # designed again, the file replaced
        assert design_cache.stats() == {"hits": 0, "misses": 1, "disk_hits": 0, "stale": 1}
        assert np.array_equal(got.torque.K_tD, first.torque.K_tD)
        assert json.loads(entry.read_text()) == record


def test_a_folder_that_cannot_be_written_is_refused(tmp_path) -> None:
    afile = tmp_path / "file"
    afile.write_text("x")
    for folder in (afile, afile / "cache"):  # a file, and a folder under a file (even for root)
        with pytest.raises(GainError, match=r"cannot be used.*FLEXJOINT_CACHE") as info:
            design_cache.set_cache_folder(folder)
        assert str(folder) in str(info.value)
    assert design_cache.cache_folder() is None  # still in memory only

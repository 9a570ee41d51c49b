import json
import zipfile

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.loop.runlog import FORMAT_VERSION, SIGNALS


def make_log(N=5, n=2, k=1):
    rng = np.random.default_rng(0)
    signals = {s: rng.normal(size=(N, k if s in ("lam", "lam_des", "psi") else n)) for s in SIGNALS}
    signals["t"] = np.arange(N) * 1e-3
    extras = {"P_hat": rng.normal(size=(N, 10)), "rho": rng.normal(size=(N,))}
    meta = {"robot": {"kind": "iris", "location": "paper"}, "scenario": "test", "gains": [1.0, 2.0]}
    return fj.RunLog(signals, extras, meta)


def test_round_trip(tmp_path):
    log = make_log()
    path = log.save(tmp_path / "sub" / "run.npz")
    assert path.exists()
    back = fj.RunLog.load(path)
    assert set(back.signals) == set(SIGNALS)
    for name in SIGNALS:
        np.testing.assert_array_equal(back.signals[name], log.signals[name])
    for name in log.extras:
        np.testing.assert_array_equal(back.extras[name], log.extras[name])
    assert back.metadata["scenario"] == "test" and back.metadata["gains"] == [1.0, 2.0]
    assert back.metadata["format_version"] == FORMAT_VERSION
    assert back.metadata["flexjoint_version"] == fj.__version__
    np.testing.assert_array_equal(back.q, log.q)  # attribute access
    assert len(back) == 5 and back.status == "completed" and not back.diverged


def test_arrays_are_time_major_with_spec_names(tmp_path):
    path = make_log(N=7, n=3, k=2).save(tmp_path / "run.npz")
    with np.load(path) as z:
        assert z["t"].shape == (7,)
        for name in ("q", "qm", "q_des", "tau_s", "tau_sd", "u"):
            assert z[name].shape == (7, 3), name
        for name in ("lam", "lam_des"):
            assert z[name].shape == (7, 2), name
        assert z["extra/P_hat"].shape == (7, 10)
        assert json.loads(str(z["__meta__"]))["format"] == "flexjoint-runlog"


def test_metadata_with_numpy_values(tmp_path):
    log = make_log()
    log.metadata["gain"] = np.float64(2.5)
    log.metadata["K"] = np.array([1.0, 2.0])
    log.metadata["where"] = tmp_path
    back = fj.RunLog.load(log.save(tmp_path / "run.npz"))
    assert back.metadata["gain"] == 2.5 and back.metadata["K"] == [1.0, 2.0]
    assert back.metadata["where"] == str(tmp_path)


def test_damaged_file(tmp_path):
    path = make_log().save(tmp_path / "run.npz")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(fj.loop.RunLogError, match="damaged"):
        fj.RunLog.load(path)
    path.write_bytes(b"not a zip file at all")
    with pytest.raises(fj.loop.RunLogError, match="damaged or not an .npz"):
        fj.RunLog.load(path)


def test_missing_file(tmp_path):
    with pytest.raises(fj.loop.RunLogError, match="does not exist"):
        fj.RunLog.load(tmp_path / "none.npz")


def rewrite_meta(path, **changes):
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(str(arrays["__meta__"]))
    meta.update(changes)
    arrays["__meta__"] = np.array(json.dumps(meta))
    np.savez(path, **arrays)


def test_other_format_version(tmp_path):
    path = make_log().save(tmp_path / "run.npz")
    rewrite_meta(path, format_version=FORMAT_VERSION + 1, flexjoint_version="9.9.9")
    with pytest.raises(fj.loop.RunLogError) as info:
        fj.RunLog.load(path)
    msg = str(info.value)
    assert f"format version {FORMAT_VERSION + 1}" in msg and "'9.9.9'" in msg
    assert "re-run" in msg


def test_other_format(tmp_path):
    path = make_log().save(tmp_path / "run.npz")
    rewrite_meta(path, format="someone-else")
    with pytest.raises(fj.loop.RunLogError, match="not a flexjoint run log.*'someone-else'"):
        fj.RunLog.load(path)


def test_npz_without_metadata(tmp_path):
    path = tmp_path / "plain.npz"
    np.savez(path, t=np.zeros(3))
    with pytest.raises(fj.loop.RunLogError, match="no __meta__"):
        fj.RunLog.load(path)


def test_damaged_metadata(tmp_path):
    path = make_log().save(tmp_path / "run.npz")
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["__meta__"] = np.array("{not json")
    np.savez(path, **arrays)
    with pytest.raises(fj.loop.RunLogError, match="damaged metadata"):
        fj.RunLog.load(path)


def test_zip_member_damaged(tmp_path):
    path = make_log().save(tmp_path / "run.npz")
    with zipfile.ZipFile(path) as zf:
        names = zf.namelist()
    with zipfile.ZipFile(path, "w") as zf:  # same names, garbage content
        for name in names:
            zf.writestr(name, b"garbage")
    with pytest.raises(fj.loop.RunLogError, match="damaged"):
        fj.RunLog.load(path)


def test_inconsistent_logs_are_rejected():
    log = make_log()
    signals = dict(log.signals)
    del signals["tau_sd"]
    with pytest.raises(fj.loop.RunLogError, match="lacks signals \\['tau_sd'\\]"):
        fj.RunLog(signals)
    signals = dict(log.signals)
    signals["u"] = signals["u"][:3]
    with pytest.raises(fj.loop.RunLogError, match="'u' has 3 rows, t has 5"):
        fj.RunLog(signals)


def test_truncated_and_status():
    log = make_log()
    short = log.truncated(2)
    assert len(short) == 2 and short.extras["P_hat"].shape == (2, 10)
    log.metadata["status"] = "diverged"
    assert log.diverged and log.status == "diverged"
    with pytest.raises(AttributeError):
        log.nonexistent_signal  # noqa: B018


def test_manifest_records_every_array(tmp_path):
    log = make_log(N=4)
    back = fj.RunLog.load(log.save(tmp_path / "run.npz"))
    shapes = back.metadata["array_shapes"]
    assert shapes["q"] == [4, 2] and shapes["lam"] == [4, 1] and shapes["extra/P_hat"] == [4, 10]
    assert set(shapes) == set(SIGNALS) | {"extra/P_hat", "extra/rho"}
    # a truncated copy writes its own manifest
    short = fj.RunLog.load(back.truncated(2).save(tmp_path / "short.npz"))
    assert short.metadata["array_shapes"]["q"] == [2, 2] and len(short) == 2


def test_failed_save_leaves_the_old_log(tmp_path):
    path = make_log(N=3).save(tmp_path / "run.npz")
    bad = make_log(N=5)
    bad.metadata["oops"] = {1, 2}
    with pytest.raises(fj.loop.RunLogError, match="'oops'"):
        bad.save(path)
    assert len(fj.RunLog.load(path)) == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.npz"]

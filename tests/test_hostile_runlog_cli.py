"""Hostile run logs (damaged, foreign, unsaveable) and hostile CLI input: one clear error each."""

import json
import os
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import psutil
import pytest
from hostile_fixtures import small_log

import flexjoint as fj
from flexjoint import cli


def _write_npz(path: Path, **arrays) -> Path:
    np.savez(path, **arrays)
    return path


def _meta(**changes) -> np.ndarray:
    meta = {"format": "flexjoint-runlog", "format_version": 1, **changes}
    return np.array(json.dumps(meta))


def _good_arrays() -> dict:
    log = small_log()
    out = dict(log.signals)
    out["__meta__"] = _meta()
    return out


# (name, writer(path) -> path, substrings the RunLogError names besides the path)
DAMAGED = [
    ("empty", lambda p: (p.write_bytes(b""), p)[1], ["damaged"]),
    ("text", lambda p: (p.write_text("q,dq\n1,2\n"), p)[1], ["not an .npz"]),
    ("half", lambda p: (p.write_bytes(small_log().save(p).read_bytes()[:700]), p)[1], ["damaged"]),
    ("no-meta", lambda p: _write_npz(p, t=np.zeros(3)), ["no __meta__"]),
    (
        "meta-list",
        lambda p: _write_npz(p, **{**_good_arrays(), "__meta__": np.array("[1, 2]")}),
        ["list"],
    ),
    (
        "meta-not-json",
        lambda p: _write_npz(p, **{**_good_arrays(), "__meta__": np.array("{nope")}),
        ["damaged metadata"],
    ),
    (
        "other-format",
        lambda p: _write_npz(p, **{**_good_arrays(), "__meta__": _meta(format="csv-log")}),
        ["'csv-log'"],
    ),
    (
        "future-version",
        lambda p: _write_npz(p, **{**_good_arrays(), "__meta__": _meta(format_version=99)}),
        ["99"],
    ),
    (
        "missing-signal",
        lambda p: _write_npz(p, **{k: v for k, v in _good_arrays().items() if k != "lam"}),
        ["'lam'"],
    ),
    (
        "short-signal",
        lambda p: _write_npz(p, **{**_good_arrays(), "q": np.zeros((2, 2))}),
        ["'q'", "2 rows"],
    ),
    (
        "1d-signal",
        lambda p: _write_npz(p, **{**_good_arrays(), "u": np.zeros(3)}),
        ["'u'", "(3,)"],
    ),
    (
        "text-signal",
        lambda p: _write_npz(p, **{**_good_arrays(), "t": np.array(["a", "b", "c"])}),
        ["'t'", "dtype"],
    ),
    (
        "object-array",
        lambda p: _write_npz(p, **{**_good_arrays(), "q": np.array([{}, {}, {}], dtype=object)}),
        ["damaged"],
    ),
    (
        "manifest",
        lambda p: _write_npz(p, **{**_good_arrays(), "__meta__": _meta(array_shapes={"t": [9]})}),
        ["differ"],
    ),
    (
        "renamed-entry",
        lambda p: _rename_entry(small_log().save(p), "extra/P_hat.npy", "extra/P_hbt.npy"),
        ["differ"],
    ),
]


def _rename_entry(path: Path, old: str, new: str) -> Path:
    with zipfile.ZipFile(path) as z:
        items = {i.filename: z.read(i.filename) for i in z.infolist()}
    with zipfile.ZipFile(path, "w") as z:
        for name, data in items.items():
            z.writestr(new if name == old else name, data)
    return path


@pytest.mark.parametrize(("write", "parts"), [c[1:] for c in DAMAGED], ids=[c[0] for c in DAMAGED])
def test_damaged_or_foreign_log(tmp_path, write, parts):
    path = write(tmp_path / "run.npz")
    with pytest.raises(fj.loop.RunLogError) as info:
        fj.RunLog.load(path)
    msg = str(info.value)
    assert str(path) in msg, msg
    for part in parts:
        assert part in msg, (part, msg)


@pytest.mark.parametrize(
    ("make", "part"),
    [
        (lambda: fj.RunLog(None), "None"),
        (lambda: fj.RunLog({**small_log().signals, "q": 5.0}), "'q'"),
        (lambda: fj.RunLog(small_log().signals, {"P_hat": 1.0}), "'P_hat'"),
        (lambda: fj.RunLog(small_log().signals, {}, ["meta"]), "['meta']"),
        (lambda: fj.RunLog({"t": np.zeros(3)}), "'q'"),
    ],
    ids=["none", "scalar-signal", "scalar-extra", "meta-list", "missing"],
)
def test_bad_run_log_construction(make, part):
    with pytest.raises(fj.loop.RunLogError) as info:
        make()
    assert part in str(info.value), str(info.value)


@pytest.mark.parametrize("path", [123, None, ""], ids=["int", "none", "empty"])
def test_run_log_path_must_be_a_path(path):
    with pytest.raises(fj.loop.RunLogError, match="path") as info:
        fj.RunLog.load(path)
    assert repr(path) in str(info.value)
    with pytest.raises(fj.loop.RunLogError, match="path"):
        small_log().save(path)


def test_log_path_that_is_a_folder(tmp_path):
    with pytest.raises(fj.loop.RunLogError, match="is a folder") as info:
        fj.RunLog.load(tmp_path)
    assert str(tmp_path) in str(info.value)


@pytest.mark.parametrize(
    ("value", "part"),
    [
        ({1, 2}, "set"),
        (object(), "object"),
        (lambda: 0, "function"),
        ({"inner": {3j}}, "set"),
        (b"bytes", "bytes"),
    ],
    ids=["set", "object", "function", "nested", "bytes"],
)
def test_unserialisable_metadata_is_refused_naming_the_key(tmp_path, value, part):
    log = small_log()
    log.metadata["gains_used"] = value
    with pytest.raises(fj.loop.RunLogError) as info:
        log.save(tmp_path / "run.npz")
    msg = str(info.value)
    assert "'gains_used'" in msg and part in msg, msg
    assert not list(tmp_path.iterdir())  # nothing written


def test_non_string_metadata_key_is_refused(tmp_path):
    log = small_log()
    log.metadata[(1, 2)] = 3.0
    with pytest.raises(fj.loop.RunLogError, match=r"\(1, 2\)"):
        log.save(tmp_path / "run.npz")


def test_text_signal_is_refused_on_save(tmp_path):
    log = small_log()
    log.extras["label"] = np.array(["a", "b", "c"])
    with pytest.raises(fj.loop.RunLogError, match="'extra/label'"):
        log.save(tmp_path / "run.npz")


@pytest.mark.parametrize("where", ["folder", "under-file"])
def test_save_to_an_impossible_path(tmp_path, where):
    (tmp_path / "plain").write_text("x")
    path = tmp_path if where == "folder" else tmp_path / "plain" / "run.npz"
    with pytest.raises(fj.files.FileWriteError) as info:
        small_log().save(path)
    assert str(path) in str(info.value)


# ------------------------------------------------------------------------- CLI
def _main(capsys, *argv):
    code = cli.main(list(argv))
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err + captured.out
    return code, captured.err


def _bad_paths(tmp: Path) -> dict[str, str]:
    (tmp / "plain").write_text("x")
    (tmp / "dir").mkdir(exist_ok=True)
    return {
        "under-file": str(tmp / "plain" / "run.npz"),
        "folder": str(tmp / "dir"),
        "proc": "/proc/flexjoint-test/run.npz",
    }


@pytest.mark.parametrize("kind", ["under-file", "folder", "proc"])
@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "--scenario", "iris-known", "--duration", "0.01", "--out", "{}"],
        ["replay", "{log}", "--html", "{}"],
        ["bench", "--quick", "--json", "{}"],
    ],
    ids=["simulate-out", "replay-html", "bench-json"],
)
def test_cli_refuses_bad_output_files_before_running(tmp_path, capsys, kind, argv):
    if kind == "proc" and not Path("/proc").is_dir():
        pytest.skip("no /proc on this system")
    bad = _bad_paths(tmp_path)[kind]
    log = small_log().save(tmp_path / "ok.npz")
    args = [a.replace("{log}", str(log)).replace("{}", bad) for a in argv]
    start = time.perf_counter()
    code, err = _main(capsys, *args)
    assert code == 2 and bad in err and len(err.strip().splitlines()) == 1, err
    assert time.perf_counter() - start < 5.0  # refused before any run


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "--scenario", "iris-known", "--plot", "{file}"],
        ["reproduce", "--out", "{file}"],
    ],
    ids=["simulate-plot", "reproduce-out"],
)
def test_cli_refuses_a_file_where_a_folder_goes(tmp_path, capsys, argv):
    plain = tmp_path / "plain"
    plain.write_text("x")
    code, err = _main(capsys, *[a.replace("{file}", str(plain)) for a in argv])
    assert code == 2 and str(plain) in err and "not a folder" in err


@pytest.mark.parametrize(
    ("argv", "part"),
    [
        (["simulate", "--scenario", "iris-nowhere"], "'iris-nowhere'"),
        (["simulate", "--scenario", "iris-known", "--duration", "-1"], "-1"),
        (["simulate", "--scenario", "iris-known", "--duration", "0.0001"], "one control period"),
        (["simulate", "--scenario", "iris-known", "--max-step", "0"], "max_step"),
        (["replay", "{missing}"], "does not exist"),
        (["replay", "{damaged}"], "damaged"),
        (["replay", "{folder}"], "is a folder"),
    ],
    ids=["scenario", "duration", "short", "max-step", "missing", "damaged", "folder"],
)
def test_cli_bad_input_is_one_line_exit_2(tmp_path, capsys, argv, part):
    (tmp_path / "damaged.npz").write_bytes(b"PK\x03\x04 garbage")
    names = {
        "{missing}": str(tmp_path / "none.npz"),
        "{damaged}": str(tmp_path / "damaged.npz"),
        "{folder}": str(tmp_path),
    }
    args = [names.get(a, a) for a in argv]
    code, err = _main(capsys, *args)
    assert code == 2, err
    assert part in err and err.startswith("flexjoint: error:") and len(err.splitlines()) == 1


def test_cli_error_mid_run_saves_the_partial_log(tmp_path, capsys, monkeypatch):
    import flexjoint.loop.simulation as simulation

    real = simulation.Plant.advance if hasattr(simulation, "Plant") else None
    assert real is not None
    calls = []

    def failing_advance(self, *args, **kwargs):
        calls.append(1)
        if len(calls) > 20:
            raise RuntimeError("disk on fire")
        return real(self, *args, **kwargs)

    monkeypatch.setattr(simulation.Plant, "advance", failing_advance)
    out = tmp_path / "run.npz"
    code = cli.main(
        ["simulate", "--scenario", "iris-known", "--duration", "0.1", "--out", str(out)]
        + ["--backend", "python"]  # the patched Plant.advance is the Python loop's
    )
    captured = capsys.readouterr()
    assert code == 1 and "disk on fire" in captured.err and "Traceback" not in captured.err
    assert "partial run log (21 ticks, failed" in captured.out and str(out) in captured.out
    log = fj.RunLog.load(out)
    assert log.status == "failed" and len(log) == 21 and "disk on fire" in log.metadata["message"]


def test_cli_ctrl_c_at_a_known_tick_saves_exactly_the_ticks_before(tmp_path, capsys, monkeypatch):
    import flexjoint.loop.simulation as simulation

    real = simulation.Plant.advance
    calls = []

    def interrupted_advance(self, *args, **kwargs):
        calls.append(1)
        if len(calls) > 30:
            raise KeyboardInterrupt  # what Python raises on SIGINT
        return real(self, *args, **kwargs)

    monkeypatch.setattr(simulation.Plant, "advance", interrupted_advance)
    out = tmp_path / "run.npz"
    code = cli.main(
        ["simulate", "--scenario", "iris-known", "--duration", "1", "--out", str(out)]
        + ["--backend", "python"]  # the patched Plant.advance is the Python loop's
    )
    captured = capsys.readouterr()
    assert code == 130 and "interrupted at t = 0.0300 s" in captured.err
    assert "partial run log (31 ticks, interrupted" in captured.out
    log = fj.RunLog.load(out)
    assert log.status == "interrupted" and len(log) == 31


@pytest.mark.slow  # a CLI child process interrupted mid-run
def test_cli_ctrl_c_saves_the_partial_log(tmp_path):
    out = tmp_path / "run.npz"
    proc = subprocess.Popen(
        [sys.executable, "-m", "flexjoint.cli", "simulate", "--scenario", "iris-known"]
        + ["--duration", "500", "--backend", "python", "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    # Interrupt once the child has spent 8 s of CPU (imports and the scenario build take
    # about 3 s of it), not after 8 s of wall time: on a loaded machine the imports alone
    # can take that long. A 500 s run is far from done either way.
    child = psutil.Process(proc.pid)
    deadline = time.monotonic() + 120.0
    while sum(child.cpu_times()[:2]) < 8.0 and time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()[1]
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "interrupted at t = " in stderr
    assert "partial run log" in stdout and str(out) in stdout
    log = fj.RunLog.load(out)
    assert log.status == "interrupted" and len(log) > 1
    assert log.metadata["stopped_at"] == pytest.approx(log.t[-1], abs=2e-3)


def test_console_script_prints_one_line(tmp_path):
    exe = Path(sys.executable).with_name("flexjoint")
    if not exe.exists():
        pytest.skip("the flexjoint console script is not installed next to this Python")
    result = subprocess.run(
        [str(exe), "replay", str(tmp_path / "none.npz")],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "FLEXJOINT_TRACEBACK": ""},
    )
    assert result.returncode == 2 and "none.npz" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1

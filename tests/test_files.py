"""Atomic writes: a failed save leaves the previous file intact and no partial file behind."""

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from hostile_fixtures import same_log, small_log

import flexjoint as fj
from flexjoint import files


def _leftovers(folder: Path, keep: set[str]) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name not in keep)


def test_write_replaces_the_whole_file(tmp_path):
    path = tmp_path / "deep" / "er" / "notes.txt"
    files.write_text(path, "first version, long text")
    files.write_text(path, "second")
    assert path.read_text() == "second"
    assert _leftovers(path.parent, {"notes.txt"}) == []


def test_permissions_are_those_of_a_plain_write(tmp_path):
    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    atomic = files.write_text(tmp_path / "atomic.txt", "x")
    assert atomic.stat().st_mode == plain.stat().st_mode
    atomic.chmod(0o640)
    files.write_text(atomic, "y")  # replacing keeps the file's own mode
    assert atomic.stat().st_mode & 0o777 == 0o640


def test_error_inside_the_block_keeps_the_old_file(tmp_path):
    path = tmp_path / "data.bin"
    files.write_bytes(path, b"old content")
    with pytest.raises(ZeroDivisionError):
        with files.atomic_open(path) as fh:
            fh.write(b"half of the new")
            _ = 1 / 0
    assert path.read_bytes() == b"old content"
    assert _leftovers(tmp_path, {"data.bin"}) == []


def test_ctrl_c_inside_the_block_keeps_the_old_file(tmp_path):
    path = tmp_path / "data.bin"
    files.write_bytes(path, b"old content")
    with pytest.raises(KeyboardInterrupt):
        with files.atomic_open(path) as fh:
            fh.write(b"new")
            raise KeyboardInterrupt
    assert path.read_bytes() == b"old content"
    assert _leftovers(tmp_path, {"data.bin"}) == []


@pytest.mark.parametrize("failing", ["replace", "fsync"])
def test_failing_rename_or_fsync_keeps_the_old_log(tmp_path, monkeypatch, failing):
    path = small_log(N=3).save(tmp_path / "run.npz")
    before = path.read_bytes()

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(files.os, failing, broken)
    with pytest.raises(fj.files.FileWriteError) as info:
        small_log(N=50).save(path)
    monkeypatch.undo()
    msg = str(info.value)
    assert str(path) in msg and "No space left on device" in msg and "intact" in msg
    assert info.value.path == path
    assert path.read_bytes() == before
    assert same_log(fj.RunLog.load(path), small_log(N=3))
    assert _leftovers(tmp_path, {"run.npz"}) == []


def test_file_size_limit_keeps_the_old_log(tmp_path):
    # fault injection: a real write that fails half-way (RLIMIT_FSIZE) in a child process
    pytest.importorskip("resource")
    path = small_log(N=3).save(tmp_path / "run.npz")
    before = path.read_bytes()
    limit = len(before) + 4096
    script = textwrap.dedent(
        f"""
        import resource, signal, sys
        import numpy as np
        sys.path.insert(0, {str(Path(__file__).parent)!r})
        from hostile_fixtures import small_log
        import flexjoint as fj
        big = small_log(N=20000)  # megabytes of random numbers: cannot fit in the limit
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # EFBIG instead of being killed
        resource.setrlimit(resource.RLIMIT_FSIZE, ({limit}, {limit}))
        try:
            big.save({str(path)!r})
        except fj.files.FileWriteError as exc:
            print("refused:", exc)
            sys.exit(3)
        sys.exit(0)
        """
    )
    result = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 3, result.stdout + result.stderr
    assert str(path) in result.stdout and "too large" in result.stdout.lower()
    assert path.read_bytes() == before
    assert same_log(fj.RunLog.load(path), small_log(N=3))
    assert _leftovers(tmp_path, {"run.npz"}) == []


def test_figure_and_metrics_writes_are_atomic(tmp_path, monkeypatch):
    from flexjoint.analysis.metrics import run_metrics, write_metrics
    from flexjoint.analysis.plots import plot_response

    log = small_log(N=5)
    png = plot_response(log, tmp_path / "fig.png")
    assert png.read_bytes()[:4] == b"\x89PNG"
    md, js = write_metrics([run_metrics(log)], tmp_path)
    old = (png.read_bytes(), md.read_text(), js.read_text())

    def broken(*args, **kwargs):
        raise OSError(5, "Input/output error")

    monkeypatch.setattr(files.os, "replace", broken)
    with pytest.raises(fj.files.FileWriteError, match="fig.png"):
        plot_response(log, png)
    with pytest.raises(fj.files.FileWriteError, match="metrics.md"):
        write_metrics([run_metrics(log)], tmp_path)
    monkeypatch.undo()
    assert (png.read_bytes(), md.read_text(), js.read_text()) == old
    assert _leftovers(tmp_path, {"fig.png", "metrics.md", "metrics.json"}) == []


def test_unknown_figure_format(tmp_path):
    from flexjoint.analysis.plots import plot_response

    with pytest.raises(fj.files.FileWriteError, match="fig.xyz"):
        plot_response(small_log(), tmp_path / "fig.xyz")
    assert list(tmp_path.iterdir()) == []


def test_drive_sidecar_written_atomically(tmp_path):
    from hostile_fixtures import DRIVES

    path = tmp_path / "arm.drives.toml"
    DRIVES.save(path)
    assert fj.Drives.load(path) == DRIVES
    assert _leftovers(tmp_path, {"arm.drives.toml"}) == []


@pytest.mark.parametrize(
    ("make", "folder", "part"),
    [
        (lambda t: t / "plain" / "x.npz", False, "is a file, not a folder"),
        (lambda t: t, False, "is a directory"),
        (lambda t: t / "plain", True, "is a file, not a folder"),
        (lambda t: t / "plain" / "sub", True, "is a file, not a folder"),
        (lambda t: Path("/proc/no/such/x.npz"), False, "refuses new files"),
        (lambda t: "", False, "empty"),
    ],
    ids=["under-file", "dir-for-file", "file-for-folder", "folder-under-file", "proc", "empty"],
)
def test_check_output_refuses(tmp_path, make, folder, part):
    (tmp_path / "plain").write_text("x")
    path = make(tmp_path)
    if str(path).startswith("/proc") and not Path("/proc").is_dir():
        pytest.skip("no /proc")
    with pytest.raises(fj.files.FileWriteError) as info:
        files.check_output(path, folder=folder, what="--out")
    assert part in str(info.value) and "--out" in str(info.value)
    assert str(path) in str(info.value)


def test_check_output_accepts_new_nested_paths(tmp_path):
    path = tmp_path / "a" / "b" / "run.npz"
    assert files.check_output(path) == path
    assert files.check_output(tmp_path / "new-folder", folder=True) == tmp_path / "new-folder"
    assert not (tmp_path / "a").exists()  # checking creates nothing


def test_atomic_open_only_writes_whole_files(tmp_path):
    with pytest.raises(ValueError, match="'a'"):
        with files.atomic_open(tmp_path / "x", "a"):
            pass

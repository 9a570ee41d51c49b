"""Atomic file writes and output-path checks for every file flexjoint writes.

A file is written to a temporary file in the destination's own folder, flushed
and ``fsync``-ed, then renamed over the destination (``os.replace``, atomic on
POSIX and Windows). If anything fails on the way -- a full disk, a file-size
limit, an exception in the code producing the content, Ctrl-C -- the temporary
file is removed and the previous file (if any) is left intact; the error is a
:class:`FileWriteError` naming the path and the cause.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

from flexjoint.exceptions import FlexJointError


class FileWriteError(FlexJointError):
    """A file could not be written; the previous file at that path (if any) is intact.

    Attributes
    ----------
    path
        The file (or folder) that could not be written.
    """

    def __init__(self, message: str, *, path: Any = None):
        super().__init__(message)
        self.path = path


def _prepare_folder(path: Path) -> None:
    """Create the destination's folder (and parents), or a :class:`FileWriteError`."""
    if path.is_dir():
        raise FileWriteError(
            f"cannot write {str(path)!r}: it is a directory; give a file name", path=path
        )
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except (OSError, ValueError) as exc:
        raise FileWriteError(
            f"cannot write {str(path)!r}: its folder cannot be created ({_cause(exc)})", path=path
        ) from None


def _cause(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    return f"{type(exc).__name__}: {exc}"


@contextlib.contextmanager
def atomic_open(path: str | Path, mode: str = "wb", **kwargs: Any) -> Iterator[IO[Any]]:
    """Open a temporary file that replaces ``path`` when the ``with`` block ends normally.

    Parameters
    ----------
    path
        Destination file; its folder is created if needed.
    mode
        ``"wb"`` (bytes) or ``"w"`` (text; ``kwargs`` such as ``encoding`` go to ``open``).

    Raises
    ------
    FileWriteError
        The file could not be written (its old content, if any, is intact and no
        temporary file is left); an ``OSError`` inside the block becomes one too.
        Other errors raised inside the block propagate unchanged, with the same
        clean-up.
    """
    if mode not in ("wb", "w"):
        raise ValueError(f"atomic_open writes whole files: mode 'wb' or 'w', got {mode!r}")
    dest = Path(path)
    if dest.is_symlink():  # write through the link, as open() would
        dest = dest.resolve()
    _prepare_folder(dest)
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{dest.name}.", suffix=".tmp", dir=dest.parent)
    except OSError as exc:
        raise FileWriteError(
            f"cannot write {str(dest)!r}: {_cause(exc)} (no temporary file in its folder)",
            path=dest,
        ) from None
    tmp = Path(tmp_name)
    try:
        try:
            os.chmod(tmp, _mode_for(dest))  # mkstemp makes 0600; keep what open() would give
            with open(fd, mode, **kwargs) as fh:
                yield fh
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, dest)
        except OSError as exc:
            raise FileWriteError(
                f"cannot write {str(dest)!r}: {_cause(exc)}; the previous file (if any) is intact",
                path=dest,
            ) from exc
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    _fsync_folder(dest.parent)


def _mode_for(dest: Path) -> int:
    """Permission bits of the written file: the old file's, or 0666 less the umask."""
    try:
        return dest.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def _fsync_folder(folder: Path) -> None:
    """Make the rename durable (best effort: not every platform can open a folder)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_open`); returns the path."""
    with atomic_open(path, "wb") as fh:
        fh.write(data)
    return Path(path)


def write_text(path: str | Path, text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_open`); returns the path."""
    with atomic_open(path, "w", encoding=encoding) as fh:
        fh.write(text)
    return Path(path)


def write_with(path: str | Path, writer: Callable[[IO[bytes]], object]) -> Path:
    """Call ``writer(binary_file)`` on a temporary file that then replaces ``path`` atomically."""
    with atomic_open(path, "wb") as fh:
        writer(fh)
    return Path(path)


def check_output(path: str | Path, *, folder: bool = False, what: str = "output") -> Path:
    """Check, before a long run, that ``path`` can be written; returns it.

    Parameters
    ----------
    path
        A file to be written (``folder=False``) or a folder to write files into.
    folder
        True when ``path`` names a folder.
    what
        Name of the option, for the message (e.g. ``"--out"``).

    Raises
    ------
    FileWriteError
        ``path`` is a directory (for a file) or a file (for a folder), lies under a
        plain file, or its nearest existing folder does not accept a new file
        (read-only, no permission); the message names the path and the cause.
    """
    p = Path(path)
    if str(path) == "":
        raise FileWriteError(f"{what}: the path is empty; give a file or folder name", path=p)
    if folder and p.exists() and not p.is_dir():
        raise FileWriteError(f"{what} {str(p)!r} is a file, not a folder", path=p)
    if not folder and p.is_dir():
        raise FileWriteError(f"{what} {str(p)!r} is a directory; give a file name", path=p)
    if not folder and p.exists() and not os.access(p, os.W_OK):
        raise FileWriteError(f"{what} {str(p)!r} exists and is not writable", path=p)
    probe = p if folder else p.parent
    while not probe.exists():
        if probe.is_symlink():  # a dangling link
            raise FileWriteError(f"{what} {str(p)!r}: {str(probe)!r} is a broken link", path=p)
        probe = probe.parent
    if not probe.is_dir():
        raise FileWriteError(
            f"{what} {str(p)!r} cannot be created: {str(probe)!r} is a file, not a folder",
            path=p,
        )
    try:
        with tempfile.TemporaryFile(dir=probe):
            pass
    except OSError as exc:
        raise FileWriteError(
            f"{what} {str(p)!r} cannot be written: folder {str(probe)!r} refuses new files "
            f"({_cause(exc)})",
            path=p,
        ) from None
    return p


__all__ = [
    "FileWriteError",
    "atomic_open",
    "check_output",
    "write_bytes",
    "write_text",
    "write_with",
]

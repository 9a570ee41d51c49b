"""Stage the headers the C++ build reads into a folder of the build tree, once per version.

The headers of Pinocchio, Eigen and Boost (a ``cmeel.prefix/include`` of the ``pin`` wheel)
and of pybind11 live, during ``pip install``, in a new temporary build environment each time:
new paths and new file times, so a compiler command line or a dependency check that named
them would rebuild everything on every install. This copies them (hard links where the file
system allows, else copies that keep the file times) into ``DEST/include`` and leaves that
folder alone while the fingerprint of the headers (the contents of their version files) is
unchanged: a second install of the same tree compiles nothing that did not change.

Usage: ``python stage_headers.py DEST CMEEL_INCLUDE PYBIND11_INCLUDE`` (either may be an
empty string: not staged); prints ``DEST/include``. Standard library only (it runs in the
build environment).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
from pathlib import Path

#: The version-bearing file of each staged tree (relative to its include root).
_VERSION_FILES = {
    "pinocchio": "pinocchio/config.hpp",
    "eigen3": "eigen3/Eigen/src/Core/util/Macros.h",
    "boost": "boost/version.hpp",
    "pybind11": "pybind11/detail/common.h",
}


def _fingerprint(sources: dict[str, Path]) -> str:
    digest = hashlib.sha256()
    for name, root in sorted(sources.items()):
        digest.update(name.encode())
        digest.update((root / _VERSION_FILES[name]).read_bytes())
    return digest.hexdigest()


def _link_or_copy(src: str, dst: str) -> None:
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def stage(dest: Path, cmeel_include: Path | None, pybind11_include: Path | None) -> Path:
    """Stage the trees under ``dest/include`` unless the same versions are there already."""
    sources: dict[str, Path] = {}
    if cmeel_include is not None:
        sources.update({name: cmeel_include for name in ("pinocchio", "eigen3", "boost")})
    if pybind11_include is not None:
        sources["pybind11"] = pybind11_include
    target = dest / "include"
    stamp = dest / "fingerprint"
    fingerprint = _fingerprint(sources)
    if stamp.is_file() and stamp.read_text() == fingerprint and target.is_dir():
        return target
    staging = dest / "include.new"
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    for name, root in sources.items():
        shutil.copytree(root / name, staging / name, copy_function=_link_or_copy, symlinks=True)
    shutil.rmtree(target, ignore_errors=True)
    staging.rename(target)
    stamp.write_text(fingerprint)
    return target


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    cmeel, pybind11 = (Path(arg) if arg else None for arg in sys.argv[2:])
    print(stage(Path(sys.argv[1]), cmeel, pybind11))

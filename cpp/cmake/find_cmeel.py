"""Print the include folders of every complete ``cmeel.prefix`` this Python can see, one a line.

The ``pin`` wheel (with its dependency ``cmeel-boost``) puts Pinocchio's and Boost's headers
in ``site-packages/cmeel.prefix/include``; Eigen's come from ``cmeel-eigen``, a dependency
of flexjoint itself (``pin`` does not install Eigen's headers). Looked at: every
``sys.path`` entry (the build environment of ``pip install``) and then the site-packages of
the environment being installed into (``sysconfig``; pip's isolated build hides it from
``sys.path``), so a reinstall into an environment that has ``pin`` already finds its
headers. A folder counts only if it holds all three (``HEADERS``): a ``pin`` without
``cmeel-eigen`` (an environment made before flexjoint asked for it) is passed over, not
taken and then refused. Standard library only; cmake/FlexjointCore.cmake takes the first.
"""

from __future__ import annotations

import sys
import sysconfig
from pathlib import Path

#: What an include folder must hold to build the kernels.
HEADERS = ("pinocchio/config.hpp", "eigen3/Eigen/Core", "boost/version.hpp")


def complete(root: Path) -> bool:
    """Whether ``root`` holds Pinocchio's, Eigen's and Boost's headers."""
    return all((root / header).is_file() for header in HEADERS)


def roots(entries: list[str] | None = None) -> list[Path]:
    """Complete ``cmeel.prefix/include`` folders, in order of preference.

    ``entries`` defaults to ``sys.path`` followed by this environment's site-packages.
    """
    if entries is None:
        paths = sysconfig.get_paths()
        entries = [*sys.path, paths["purelib"], paths["platlib"]]
    found: list[Path] = []
    for entry in entries:
        path = Path(entry or ".").resolve()
        for parent in (path, *path.parents):
            if parent.name == "cmeel.prefix":
                found.append(parent / "include")
                break
        found.append(path / "cmeel.prefix" / "include")
    return [root for root in dict.fromkeys(found) if complete(root)]


if __name__ == "__main__":
    print("\n".join(str(root) for root in roots()))

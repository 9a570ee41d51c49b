"""Print the include folders of every ``cmeel.prefix`` this Python can see, one a line.

The ``pin`` wheel puts Pinocchio's, Eigen's and Boost's headers in
``site-packages/cmeel.prefix/include``. Looked at: every ``sys.path`` entry (the build
environment of ``pip install``) and then the site-packages of the environment being
installed into (``sysconfig``; pip's isolated build hides it from ``sys.path``), so a
reinstall into an environment that has ``pin`` already finds its headers. Standard library
only; cmake/FlexjointCore.cmake takes the first that holds ``pinocchio/config.hpp``.
"""

from __future__ import annotations

import sys
import sysconfig
from pathlib import Path


def roots() -> list[Path]:
    """Candidate ``cmeel.prefix/include`` folders, in order of preference."""
    found: list[Path] = []
    entries = [*sys.path, sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]]
    for entry in entries:
        path = Path(entry or ".").resolve()
        for parent in (path, *path.parents):
            if parent.name == "cmeel.prefix":
                found.append(parent / "include")
                break
        found.append(path / "cmeel.prefix" / "include")
    return [root for root in dict.fromkeys(found) if (root / "pinocchio" / "config.hpp").is_file()]


if __name__ == "__main__":
    print("\n".join(str(root) for root in roots()))

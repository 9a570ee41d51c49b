"""Build flexjoint/_native_*.so into the source tree, for running a checkout without installing.

The developer's command (what ``python setup.py build_ext --inplace`` was)::

    python cpp/build_inplace.py            # or: python cpp/build_inplace.py --jobs 2

It configures the modules' CMake project (cpp/bindings/CMakeLists.txt) in ``build/inplace``
for the Python that runs it (which needs ``pybind11``, ``pin`` and ``cmeel-eigen``
installed), writing the modules into ``flexjoint/``, then builds on all cores (Ninja if it is
on the path). The build folder persists: a rebuild compiles only what changed. Equivalent by
hand::

    cmake -S cpp/bindings -B build/inplace -G Ninja -DPython_EXECUTABLE=$(which python) \
        -DFLEXJOINT_OUTPUT_DIR=$PWD/flexjoint
    cmake --build build/inplace
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    """Configure and build; the exit code of the first step that fails, else 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", "-j", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--build-dir", type=Path, default=ROOT / "build" / "inplace")
    args = parser.parse_args(argv)
    configure = ["cmake", "-S", str(ROOT / "cpp" / "bindings"), "-B", str(args.build_dir)]
    if shutil.which("ninja") and not (args.build_dir / "CMakeCache.txt").exists():
        configure += ["-G", "Ninja"]
    configure += [
        f"-DPython_EXECUTABLE={sys.executable}",
        f"-DFLEXJOINT_OUTPUT_DIR={ROOT / 'flexjoint'}",
    ]
    for command in (configure, ["cmake", "--build", str(args.build_dir), "-j", str(args.jobs)]):
        code = subprocess.call(command)
        if code:
            return code
    return 0


if __name__ == "__main__":
    sys.exit(main())

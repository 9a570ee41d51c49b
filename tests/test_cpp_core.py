"""The C++ core (cpp/) builds and passes its unit tests without Python, under CTest.

The same commands as by hand (README, cpp/CMakeLists.txt)::

    cmake -S cpp -B build/cpp && cmake --build build/cpp -j 2 && ctest --test-dir build/cpp

with this interpreter's ``pin`` headers. ``cmake`` comes with the test extra (the ``cmake``
package); its absence is a failure, not a skip.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _tool(name: str) -> str | None:
    """``name`` on PATH or beside this interpreter (a venv's bin/, not always on PATH)."""
    beside = Path(sys.executable).parent / name
    return str(beside) if beside.is_file() else shutil.which(name)


def _run(command: list[str]) -> str:
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=1800)
    if done.returncode:
        shown = " ".join(command)
        pytest.fail(f"{shown} failed ({done.returncode}):\n{done.stdout}\n{done.stderr}")
    return done.stdout


@pytest.mark.slow  # a C++ build: minutes of compiler time on a fresh clone
def test_cpp_core_builds_and_its_unit_tests_pass_under_ctest() -> None:
    cmake, ctest = _tool("cmake"), _tool("ctest")
    if cmake is None or ctest is None:
        pytest.fail("cmake/ctest not found: pip install -e '.[test]' installs the cmake package")
    build = ROOT / "build" / "cpp"
    configure = [cmake, "-S", "cpp", "-B", str(build), f"-DPython_EXECUTABLE={sys.executable}"]
    ninja = _tool("ninja")
    if ninja and not (build / "CMakeCache.txt").exists():
        configure += ["-G", "Ninja", f"-DCMAKE_MAKE_PROGRAM={ninja}"]
    _run(configure)
    _run([cmake, "--build", str(build), "-j", str(os.cpu_count() or 2)])
    out = _run([ctest, "--test-dir", str(build), "--output-on-failure"])
    assert "100% tests passed" in out, out
    for name in ("test_sensors", "test_friction", "test_small_cholesky", "test_system"):
        assert name in out, out

"""The build of the compiled modules (CMakeLists.txt) stays optional.

Without a C++ compiler the CMake project configures to nothing, so ``pip install`` still
succeeds and flexjoint runs on its Python backend (the run-time side of that path is
tests/test_native_seam.py::test_without_the_kernels_python_imports_and_falls_back).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _tool(name: str) -> str | None:
    """``name`` beside this interpreter (a venv's bin/, not always on PATH) or on PATH."""
    beside = Path(sys.executable).parent / name
    return str(beside) if beside.is_file() else shutil.which(name)


def test_without_a_compiler_the_build_configures_to_nothing(tmp_path) -> None:
    cmake = _tool("cmake")
    if cmake is None:
        pytest.fail("cmake not found: pip install -e '.[test]' installs the cmake package")
    env = {"PATH": "/nonexistent", "CXX": str(tmp_path / "no-such-c++")}
    done = subprocess.run(
        [
            cmake,
            "-S",
            str(ROOT),
            "-B",
            str(tmp_path / "build"),
            "-G",
            "Unix Makefiles",
            f"-DPython_EXECUTABLE={sys.executable}",
            "-DCMAKE_MAKE_PROGRAM=/nonexistent/make",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "no C++ compiler found" in done.stderr and "Python backend" in done.stderr
    installed = (tmp_path / "build" / "cmake_install.cmake").read_text()
    assert "_native_kernels" not in installed and "_native_sensors" not in installed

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


def _load(name: str):
    """A module of cpp/cmake/ (they run in pip's build environment, outside the package)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, ROOT / "cpp" / "cmake" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _prefix(site: Path, headers: tuple[str, ...]) -> Path:
    include = site / "cmeel.prefix" / "include"
    for header in headers:
        (include / header).parent.mkdir(parents=True, exist_ok=True)
        (include / header).write_text("// stand-in\n")
    return include


def test_the_header_search_passes_over_a_pin_without_eigen(tmp_path) -> None:
    # The reinstall bug: the environment being installed into had pin (Pinocchio, Boost)
    # but no Eigen headers, was taken first, and the kernels were silently not built.
    find_cmeel = _load("find_cmeel")
    partial = _prefix(tmp_path / "target", ("pinocchio/config.hpp", "boost/version.hpp"))
    whole = _prefix(tmp_path / "build-env", find_cmeel.HEADERS)
    entries = [str(tmp_path / "target"), str(tmp_path / "build-env")]
    assert find_cmeel.roots(entries) == [whole.resolve()]
    assert find_cmeel.complete(whole) and not find_cmeel.complete(partial)
    # a sys.path entry inside a cmeel.prefix (its lib/python3.11/site-packages) counts too
    inner = tmp_path / "build-env" / "cmeel.prefix" / "lib" / "python3.11" / "site-packages"
    inner.mkdir(parents=True)
    assert find_cmeel.roots([str(inner)]) == [whole.resolve()]
    assert find_cmeel.roots([str(tmp_path / "target")]) == []


def _constants(name: str) -> dict[str, object]:
    """The literal module-level constants of cpp/cmake/NAME.py, read without importing it
    (the backend imports scikit-build-core, which only pip's build environment has)."""
    import ast

    tree = ast.parse((ROOT / "cpp" / "cmake" / f"{name}.py").read_text())
    found: dict[str, object] = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1:
            target = node.targets[0]
            if isinstance(target, ast.Name):
                try:
                    found[target.id] = ast.literal_eval(node.value)
                except ValueError:
                    pass
    return found


def test_the_backend_leaves_pin_out_only_when_the_build_will_find_the_headers() -> None:
    import ast

    backend = _constants("flexjoint_build")
    assert {"pin>=3.0", "cmeel-eigen>=3.4"} <= set(backend["HEADER_REQUIREMENTS"])
    # the backend asks the build's own search (find_cmeel.roots), so the two cannot disagree
    tree = ast.parse((ROOT / "cpp" / "cmake" / "flexjoint_build.py").read_text())
    imports = {
        (node.module, alias.name)
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom)
        for alias in node.names
    }
    assert ("find_cmeel", "roots") in imports
    (check,) = [
        node
        for node in tree.body
        if isinstance(node, ast.FunctionDef) and node.name == "target_has_headers"
    ]
    assert any(
        isinstance(call, ast.Call) and getattr(call.func, "id", None) == "roots"
        for call in ast.walk(check)
    )
    # the project depends on cmeel-eigen, so an installed flexjoint leaves a complete folder
    pyproject = (ROOT / "pyproject.toml").read_text()
    assert '"cmeel-eigen>=3.4"' in pyproject.split("[project.optional-dependencies]")[0]


def _run(command: list[str], env: dict[str, str]) -> str:
    done = subprocess.run(command, capture_output=True, text=True, env=env, timeout=900)
    assert done.returncode == 0, " ".join(command) + "\n" + done.stdout + done.stderr
    return done.stdout + done.stderr


@pytest.mark.slow
def test_a_reinstall_keeps_the_compiled_objects(tmp_path) -> None:
    # What `pip install -e .` does each time: scikit-build-core configures the top-level
    # project in the persistent build folder, but first deletes its CMakeCache.txt and
    # CMakeFiles/ because pip gave it a new temporary environment. The modules' objects live
    # in the external project's folder, so they survive that and nothing recompiles. The
    # kernels are left out here (no Pinocchio headers given: a ~15 s build, the sensors).
    import os

    cmake = _tool("cmake")
    if cmake is None:
        pytest.fail("cmake not found: pip install -e '.[test]' installs the cmake package")
    pytest.importorskip("pybind11", reason="pip install -e '.[test]' installs pybind11")
    build = tmp_path / "build"
    env = {**os.environ, "FLEXJOINT_CMEEL_INCLUDE": str(tmp_path / "no-headers-here")}
    configure = [cmake, "-S", str(ROOT), "-B", str(build), f"-DPython_EXECUTABLE={sys.executable}"]
    if shutil.which("ninja"):
        configure += ["-G", "Ninja"]
    _run(configure, env)
    first = _run([cmake, "--build", str(build)], env)
    assert "Pinocchio/Eigen headers not found" in first
    modules = build / "modules"
    (sensors,) = (modules / "out").glob("_native_sensors*.so")
    assert not list((modules / "out").glob("_native_kernels*"))
    objects = sorted((modules / "build").rglob("*.o"))
    assert objects, "the external project compiled nothing"
    stamps = {path: path.stat().st_mtime_ns for path in [sensors, *objects]}

    (build / "CMakeCache.txt").unlink()
    shutil.rmtree(build / "CMakeFiles")
    _run(configure, env)
    _run([cmake, "--build", str(build)], env)
    assert {path: path.stat().st_mtime_ns for path in stamps} == stamps

    installed = tmp_path / "installed"
    _run([cmake, "--install", str(build), "--prefix", str(installed)], env)
    assert [p.name for p in (installed / "flexjoint").iterdir()] == [sensors.name]

"""Build the optional compiled kernels (``flexjoint._native_*``) against Pinocchio's headers.

Everything else is in ``pyproject.toml``. The kernels are header-only users of
Pinocchio (no link to its libraries): they rebuild the link model from plain
arrays, so the ``pin`` used at build time need not be the one used at run time.
If no compiler or headers are found the build is skipped (``optional=True``)
and flexjoint runs on its Python path; ``flexjoint.native.available()`` says why.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from setuptools import Extension, setup


def _cmeel_include() -> list[str]:
    """Include folders of the cmeel prefix that holds Pinocchio, Boost and Eigen."""
    env = os.environ.get("FLEXJOINT_CMEEL_INCLUDE")
    roots = [Path(env)] if env else []
    for entry in sys.path:
        path = Path(entry)
        for parent in (path, *path.parents):
            if parent.name == "cmeel.prefix":
                roots.append(parent / "include")
                break
        roots.append(path / "cmeel.prefix" / "include")
    for root in roots:
        if (root / "pinocchio" / "config.hpp").exists() and (root / "eigen3").is_dir():
            return [str(root), str(root / "eigen3")]
    return []


def _extensions() -> list[Extension]:
    try:
        import pybind11
    except ImportError:  # pragma: no cover - build requirement
        return []
    # The sensor pipeline needs no Pinocchio and no Eigen; no fused multiply-add, so that it
    # gives the bits of its Python reference (flexjoint/sensors/pipeline.py).
    sensors = Extension(
        "flexjoint._native_sensors",
        ["cpp/bindings/sensors.cpp"],
        include_dirs=[pybind11.get_include(), "cpp/include/flexjoint", "cpp/bindings"],
        extra_compile_args=["-std=c++17", "-O2", "-g0", "-fvisibility=hidden", "-ffp-contract=off"],
        extra_link_args=["-s"],
        language="c++",
        optional=True,
        depends=["cpp/include/flexjoint/sensors.hpp"],
    )
    include = _cmeel_include()
    if not include:
        print("flexjoint: Pinocchio/Eigen headers not found; building without native kernels")
        return [sensors]
    common = dict(
        include_dirs=[pybind11.get_include(), *include, "cpp/include/flexjoint", "cpp/bindings"],
        define_macros=[
            ("BOOST_MPL_LIMIT_LIST_SIZE", "30"),
            ("BOOST_MPL_LIMIT_VECTOR_SIZE", "30"),
            ("BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", None),
            ("BOOST_FUSION_INVOKE_MAX_ARITY", "12"),
            ("NDEBUG", None),
        ],
        # no fused multiply-add: the sensor pipeline the whole-run loop runs (sensors.hpp) must
        # give the bits of its Python reference, as in flexjoint._native_sensors
        extra_compile_args=[
            "-std=c++17",
            "-O3",
            "-g0",
            "-fvisibility=hidden",
            "-w",
            "-ffp-contract=off",
        ],
        extra_link_args=["-s"],
        language="c++",
        optional=True,
        depends=[
            "cpp/include/flexjoint/system.hpp",
            "cpp/bindings/bind_system.hpp",
            "cpp/include/flexjoint/control_laws.hpp",
            "cpp/include/flexjoint/description.hpp",
            "cpp/bindings/py_arrays.hpp",
            "cpp/include/flexjoint/friction.hpp",
            "cpp/bindings/plant.hpp",
            "cpp/bindings/control.hpp",
            "cpp/bindings/run.hpp",
            "cpp/include/flexjoint/sensors.hpp",
            "cpp/include/flexjoint/small_cholesky.hpp",
        ],
    )
    # One module, one translation unit: the plant, the controller step and the whole-run loop
    # share the Pinocchio template instances of system.hpp, so this compiles in about the time
    # of one of them (three modules took 80-90 s each on one core).
    kernels = Extension("flexjoint._native_kernels", ["cpp/bindings/kernels.cpp"], **common)
    return [
        kernels,
        sensors,
    ]


setup(ext_modules=_extensions(), options={"build_ext": {"parallel": 2}})

"""flexjoint's build backend: scikit-build-core, asking for ``pin`` only when it is needed.

The compiled kernels need the headers of Pinocchio and Boost, which the ``pin`` wheel and its
``cmeel-boost`` ship (``cmeel.prefix/include``, about 200 MB), and Eigen's, which ``pin``
does not install and flexjoint therefore depends on (``cmeel-eigen``). A first install into
a fresh environment gets them in pip's temporary build environment. Once they are in the
environment being installed into (the second ``pip install -e .`` of the README's
commands), they are used from there (cmake/find_cmeel.py) and ``pin`` is not installed into
the build environment again: that and the modules' build folder, which persists
(CMakeLists.txt), make a reinstall cost seconds. Everything else is scikit-build-core's
(PEP 517 hooks re-exported unchanged).
"""

from __future__ import annotations

import sysconfig
from typing import Any

# cpp/cmake is the backend's path (pyproject.toml's backend-path): the build's header search
from find_cmeel import roots
from scikit_build_core import build as _build
from scikit_build_core.build import (  # noqa: F401 - the PEP 517 hooks pip calls
    build_editable,
    build_sdist,
    build_wheel,
    get_requires_for_build_sdist,
    prepare_metadata_for_build_editable,
    prepare_metadata_for_build_wheel,
)

#: What the build environment needs for the headers when the target has none.
HEADER_REQUIREMENTS = ["pin>=3.0", "cmeel-eigen>=3.4"]


def target_has_headers() -> bool:
    """Whether the environment being installed into holds all the headers the kernels read.

    cmake/find_cmeel.py's own test (Pinocchio, Eigen and Boost in one folder) on that
    environment's site-packages, so that ``pin`` is left out of the build environment only
    when the build will find them.
    """
    paths = sysconfig.get_paths()
    return bool(roots([paths["purelib"], paths["platlib"]]))


def _headers() -> list[str]:
    return [] if target_has_headers() else list(HEADER_REQUIREMENTS)


def get_requires_for_build_wheel(config_settings: dict[str, Any] | None = None) -> list[str]:
    """scikit-build-core's requirements, plus ``pin`` if the target lacks its headers."""
    return [*_build.get_requires_for_build_wheel(config_settings), *_headers()]


def get_requires_for_build_editable(config_settings: dict[str, Any] | None = None) -> list[str]:
    """scikit-build-core's requirements, plus ``pin`` if the target lacks its headers."""
    return [*_build.get_requires_for_build_editable(config_settings), *_headers()]

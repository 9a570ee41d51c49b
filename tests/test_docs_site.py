"""The documentation site: ``mkdocs build --strict`` passes, and its role rewriting holds.

The site (mkdocs.yml) is docs/*.md plus an API reference that mkdocstrings builds from
the docstrings; docs/hooks/roles.py turns the docstrings' Sphinx roles into links.
"""

from __future__ import annotations

import importlib.util
import logging
import os
import subprocess
import sys
from pathlib import Path

import griffe
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _roles_module():
    spec = importlib.util.spec_from_file_location("site_roles", ROOT / "docs/hooks/roles.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow  # a whole mkdocs build in a child process
def test_mkdocs_build_strict_passes(tmp_path: Path) -> None:
    out = tmp_path / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}  # Material's banner, not a warning
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(out)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, f"mkdocs build --strict failed:\n{done.stdout}\n{done.stderr}"
    # one API page per layer package (and the tools), generated from the code
    for name in ("flexjoint", "flexjoint.model", "flexjoint.plant", "flexjoint.cli"):
        assert (out / "api" / name / "index.html").is_file(), name
    assert (out / "index.html").read_text(encoding="utf-8").count("Two commands") >= 1
    # a role of a docstring became a link: flexjoint.plant's docstring names Plant
    plant = (out / "api" / "flexjoint.plant" / "index.html").read_text(encoding="utf-8")
    assert 'href="#flexjoint.plant.plant.Plant"' in plant
    assert ":class:`" not in plant
    # a code span of a page that names a flexjoint object links its API entry
    equations = (out / "equations" / "index.html").read_text(encoding="utf-8")
    assert 'href="../api/flexjoint.plant/#flexjoint.plant.plant.Plant.link_dynamics"' in equations


@pytest.fixture(scope="module")
def package(tmp_path_factory: pytest.TempPathFactory) -> griffe.Module:
    roles = _roles_module()
    root = tmp_path_factory.mktemp("src")
    pkg = root / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text(
        '"""Top: :mod:`.sub`, :class:`~pkg.sub.thing.Thing`, :func:`two`."""\n'
        "from pkg.sub.thing import Thing\n"
        "from pkg.sub.thing import two\n"
        '__all__ = ["Thing", "two"]\n'
    )
    (pkg / "sub" / "__init__.py").write_text('"""Sub."""\n')
    (pkg / "sub" / "thing.py").write_text(
        '"""Things: :class:`Thing`, :meth:`Thing.one`, :class:`pin.Model`, :mod:`ast`."""\n'
        "import pinocchio as pin\n"
        "#: How many.\n"
        "COUNT = 3\n"
        "class Thing:\n"
        '    """A thing; see :meth:`one`, :data:`COUNT`, :attr:`size` and :class:`Nope`."""\n'
        "    size = 1\n"
        "    def one(self):\n"
        '        """One :class:`~.sub` and :func:`!two`."""\n'
        "def two():\n"
        '    """Two: :func:`_hidden`."""\n'
        "def _hidden():\n"
        '    """Hidden."""\n'
    )
    loaded = griffe.load(
        "pkg",
        search_paths=[root],
        extensions=griffe.load_extensions(roles.SphinxRoles),
        docstring_parser="numpy",
    )
    assert isinstance(loaded, griffe.Module)
    return loaded


def test_roles_become_links_or_code(package: griffe.Module) -> None:
    thing = package["sub.thing"]
    assert package.docstring.value == (
        "Top: [`sub`][pkg.sub], [`Thing`][pkg.sub.thing.Thing], [`two()`][pkg.sub.thing.two]."
    )
    # names in scope; outside the package (an import, a module): code text, no link
    assert thing.docstring.value == (
        "Things: [`Thing`][pkg.sub.thing.Thing], [`Thing.one()`][pkg.sub.thing.Thing.one], "
        "`pin.Model`, `ast`."
    )
    # the class's own member; a #: comment made a docstring, so COUNT is linked; an
    # undocumented attribute links its class; ~ keeps the last part, ! no link
    cls = thing["Thing"]
    assert thing["COUNT"].docstring.value == "How many."
    assert cls.docstring.value.startswith(
        "A thing; see [`one()`][pkg.sub.thing.Thing.one], [`COUNT`][pkg.sub.thing.COUNT], "
        "[`size`][pkg.sub.thing.Thing] and `Nope`."
    )
    assert cls["one"].docstring.value == "One [`sub`][pkg.sub] and `two()`."
    # a private function is not rendered: the link goes to its module
    assert thing["two"].docstring.value == "Two: [`_hidden()`][pkg.sub.thing]."


def test_a_role_that_names_nothing_is_a_warning(package: griffe.Module, caplog) -> None:
    roles = _roles_module()
    with caplog.at_level(logging.WARNING):
        text = roles.rewrite(package, "See :class:`Missing` and :class:`DeprecationWarning`.")
    assert text == "See `Missing` and `DeprecationWarning`."
    assert "names nothing in pkg" in caplog.text
    assert "Missing" in caplog.text and "DeprecationWarning" not in caplog.text

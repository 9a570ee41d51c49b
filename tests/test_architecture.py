"""The package's import graph: no circles, and the core never reaches the tools.

The graph is read from the source with :mod:`ast` (nothing is imported): every
``import`` and ``from ... import`` of a flexjoint module, at module level and
inside functions and classes, except under ``if TYPE_CHECKING:``. An edge goes to
the module named (``from .x import y`` -> ``x``, or ``x.y`` when ``y`` is a
submodule), not to the packages above it.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "flexjoint"

#: Tools (the command line, benchmarking, the viewer, figures): they may import the core;
#: the core never imports them, not even through another module.
TOOLS = (
    "flexjoint.cli",
    "flexjoint.benchmarking",
    "flexjoint.bench",
    "flexjoint.viewer",
    "flexjoint.plots",
    "flexjoint.sweeps",
    "flexjoint.ros",
)

Graph = dict[str, set[str]]


def module_names(root: Path) -> dict[str, Path]:
    """Dotted module name -> file, for every .py file under the package folder ``root``."""
    names = {}
    for path in sorted(root.rglob("*.py")):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        names[".".join(parts)] = path
    return names


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(node: ast.AST) -> Iterator[ast.Import | ast.ImportFrom]:
    """Every import statement under ``node``, skipping the bodies of ``if TYPE_CHECKING:``."""
    for child in ast.iter_child_nodes(node):
        if isinstance(child, ast.If) and _is_type_checking(child.test):
            for alternative in child.orelse:
                yield from _imports_in(alternative)
            continue
        yield from _imports_in(child)


def _imports_in(node: ast.AST) -> Iterator[ast.Import | ast.ImportFrom]:
    if isinstance(node, ast.Import | ast.ImportFrom):
        yield node
    yield from _imports(node)


def import_graph(root: Path) -> Graph:
    """Module -> the package's modules it imports (see the module docstring)."""
    modules = module_names(root)
    graph: Graph = {name: set() for name in modules}
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        here = name.split(".") if is_package else name.split(".")[:-1]
        for node in _imports(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            else:
                if node.level:
                    base = here[: len(here) - node.level + 1]
                    base_name = ".".join(base + ([node.module] if node.module else []))
                else:
                    base_name = node.module or ""
                targets = [
                    f"{base_name}.{alias.name}"
                    if f"{base_name}.{alias.name}" in modules
                    else base_name
                    for alias in node.names
                ]
            graph[name].update(t for t in targets if t in modules and t != name)
    return graph


def cycles(graph: Graph) -> list[list[str]]:
    """One circle (a list of modules, first == last) per strongly connected component."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                components.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return [_circle_through(graph, set(c), c[0]) for c in components]


def _circle_through(graph: Graph, members: set[str], start: str) -> list[str]:
    """A shortest path start -> ... -> start inside one strongly connected component."""
    paths = {start: [start]}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v] & members):
                if w == start:
                    return [*paths[v], start]
                if w not in paths:
                    paths[w] = [*paths[v], w]
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"{start} is not on a circle")  # pragma: no cover


def reachable(graph: Graph, start: str) -> dict[str, list[str]]:
    """Every module ``start`` imports, directly or not, with one import chain to it."""
    chains = {start: [start]}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v]):
                if w not in chains:
                    chains[w] = [*chains[v], w]
                    nxt.append(w)
        frontier = nxt
    del chains[start]
    return chains


def is_tool(name: str) -> bool:
    return any(name == t or name.startswith(t + ".") for t in TOOLS)


@pytest.fixture(scope="module")
def graph() -> Graph:
    return import_graph(PACKAGE)


# ----------------------------------------------------------- the reader itself
def test_the_reader_counts_imports_in_functions_but_not_type_checking(tmp_path) -> None:
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from .a import A\n")
    (pkg / "a.py").write_text(
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n    from .c import C\nelse:\n    import pkg.d\n"
        "class A:\n    def f(self):\n        from .sub import b\n        return b\n"
    )
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text("def g():\n    from ..a import A\n    return A\n")
    (pkg / "c.py").write_text("import pkg.a\n")
    (pkg / "d.py").write_text("from . import c\n")
    g = import_graph(pkg)
    assert g == {
        "pkg": {"pkg.a"},
        "pkg.a": {"pkg.d", "pkg.sub.b"},  # TYPE_CHECKING's body skipped, its else counted
        "pkg.sub": set(),
        "pkg.sub.b": {"pkg.a"},  # relative import inside a function
        "pkg.c": {"pkg.a"},
        "pkg.d": {"pkg.c"},
    }
    # one strongly connected component {a, c, d, sub.b}: its shortest circle through pkg.a
    assert cycles(g) == [["pkg.a", "pkg.sub.b", "pkg.a"]]
    assert cycles({"x": {"y"}, "y": set()}) == []


def test_the_graph_of_flexjoint_is_read(graph: Graph) -> None:
    # a few imports that are certainly there: the reader sees the real package
    assert "flexjoint.native" in graph["flexjoint.plant"]
    assert "flexjoint.sources" in graph["flexjoint.robot"]
    assert "flexjoint.robot" in graph["flexjoint.loading"]
    assert "flexjoint.simulation" in graph["flexjoint"]
    assert len(graph) > 30


# ------------------------------------------------------------------ the rules
def test_no_import_circles(graph: Graph) -> None:
    found = cycles(graph)
    assert not found, "import circles:\n" + "\n".join(" -> ".join(c) for c in found)


def test_the_core_never_imports_the_tools(graph: Graph) -> None:
    core = [name for name in graph if not is_tool(name)]
    assert {"flexjoint.plant", "flexjoint.simulation"} <= set(core)
    bad = []
    for name in core:
        for target, chain in reachable(graph, name).items():
            if is_tool(target):
                bad.append(" -> ".join(chain))
    assert not bad, "core modules that reach a tool:\n" + "\n".join(sorted(bad))

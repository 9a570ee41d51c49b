"""The package's import graph: the layers, no circles, and the core never reaches the tools.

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

#: The layers of docs/architecture.md, bottom first: a module imports only modules of its
#: own layer or of the layers below it. Each entry is a module or a package of flexjoint.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("flexjoint._version", "flexjoint.exceptions", "flexjoint.files", "flexjoint.resources"),
    ("flexjoint.native",),  # the Python side of the Python/C++ seam
    ("flexjoint.model",),  # pin.Model + drives
    ("flexjoint.system",),  # the robot under its constraints
    ("flexjoint.plant", "flexjoint.sensors"),  # the truth and what sensors read of it
    ("flexjoint.estimation",),  # readings -> A1 signals, with the controller's model
    ("flexjoint.controllers",),  # stages, composed controllers, references, tuning
    ("flexjoint.taskspace",),  # references from tool paths on the surface
    ("flexjoint.loop",),  # the closed loop and its run log
    ("flexjoint.analysis",),  # verdicts, metrics, figures
    ("flexjoint.scenarios",),  # named setups
    (
        "flexjoint.cli",
        "flexjoint.benchmarking",
        "flexjoint.viewer",
        "flexjoint.sweeps",
        "flexjoint.ros",
    ),  # the tools
)

#: The package's own ``__init__``: the public facade, above every layer.
FACADE = "flexjoint"

#: Tools (the command line, benchmarking, the viewer, sweeps, ROS 2): they may import the
#: core; the core never imports them, not even through another module.
TOOLS = LAYERS[-1]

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


def layer_of(name: str, layers: tuple[tuple[str, ...], ...] = LAYERS) -> int:
    """The index of the layer that holds module ``name`` (-1: none does)."""
    for index, members in enumerate(layers):
        if any(name == m or name.startswith(m + ".") for m in members):
            return index
    return -1


def climbs(graph: Graph, layers: tuple[tuple[str, ...], ...] = LAYERS) -> list[str]:
    """Every import ``a -> b`` whose target sits in a higher layer than its source."""
    return sorted(
        f"{a} (layer {layer_of(a, layers)}) -> {b} (layer {layer_of(b, layers)})"
        for a, targets in graph.items()
        if a != FACADE
        for b in targets
        if layer_of(b, layers) > layer_of(a, layers)
    )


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


def test_a_climbing_import_is_found() -> None:
    layers = (("p.low",), ("p.high",))
    assert climbs({"p.low.a": {"p.high.b"}, "p.high.b": set()}, layers) == [
        "p.low.a (layer 0) -> p.high.b (layer 1)"
    ]
    assert climbs({"p.high.b": {"p.low.a"}, "p.low.a": set()}, layers) == []
    assert layer_of("p.lower", layers) == -1  # a prefix of a name is not its package


def test_the_graph_of_flexjoint_is_read(graph: Graph) -> None:
    # a few imports that are certainly there: the reader sees the real package
    assert "flexjoint.native" in graph["flexjoint.plant.plant"]
    assert "flexjoint.model.sources" in graph["flexjoint.model.robot"]
    assert "flexjoint.model.robot" in graph["flexjoint.model.loading"]
    assert "flexjoint.loop.simulation" in graph["flexjoint"]
    assert len(graph) > 30


# ------------------------------------------------------------------ the rules
def test_no_import_circles(graph: Graph) -> None:
    found = cycles(graph)
    assert not found, "import circles:\n" + "\n".join(" -> ".join(c) for c in found)


def test_the_core_never_imports_the_tools(graph: Graph) -> None:
    core = [name for name in graph if not is_tool(name)]
    assert {"flexjoint.plant.plant", "flexjoint.loop.simulation"} <= set(core)
    bad = []
    for name in core:
        for target, chain in reachable(graph, name).items():
            if is_tool(target):
                bad.append(" -> ".join(chain))
    assert not bad, "core modules that reach a tool:\n" + "\n".join(sorted(bad))


def test_every_module_sits_in_one_layer(graph: Graph) -> None:
    homeless = sorted(name for name in graph if name != FACADE and layer_of(name) < 0)
    assert not homeless, f"modules in no layer of LAYERS (add them or move them): {homeless}"
    for index, members in enumerate(LAYERS):
        for member in members:
            assert member in graph, f"layer {index} names {member}, which does not exist"


def test_no_import_climbs_the_layers(graph: Graph) -> None:
    found = climbs(graph)
    assert not found, "imports that climb the layers of LAYERS:\n" + "\n".join(found)


def test_the_top_of_the_package_holds_only_the_base() -> None:
    # the layers are folders: the top of flexjoint/ holds the facade, the base layer's
    # modules and the command line's entry point, nothing else
    top = {p.stem for p in PACKAGE.glob("*.py")} - {"__init__"}
    allowed = {m.split(".")[1] for m in LAYERS[0]} | {"cli"}
    assert top <= allowed, f"loose modules at the top of flexjoint/: {sorted(top - allowed)}"


# ------------------------------------------------- no private access across modules
def private_reads(root: Path) -> list[str]:
    """``file:line: expression`` of every use of another object's private attribute.

    Read with :mod:`ast`: an attribute ``x._name`` (read, written or deleted) where ``x`` is
    not ``self`` or ``cls``, ``_name`` is no dunder and ``x`` is not a private name of the
    module itself (a module's own ``_CACHE.get`` is its business); and ``from m import
    _name`` of a private name of another module (a package's private submodule, e.g.
    ``from flexjoint.viewer import _geometry`` inside ``flexjoint.viewer``, is its own).
    """
    found = []
    for path in sorted(root.rglob("*.py")):
        tree = ast.parse(path.read_text(), filename=str(path))
        own = _module_names(tree)
        rel = path.relative_to(root.parent)
        package = ".".join(rel.parent.parts)
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and _is_private(node.attr):
                base = node.value
                if isinstance(base, ast.Name) and (base.id in ("self", "cls") or base.id in own):
                    continue
                found.append(f"{rel}:{node.lineno}: {ast.unparse(node)}")
            elif isinstance(node, ast.ImportFrom) and not node.level:
                for alias in node.names:
                    submodule = (
                        root.parent / Path(*f"{node.module}.{alias.name}".split("."))
                    ).with_suffix(".py")
                    if _is_private(alias.name) and not (
                        node.module == package and submodule.exists()
                    ):
                        found.append(f"{rel}:{node.lineno}: from {node.module} import {alias.name}")
    return found


def _is_private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _module_names(tree: ast.Module) -> set[str]:
    """The private names a module defines at its top level (functions, classes, variables)."""
    names: set[str] = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
    return {name for name in names if _is_private(name)}


def test_the_private_access_reader_finds_reads_writes_and_imports(tmp_path) -> None:
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "_helper.py").write_text("")
    (pkg / "a.py").write_text(
        "from pkg.b import _secret\nfrom pkg import _helper\n_CACHE = {}\n"
        "class A:\n    def f(self, other):\n        self._x = other._y\n"
        "        other._z = _CACHE.get(1)\n        return cls.__name__, A._hidden\n"
    )
    assert private_reads(pkg) == [
        "pkg/a.py:1: from pkg.b import _secret",
        "pkg/a.py:6: other._y",
        "pkg/a.py:7: other._z",
        "pkg/a.py:8: A._hidden",
    ]


def test_no_module_reads_a_private_attribute_of_another() -> None:
    found = private_reads(PACKAGE)
    assert not found, "private attributes used from outside their object:\n" + "\n".join(found)

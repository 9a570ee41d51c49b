"""docs/architecture.md's layer diagram says what tests/test_architecture.py enforces.

The diagram is the ``text`` block under "## The layers", top layer first. A line that
starts in the first column opens a layer: a label, then the layer's packages; the
indented lines under it describe that layer. The block ends, below the Python/C++ seam
line, with the C++ folders and files. The checks: the layers' packages, bottom first,
are ``LAYERS``; every module a layer's lines name sits in that layer; every C++ folder
and file named exists under cpp/.
"""

from __future__ import annotations

import re
from pathlib import Path

from test_architecture import LAYERS, PACKAGE, layer_of, module_names

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "architecture.md"
SEAM = "Python / C++ seam"
DOTTED = re.compile(r"\bflexjoint(?:\.\w+)+")
CPP_PATH = re.compile(r"\bcpp/[\w/]+")
CPP_FILE = re.compile(r"\b\w+\.(?:hpp|cpp)\b")

Layer = tuple[str, list[str], list[str]]  # label, packages of its first line, all names


def diagram(text: str) -> list[str]:
    """The lines of the ``text`` block under the heading "## The layers"."""
    after = text.split("\n## The layers\n", 1)[1]
    block = re.search(r"^```text\n(.*?)^```", after, flags=re.M | re.S)
    assert block, 'docs/architecture.md: no ```text block under "## The layers"'
    return block.group(1).splitlines()


def layers(lines: list[str]) -> tuple[list[Layer], list[str]]:
    """The layers above the seam (top first) and the lines below it."""
    found: list[Layer] = []
    for i, line in enumerate(lines):
        if SEAM in line:
            return found, lines[i + 1 :]
        if line and not line[0].isspace():
            label = line.split()[0]
            found.append((label, DOTTED.findall(line), DOTTED.findall(line)))
        elif found:
            found[-1][2].extend(DOTTED.findall(line))
    raise AssertionError(f"the diagram has no line with {SEAM!r}")


def module_of(name: str, modules: set[str]) -> str | None:
    """The longest prefix of the dotted ``name`` that is a module of the package."""
    parts = name.split(".")
    for cut in range(len(parts), 0, -1):
        if ".".join(parts[:cut]) in modules:
            return ".".join(parts[:cut])
    return None


def problems(found: list[Layer], modules: set[str]) -> list[str]:
    """What the layers of the diagram get wrong against ``LAYERS`` (empty: nothing)."""
    bad = []
    bottom_first = list(reversed(found))
    if len(bottom_first) != len(LAYERS):
        bad.append(f"the diagram draws {len(bottom_first)} layers, LAYERS has {len(LAYERS)}")
    for index, (label, packages, names) in enumerate(bottom_first):
        members = set(LAYERS[index]) if index < len(LAYERS) else set()
        drawn = {p for p in packages if p in members}
        if drawn != members:
            bad.append(
                f"layer {index} ({label}): its first line names {sorted(packages)}, "
                f"LAYERS[{index}] is {sorted(members)}"
            )
        for name in names:
            module = module_of(name, modules)
            if module is None:
                bad.append(f"layer {index} ({label}) names {name}, which is no module")
            elif layer_of(module) != index:
                bad.append(
                    f"layer {index} ({label}) names {name}, which is in layer {layer_of(module)}"
                )
    return bad


def test_the_diagram_draws_the_layers_of_the_import_check() -> None:
    found, _ = layers(diagram(PAGE.read_text(encoding="utf-8")))
    modules = set(module_names(PACKAGE))
    bad = problems(found, modules)
    assert not bad, "docs/architecture.md's diagram against LAYERS:\n" + "\n".join(bad)
    assert [label for label, _, _ in found][-3:] == ["robot", "native", "base"]


def test_the_cpp_under_the_seam_exists() -> None:
    _, below = layers(diagram(PAGE.read_text(encoding="utf-8")))
    text = "\n".join(below)
    folders = CPP_PATH.findall(text)
    assert {"cpp/bindings", "cpp/include/flexjoint"} <= set(folders)
    for folder in folders:
        assert (ROOT / folder).is_dir(), f"docs/architecture.md names {folder}, not a folder"
    files = CPP_FILE.findall(text)
    assert len(files) > 5
    for name in files:
        hits = [p for p in (ROOT / "cpp").rglob(name) if p.is_file()]
        assert len(hits) == 1, f"docs/architecture.md names {name}: {hits} under cpp/"


def test_the_check_finds_a_wrong_diagram() -> None:
    # guards the checks above against passing anything: a good diagram, then three faults
    lines = diagram(PAGE.read_text(encoding="utf-8"))
    found, _ = layers(lines)
    modules = set(module_names(PACKAGE))
    assert problems(found, modules) == []
    top, plant, system = len(LAYERS) - 1, layer_of("flexjoint.plant"), layer_of("flexjoint.system")
    swapped = [found[1], found[0], *found[2:]]  # the tools drawn under the scenarios
    assert any(f"LAYERS[{top}]" in p for p in problems(swapped, modules))
    missing = [(lb, p[:1], n[:1]) if lb == "plant" else (lb, p, n) for lb, p, n in found]
    assert any(f"layer {plant} (plant)" in p for p in problems(missing, modules))
    stray = [
        (lb, p, [*n, "flexjoint.loop.simulation"]) if lb == "system" else (lb, p, n)
        for lb, p, n in found
    ]
    loop = layer_of("flexjoint.loop.simulation")
    assert problems(stray, modules) == [
        f"layer {system} (system) names flexjoint.loop.simulation, which is in layer {loop}"
    ]
    assert problems(found[1:], modules)[0] == (
        f"the diagram draws {len(LAYERS) - 1} layers, LAYERS has {len(LAYERS)}"
    )

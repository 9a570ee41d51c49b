"""The docs stay true: errata.md's claims, equations.md's names, no outside citations."""

from __future__ import annotations

import importlib
import re
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest

import flexjoint as fj
from flexjoint import scenarios

A1, A2, A3 = 0.1499, 0.0311, 0.0235  # paper Table 1


def _printed_terms(q: np.ndarray, v: np.ndarray, h11_factor: float):
    """Section 4's D(q) with H11 = a1 + factor a3 cos q2, its D', and the printed C(q, q')."""
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    D = np.array([[A1 + h11_factor * A3 * c2, A2 + A3 * c2], [A2 + A3 * c2, A2]])
    dD_dq2 = np.array([[-h11_factor * A3 * s2, -A3 * s2], [-A3 * s2, 0.0]])
    h = A3 * s2
    # the printed C q' = [-h q2'^2 - 2 h q1' q2', h q1'^2] as a matrix times q'
    C = np.array([[-h * v[1], -h * (v[0] + v[1])], [h * v[0], 0.0]])
    return D, dD_dq2 * v[1], C


def test_printed_h11_breaks_skew_symmetry() -> None:
    """Erratum 1: only H11 = a1 + 2 a3 cos q2 makes D' - 2C skew with the printed C."""
    rng = np.random.default_rng(11)
    iris = fj.load_iris()
    worst_printed = 0.0
    for _ in range(20):
        q, v = rng.uniform(-np.pi, np.pi, 2), rng.normal(0.0, 2.0, 2)
        D2, dD2, C = _printed_terms(q, v, 2.0)
        N2 = dD2 - 2 * C
        np.testing.assert_allclose(N2 + N2.T, 0.0, atol=1e-15)
        np.testing.assert_allclose(iris.mass_matrix(q), D2, atol=1e-12)
        _, dD1, _ = _printed_terms(q, v, 1.0)
        N1 = dD1 - 2 * C
        # the (1, 1) entry of D' - 2C is h q2' with the printed H11
        np.testing.assert_allclose(N1[0, 0], A3 * np.sin(q[1]) * v[1], atol=1e-15)
        worst_printed = max(worst_printed, float(np.abs(N1 + N1.T).max()))
    assert worst_printed > 1e-2


# ------------------------------------------------------------ docs/equations.md
ROOT = Path(__file__).resolve().parents[1]
EQUATIONS = ROOT / "docs" / "equations.md"
PAGES = sorted((ROOT / "docs").glob("*.md"))
REQUIRED = [f"({i})" for i in range(1, 41)] + ["Lemma 1", "Remark 2", "Remark 3", "A1", "A2"]
PYTHON = re.compile(r"`(flexjoint(?:\.[A-Za-z_]\w*)+)`")
CPP = re.compile(r"`(\w+\.(?:cpp|hpp)): (\w+)`")
TEST = re.compile(r"`(tests/[\w/]+\.py)::(\w+)(\[[^\]`]*\])?`")


def _rows() -> list[list[str]]:
    """The table rows of docs/equations.md as lists of cells (header rows left out)."""
    rows = []
    for line in EQUATIONS.read_text(encoding="utf-8").splitlines():
        if not line.startswith("|"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[0] in ("eq.", "") or set(cells[0]) <= {"-", " "}:
            continue
        rows.append(cells)
    return rows


def _resolve(path: str) -> object:
    """Import the longest module prefix of a dotted path, then getattr the rest."""
    parts = path.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj: object = importlib.import_module(".".join(parts[:cut]))
        except ModuleNotFoundError:
            continue
        for name in parts[cut:]:
            obj = getattr(obj, name)
        return obj
    raise ImportError(path)


def _cpp_defines(source: str, name: str) -> bool:
    """True when ``source`` defines a function or method ``name`` (a body follows)."""
    pattern = rf"\b{re.escape(name)}\s*\([^;{{}}]*\)\s*(?:const\s*)?(?:noexcept\s*)?\{{"
    return re.search(pattern, source) is not None


def test_equation_table_is_complete() -> None:
    labels = [row[0] for row in _rows()]
    for label in REQUIRED:
        hits = [x for x in labels if re.search(rf"(?<![\w(]){re.escape(label)}(?![\w)])", x)]
        assert len(hits) == 1, f"docs/equations.md needs exactly one row for {label}: {hits}"
    text = EQUATIONS.read_text(encoding="utf-8")
    assert len(set(PYTHON.findall(text))) > 40
    assert len(set(CPP.findall(text))) > 5
    assert len(set(TEST.findall(text))) > 40


def _names(page: Path) -> tuple[list[str], list[tuple[str, str]], list[tuple[str, str]]]:
    """The Python paths, ``file.cpp: function`` and ``tests/...::test`` names a page cites."""
    text = page.read_text(encoding="utf-8")
    python = sorted({p for p in PYTHON.findall(text) if not p.startswith("flexjoint._native")})
    tests = sorted({(file, name) for file, name, _ in TEST.findall(text)})
    return python, sorted(set(CPP.findall(text))), tests


@pytest.mark.parametrize("page", PAGES, ids=[p.name for p in PAGES])
def test_every_name_a_page_cites_exists(page: Path) -> None:
    python, natives, tests = _names(page)
    where = f"docs/{page.name}"
    # every dotted Python path imports and resolves (old, deprecated names do not count)
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        for path in python:
            try:
                _resolve(path)
            except (ImportError, AttributeError, DeprecationWarning) as exc:
                raise AssertionError(f"{where} names {path}, which fails: {exc}") from None
    # every `file.hpp: name` is a function defined in that file under cpp/
    for file, name in natives:
        found = [p for p in (ROOT / "cpp").rglob(file) if p.is_file()]
        assert len(found) == 1, f"{where} names {file}, not one file under cpp/: {found}"
        source = found[0]
        assert _cpp_defines(source.read_text(encoding="utf-8"), name), f"{file}: no {name}()"
    # every tests/...::name is a test function of that file
    for file, name in tests:
        source = ROOT / file
        assert source.is_file(), f"{where} names {file}, which does not exist"
        defined = re.search(rf"^\s*def {name}\(", source.read_text(encoding="utf-8"), re.M)
        assert defined, f"{where} names {file}::{name}, which is not a test there"


def test_table_checker_rejects_what_does_not_exist() -> None:
    # guards the checks above against matching anything
    with pytest.raises(AttributeError):
        _resolve("flexjoint.plant.plant.Plant.no_such_method")
    with pytest.raises(ImportError):
        _resolve("no_such_package.x")
    assert _cpp_defines("void control() {\n", "control")
    assert _cpp_defines(
        "  int desired_torque(const Vec& q,\n  const Vec& v) const {", "desired_torque"
    )
    assert not _cpp_defines("  control();\n", "control")
    assert not _cpp_defines("void control_all() {", "control")


# ----------------------------------------------------------------- docs/iris.md
def _value(page: str, quantity: str) -> float:
    """The first number in the table row of ``page`` that starts with ``| quantity``."""
    for line in page.splitlines():
        if line.startswith(f"| {quantity}"):
            return float(re.findall(r"\| ([-+0-9.e]+)", line)[0])
    raise AssertionError(f"docs/iris.md has no row {quantity!r}")


def test_iris_page_gives_the_values_of_the_shipped_arm() -> None:
    page = (ROOT / "docs" / "iris.md").read_text(encoding="utf-8")
    robot = fj.load_iris()
    model = robot.model
    P = robot.inertial_parameters()  # per body [m, m c, I about the joint origin]
    m1, lc1, m2, lc2 = P[0], P[1] / P[0], P[10], P[11] / P[10]
    tool = model.frames[model.getFrameId("tool")]
    found = {
        "l1": float(model.jointPlacements[2].translation[0]),
        "m2": m2,
        "lc2": lc2,
        "I2": P[16] - m2 * lc2**2,  # about the joint axis (y), moved to the centre of mass
        "lc1": lc1,
        "m1": m1,
        "I1": P[6] - m1 * lc1**2,
        "l2": float(tool.placement.translation[0]),
    }
    for quantity, value in found.items():
        assert _value(page, quantity + " ") == pytest.approx(value, rel=1e-12), quantity
    radius = re.search(r"q2\*\) = ([0-9.]+) m", page)
    l1, l2 = found["l1"], found["l2"]
    r = np.sqrt(l1**2 + l2**2 + 2 * l1 * l2 * np.cos(np.pi / 3))
    assert radius and float(radius.group(1)) == pytest.approx(r, rel=1e-15)
    assert float(radius.group(1)) == pytest.approx(scenarios.IRIS_RADIUS, rel=1e-15)
    pair = r"\(([0-9.]+), ([0-9.]+)\)"
    im = re.search(rf"IRIS: `I_m = {pair}` kg m\^2,\s+`B_m = {pair}`", page)
    assert im, "docs/iris.md: the paper formula's I_m, B_m line"
    np.testing.assert_allclose([float(x) for x in im.groups()[:2]], robot.rotor_inertia, rtol=1e-12)
    np.testing.assert_allclose([float(x) for x in im.groups()[2:]], robot.rotor_damping, rtol=1e-12)


# ------------------------------------------------------------- docs/scenario.md
def _gain(page: str, name: str) -> list[float]:
    """``name = x I`` (a scalar) or ``name = diag(a, b)`` as written on the page."""
    found = re.search(rf"`{name} = (?:([0-9.]+) I|diag\(([0-9., ]+)\)|([0-9.]+))`", page)
    assert found, f"docs/scenario.md gives no {name}"
    text = next(g for g in found.groups() if g is not None)
    return [float(x) for x in text.split(",")]


def test_scenario_page_gives_the_settings_of_the_shipped_scenarios() -> None:
    page = (ROOT / "docs" / "scenario.md").read_text(encoding="utf-8")
    for name, value in scenarios.IRIS_GAINS.items():
        np.testing.assert_allclose(_gain(page, name), np.atleast_1d(value), err_msg=name)
    assert f"`Gamma^-1 = {scenarios.IRIS_ADAPTATION_GAIN:g} I`" in page
    wrong = scenarios.IRIS_WRONG
    assert tuple(wrong["link_factors"]) == (1.3, 0.7)
    assert "link 1's whole inertial 10-vector" in page and "times 1.3, link 2's times 0.7" in page
    assert (wrong["inertia"], wrong["damping"], wrong["stiffness"]) == (1.3, 0.7, 1.3)
    assert "`J_m` times 1.3, `b_m` times 0.7, `K_s` times 1.3" in page
    rows = re.findall(r"^\| `(iris-[\w-]+)` \| ([^|]+) \|", page, re.M)
    assert {r[0] for r in rows} == set(scenarios.IRIS_SCENARIOS)
    for name, figure in rows:
        scenario = scenarios.SCENARIOS[name]
        assert scenario.figure == figure.strip(), name
        # 5 s with the model right and for the rigid baselines, 10 s with a wrong model
        wrong_model = name in ("iris-nonadaptive",) or name.startswith("iris-adaptive")
        assert scenario.duration == (10.0 if wrong_model else 5.0), name


def test_every_docs_page_is_in_the_readme_list() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    listed = readme.split("## Documentation", 1)[1].split("\n## ", 1)[0]
    missing = [p.name for p in PAGES if f"`docs/{p.name}`" not in listed]
    assert not missing, f"README's Documentation list lacks {missing}"


# --------------------------------------------------- no citation of the design notes
# The external design notes are not in the repository; docs/ holds their content.
NOTES = re.compile(r"\b" + "SP" + r"EC\b")  # split so that this file does not cite it


def test_no_tracked_file_cites_the_external_design_notes() -> None:
    files = subprocess.run(
        ["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split("\n")
    found = []
    for name in filter(None, files):
        path = ROOT / name
        if not path.is_file():
            continue  # deleted in the working tree
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue  # binary
        for number, line in enumerate(text.splitlines(), 1):
            if NOTES.search(line):
                found.append(f"{name}:{number}: {line.strip()}")
    assert not found, "cite the docs/ pages instead:\n" + "\n".join(found)


#: A repository path in a code span: a top-level folder of the repository, then a file
#: with an extension or a folder ending in "/" (`flexjoint/a1`, a ROS topic, is neither).
REPO_PATH = re.compile(
    r"`((?:flexjoint|tests|benchmarks|cpp|urdf|notebooks|docs)/[\w./-]*(?:\.\w+|/))`"
)


@pytest.mark.parametrize("page", [*PAGES, ROOT / "README.md"], ids=lambda p: p.name)
def test_every_path_a_page_cites_exists(page: Path) -> None:
    # the package moved into layer folders (issue 21): a page keeps naming real files
    cited = sorted(set(REPO_PATH.findall(page.read_text(encoding="utf-8"))))
    missing = [p for p in cited if not (ROOT / p).exists()]
    assert not missing, f"{page.name} names paths that do not exist: {missing}"
    assert REPO_PATH.findall("`flexjoint/plant/plant.py` `flexjoint/a1` `cpp/bindings/`") == [
        "flexjoint/plant/plant.py",
        "cpp/bindings/",
    ]

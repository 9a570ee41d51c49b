"""The Python/C++ seam: codes defined once in C++, the named system description, no circles."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import numpy as np
import pytest
from conftest import require_native

import flexjoint as fj
from flexjoint import native
from flexjoint.controllers import (
    AdaptiveMotionStage,
    ConstrainedMotionStage,
    JointTorqueStage,
    RigidMotionStage,
    RobustTorqueStage,
)
from flexjoint.native import codes
from flexjoint.native.description import system_description
from flexjoint.scenarios import build

ROOT = Path(fj.__file__).parent


def _stages() -> list:
    """One built-in stage of each native kind, from the IRIS scenarios."""
    known = build("iris-known", 0.01).controller
    adaptive = build("iris-adaptive-robust", 0.01).controller
    rigid = build("iris-rigid-link", 0.01).controller
    stages = [known.motion, known.torque, adaptive.motion, adaptive.torque, rigid.motion]
    single = RobustTorqueStage(known.torque.robot, known.torque.gains, law="single")
    return [*stages, single]


def test_every_code_python_uses_exists_in_the_modules_and_round_trips() -> None:
    require_native()
    used = {
        "JointKind": set(codes.JOINT_KINDS.values()) | set(codes.UNALIGNED),
        "Status": set(codes.STATUSES),
        "MotionKind": set(),
        "TorqueLaw": set(),
    }
    for stage in _stages():
        spec = stage.native_spec()
        assert spec is not None, type(stage).__name__
        enum = "TorqueLaw" if isinstance(stage, JointTorqueStage) else "MotionKind"
        used[enum].add(spec.kind)
    assert used["MotionKind"] == {"KNOWN", "ADAPTIVE", "RIGID"}
    assert used["TorqueLaw"] == {"PLAIN", "PER_PARAMETER", "SINGLE"}
    for enum, names in used.items():
        module = native.plant_module() if codes.ENUMS[enum] == "plant" else native.control_module()
        members = getattr(module, enum).__members__
        assert names <= set(members), (enum, names - set(members))
        for name in names:
            value = codes.code(enum, name)
            assert getattr(module, enum)(value).name == name  # int -> member -> name
    # the values are distinct (one code per name) in each enum
    for enum in codes.ENUMS:
        module = native.plant_module() if codes.ENUMS[enum] == "plant" else native.control_module()
        values = [int(v) for v in getattr(module, enum).__members__.values()]
        assert len(set(values)) == len(values)
    with pytest.raises(fj.native.NativeUnavailableError, match=r"no MotionKind.FLYING"):
        codes.member("MotionKind", "FLYING")


def test_subclasses_of_builtin_stages_have_no_native_spec() -> None:
    for cls in (
        ConstrainedMotionStage,
        RigidMotionStage,
        AdaptiveMotionStage,
        JointTorqueStage,
        RobustTorqueStage,
    ):
        sub = type("Sub", (cls,), {})
        assert sub.native_spec is cls.native_spec  # the hook checks the exact class
    stage = build("iris-known", 0.01).controller.motion
    Sub = type("Sub", (ConstrainedMotionStage,), {})
    assert Sub(stage.system, stage.reference, stage.gains).native_spec() is None


def test_the_description_names_the_arrays_and_checks_them() -> None:
    require_native()
    system = build("iris-known", 0.01).controller.motion.system
    d = system_description(system)
    model = system.robot.model
    kind = native.plant_module().JointKind
    shortnames = {v: k for k, v in codes.JOINT_KINDS.items()}
    decoded = [shortnames[kind(k).name] for k in d.joint_kinds]  # through the C++ enum
    assert decoded == [model.joints[j].shortname() for j in range(1, model.njoints)]
    assert d.placements.shape == (8, 4) and d.hessians.shape == (3, 3) and d.dims == (1,)
    assert d.independent == tuple(system.independent) and d.dependent == tuple(system.dependent)
    assert not d.placements.flags.writeable
    # the compiled struct has the same fields with the same values
    for module in (native.plant_module(), native.control_module()):
        struct = d.to_native(module)
        for f in dataclasses.fields(d):
            ours, theirs = getattr(d, f.name), getattr(struct, f.name)
            if isinstance(ours, tuple):
                assert tuple(theirs) == ours, f.name
            else:
                assert np.array_equal(np.asarray(theirs), ours), f.name
    # a wrong shape is named, on both sides of the seam
    with pytest.raises(fj.FlexJointError, match=r"SystemDescription.axes must have shape"):
        dataclasses.replace(d, axes=np.zeros((3, 3)))
    fields = {f.name: getattr(d, f.name) for f in dataclasses.fields(d)}
    fields["gradients"] = np.zeros((2, 3))
    with pytest.raises(ValueError, match="gradients must be"):
        native.plant_module().SystemDescription(**fields)


def _runtime_imports(path: Path) -> set[str]:
    """Modules imported by ``path`` outside ``if TYPE_CHECKING:`` blocks (also in functions)."""
    tree = ast.parse(path.read_text())
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skip.update(id(n) for n in ast.walk(node))
    found = set()
    package = path.relative_to(ROOT.parent).with_suffix("").parts
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.ImportFrom):
            base = list(package[: len(package) - node.level]) if node.level else []
            if path.name == "__init__.py" and node.level:
                base = list(package[: len(package) - node.level + 1])
            mod = ".".join([*base, *(node.module.split(".") if node.module else [])])
            found.add(mod)
            found.update(f"{mod}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
    return found


def test_no_import_circle_between_native_reduced_and_sigma() -> None:
    for path in sorted((ROOT / "native").glob("*.py")):
        imports = _runtime_imports(path)
        assert not {"flexjoint.system.constrained_robot", "flexjoint.system.sigma"} & imports, (
            path.name,
            imports,
        )
    # sigma needs only the codes of the native package; nothing imports the controllers
    assert {i for i in _runtime_imports(ROOT / "system" / "sigma.py") if "native" in i} <= {
        "flexjoint.native.codes",
        "flexjoint.native.codes.code",
    }


def test_without_the_kernels_python_imports_and_falls_back(monkeypatch) -> None:
    """No compiled module: no code is looked up, "auto" runs Python, "native" says why."""
    from flexjoint.native import loader

    codes.member.cache_clear()  # names looked up before, with the kernels there
    monkeypatch.setattr(loader, "_modules", {"_native_kernels": None})
    monkeypatch.setattr(loader, "_errors", {"_native_kernels": "flexjoint._native_kernels is gone"})
    assert not native.available() and "is gone" in str(native.unavailable_reason())
    b = build("iris-known", 0.02)
    assert b.plant.backend == "python" and not b.controller.native
    log = fj.simulate(b.plant, b.controller, b.x0, 0.02)
    assert log.status == "completed" and np.all(np.isfinite(log.u))
    system = b.controller.motion.system
    q = b.x0[: system.n]
    assert np.allclose(
        system.sigma(q[system.independent], q[system.dependent]), q[system.dependent]
    )
    with pytest.raises(fj.native.NativeUnavailableError, match="is gone"):
        build("iris-known", 0.02, backend="native")
    with pytest.raises(fj.native.NativeUnavailableError, match="is gone"):
        codes.member("MotionKind", "KNOWN")

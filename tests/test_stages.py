"""The stage interfaces: user stages on the Python backend and the state value."""

from __future__ import annotations

import numpy as np
import pytest

import flexjoint as fj
from flexjoint import native
from flexjoint.controllers import (
    ConstrainedMotionStage,
    ControllerState,
    JointTorqueStage,
    MotionStage,
    MotionTerms,
    TorqueStage,
    TwoStageController,
)
from flexjoint.plant.measurement import Measurement
from flexjoint.scenarios import build


class Wrapped(MotionStage):
    """A user motion stage: (17) of a wrapped built-in stage, with a log of the calls."""

    def __init__(self, inner: ConstrainedMotionStage) -> None:
        super().__init__(inner.system, inner.reference, inner.gains)
        self.inner = inner
        self.calls = 0

    def desired_torque(self, t, q, dq, z, P_hat=None) -> MotionTerms:  # noqa: D102
        self.calls += 1
        return self.inner.desired_torque(t, q, dq, z, P_hat)

    def link_acceleration(self, q, dq, tau_s, P_hat=None, terms=None) -> np.ndarray:  # noqa: D102
        return self.inner.link_acceleration(q, dq, tau_s, P_hat, terms)


class Halved(TorqueStage):
    """A user torque stage: (20) of a wrapped built-in stage, times ``factor``."""

    def __init__(self, inner: JointTorqueStage, factor: float = 0.5) -> None:
        super().__init__(inner.robot, inner.gains)
        self.inner = inner
        self.factor = factor

    def control(self, m: Measurement, tau_sd, d1, d2, ddq):  # noqa: D102
        u, extras = self.inner.control(m, tau_sd, d1, d2, ddq)
        return self.factor * u, extras


def _known() -> TwoStageController:
    ctrl = build("iris-known", 0.05).controller
    assert isinstance(ctrl, TwoStageController)
    return TwoStageController(ctrl.motion, ctrl.torque, backend="python")


def test_user_stages_run_in_a_two_stage_controller() -> None:
    b = build("iris-known", 0.05)
    ref = _known()
    motion = Wrapped(ref.motion)  # type: ignore[arg-type]
    mine = TwoStageController(motion, Halved(ref.torque, 1.0), backend="auto")  # type: ignore[arg-type]
    assert not mine.native  # user stages run in Python, also under "auto"
    ours, theirs = fj.simulate(b.plant, mine, b.x0, 0.05), fj.simulate(b.plant, ref, b.x0, 0.05)
    assert motion.calls == len(ours) > 10
    assert np.array_equal(ours.u, theirs.u) and np.array_equal(ours.tau_sd, theirs.tau_sd)
    # the user's law is applied: half the input, same tau_sd, same next state
    halved = TwoStageController(motion, Halved(ref.torque), backend="python")  # type: ignore[arg-type]
    m = b.plant.measure(0.0, b.x0, np.zeros(2))
    mine.reset()
    full, half = mine.step(m), halved.step(m)
    assert np.array_equal(half.u, 0.5 * full.u) and np.array_equal(half.tau_sd, full.tau_sd)
    assert np.array_equal(halved.state.z, mine.state.z)


@pytest.mark.parametrize("which", ["motion", "torque"])
def test_native_refuses_a_user_stage_naming_its_class(which: str) -> None:
    ref = _known()
    motion = Wrapped(ref.motion) if which == "motion" else ref.motion  # type: ignore[arg-type]
    torque = Halved(ref.torque) if which == "torque" else ref.torque  # type: ignore[arg-type]
    name = "Wrapped" if which == "motion" else "Halved"
    with pytest.raises(native.NativeUnavailableError, match=name):
        TwoStageController(motion, torque, backend="native")


def test_a_stage_must_implement_the_interface() -> None:
    class Half(MotionStage):
        pass

    ref = _known()
    with pytest.raises(TypeError, match="abstract"):
        Half(ref.motion.system, ref.motion.reference, ref.motion.gains)  # type: ignore[abstract]
    with pytest.raises(fj.ControllerError, match="MotionStage and a TorqueStage"):
        TwoStageController(ref.torque, ref.torque)  # type: ignore[arg-type]


def test_controller_state_is_validated_and_read_only() -> None:
    s = ControllerState(np.zeros(1), None, np.ones(2), np.zeros(2))
    assert s.has_differences and not s.z.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        s.z[0] = 1.0
    with pytest.raises(fj.ControllerError, match="both tau_sd_prev and tau_sd_dot_prev"):
        ControllerState(np.zeros(1), None, np.ones(2), None)
    with pytest.raises(fj.ControllerError, match=r"tau_sd_prev \(2,\) and tau_sd_dot_prev \(3,\)"):
        ControllerState(np.zeros(1), None, np.ones(2), np.zeros(3))
    with pytest.raises(fj.ControllerError, match="z must be a 1-D array"):
        ControllerState(np.zeros((1, 1)))
    z = np.zeros(1)
    s = ControllerState(z)
    z[0] = 5.0  # the state took a copy
    assert s.z[0] == 0.0
    assert s.replace(z=np.ones(1)).z[0] == 1.0 and s.z[0] == 0.0

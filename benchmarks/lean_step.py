"""A lean two-stage known-parameter step (kappa = 1), to show what the proposals reach.

Not a replacement for flexjoint's controllers: a prototype that applies the proposals
of benchmarks/README.md at once (one kinematics pass, closed-form L and L', no SVD, no
np.linalg.solve, q'' by pin.forwardDynamics, no intermediate dataclasses) to
:class:`~flexjoint.controllers.two_stage.TwoStageController` with a
:class:`~flexjoint.controllers.motion.ConstrainedMotionController` and a
:class:`~flexjoint.controllers.torque.JointTorqueController` (difference derivatives).
It checks u and tau_sd against the real controller on the same recorded measurements
and times both, interleaved::

    /work/venv/bin/python benchmarks/lean_step.py [iris ur5 panda]
"""

from __future__ import annotations

import sys
import time

import numpy as np
import pinocchio as pin

from flexjoint import Plane, Sphere, bench
from flexjoint.controllers.base import ControlOutput

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class LeanTwoStage:
    """The same law as ``ctrl`` (two-stage known, difference derivatives), fewer calls."""

    def __init__(self, ctrl):
        mo, to = ctrl.motion, ctrl.torque
        system = mo.model
        assert system.kappa == 1 and len(system._pairs) == 1
        ((self.c, self.fid),) = system._pairs
        assert isinstance(self.c, (Sphere, Plane)), "constant constraint Hessian only"
        self.H = self.c.hessian(np.zeros(3))[0]
        self.model = mo.robot.model
        self.data = self.model.createData()
        self.ind, self.d = system.independent, int(system.dependent[0])
        self.E = np.zeros((system.n, system.n_free))
        self.E[self.ind, np.arange(system.n_free)] = 1.0
        self.tol = system.singular_tol
        self.traj, self.ref = mo.reference.trajectory, mo.reference
        g, tg, n = mo.gains, to.gains, system.n
        self.Ll, self.KlD, self.kI = g.Lambda_l, g.K_lD, g.k_I
        self.Lt, self.KtD = tg.Lambda_t, tg.K_tD
        P = to.P_t
        self.P0, self.P1, self.P2, self.P3 = P[:n], P[n : 2 * n], P[2 * n : 3 * n], P[3 * n : 4 * n]
        self.period = ctrl.period
        self.reset()

    def reset(self):
        """Zero the force integral and the differencing memory."""
        self.z = np.zeros(1)
        self.prev = None

    def step(self, m):
        """One tick; returns the same ControlOutput fields as the real controller."""
        model, data, fid = self.model, self.data, self.fid
        q, dq = m.q, m.dq
        pin.computeJointJacobiansTimeVariation(model, data, q, dq)
        X = pin.updateFramePlacement(model, data, fid).translation
        Jp = pin.getFrameJacobian(model, data, fid, LWA)[:3]
        dJp = pin.getFrameJacobianTimeVariation(model, data, fid, LWA)[:3]
        grad = self.c.gradient(X)
        J = grad @ Jp
        Jd = (self.H @ (Jp @ dq)) @ Jp + grad @ dJp
        a = J[0, self.d]
        if abs(a) < self.tol * max(1.0, float(np.sqrt(J[0] @ J[0]))):
            raise ValueError("singular constraint Jacobian")
        L = self.E.copy()
        L[self.d] = J[0, self.ind] * (-1.0 / a)
        Ld = np.zeros_like(L)
        Ld[self.d] = (Jd @ L)[0] * (-1.0 / a)
        ref = self.traj.evaluate(m.t)
        lam_d = self.ref.force(m.t)
        q1, dq1 = q[self.ind], dq[self.ind]
        v1 = ref[1] - self.Ll * (q1 - ref[0])
        dv1 = ref[2] - self.Ll * (dq1 - ref[1])
        r = dq1 - v1
        D = pin.crba(model, data, q)
        C = pin.computeCoriolisMatrix(model, data, q, dq)
        G = pin.computeGeneralizedGravity(model, data, q)
        tau_sd = (
            D @ (L @ dv1 + Ld @ v1)
            + C @ (L @ v1)
            + G
            - self.KlD * (L @ r)
            - J.T @ (lam_d - self.kI * self.z)
        )
        ddq = pin.forwardDynamics(model, data, q, dq, m.tau_s, J, -(J @ (Ld @ dq1))).copy()
        if self.prev is None:
            d1, d2 = np.zeros_like(tau_sd), np.zeros_like(tau_sd)
        else:
            d1 = (tau_sd - self.prev[0]) / self.period
            d2 = (d1 - self.prev[1]) / self.period
        self.prev = (tau_sd, d1)
        v_t = d1 - self.Lt * (m.tau_s - tau_sd)
        dv_t = d2 - self.Lt * (m.dtau_s - d1)
        u = (
            self.P0 * dv_t
            + self.P1 * v_t
            + self.P2 * ddq
            + self.P3 * dq
            + m.tau_s
            - self.KtD * (m.dtau_s - v_t)
        )
        z = self.z
        self.z = z + self.period * (m.lam - lam_d)
        return ControlOutput(u, tau_sd, None, lam_d, {"z": z, "tau_sd_dot": d1, "tau_sd_ddot": d2})


def timed(ctrl, items):
    """Per-step times [ns] of one pass after reset."""
    ctrl.reset()
    out, clock = [], time.perf_counter_ns
    for m in items:
        t0 = clock()
        ctrl.step(m)
        out.append(clock() - t0)
    return out


def main(names):
    """Check and time the lean step against the real one on each robot."""
    for name in names:
        case = bench.iris_case() if name == "iris" else bench.arm_case(name)
        items = bench.record(case, 300)
        real, system = case.controller("two-stage")
        lean = LeanTwoStage(case.controller("two-stage")[0])
        real.reset()
        lean.reset()
        du = dt = 0.0
        for m in items:
            a, b = real.step(m), lean.step(m)
            du = max(du, float(np.max(np.abs(a.u - b.u)) / max(1.0, np.max(np.abs(a.u)))))
            dt = max(dt, float(np.max(np.abs(a.tau_sd - b.tau_sd))))
        ts_real, ts_lean = [], []
        for _ in range(10):
            ts_real += timed(real, items)
            ts_lean += timed(lean, items)
        floor = bench.floor_calls(system, regressor=False)
        ts_floor: list[int] = []
        bench._timed(tuple(floor.values()), items * 10, ts_floor)
        sr, sl, sf = (float(np.median(x)) * 1e-3 for x in (ts_real, ts_lean, ts_floor))
        print(
            f"{name}: two-stage step {sr:.1f} us, lean {sl:.1f} us, floor {sf:.1f} us; "
            f"step/floor {sr / sf:.1f} -> {sl / sf:.1f}; max rel |du| {du:.1e}, "
            f"max |d tau_sd| {dt:.1e}"
        )


if __name__ == "__main__":
    main(sys.argv[1:] or ["iris", "ur5", "panda"])

"""Micro-benchmarks behind the optimisation proposals of benchmarks/README.md (issue 5).

Each proposal times the current code and a proposed replacement on the same recorded
measurements (interleaved passes, medians [us]) and prints the largest difference of
their results. Nothing here changes flexjoint; it measures what a change would save::

    /work/venv/bin/python benchmarks/micro_proposals.py [iris|ur5|panda ...]
"""

from __future__ import annotations

import sys
import time

import numpy as np
import pinocchio as pin

from flexjoint import bench
from flexjoint.regressors import slotine_li_regressor

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def med(fn, items, passes):
    """Median [us] of ``fn(m)`` over ``items``, ``passes`` times."""
    out, clock = [], time.perf_counter_ns
    for _ in range(passes):
        for m in items:
            t0 = clock()
            fn(m)
            out.append(clock() - t0)
    return float(np.median(out)) * 1e-3


def _parts(result):
    return list(result) if isinstance(result, tuple) else [result]


def compare(label, current, proposed, items, check=True):
    """Print current vs proposed medians (5 interleaved rounds) and the max difference."""
    a, b = [], []
    for _ in range(5):
        a.append(med(current, items, 3))
        b.append(med(proposed, items, 3))
    ca, cb = float(np.median(a)), float(np.median(b))
    err = ""
    if check:
        diff = 0.0
        for m in items[:50]:
            for x, y in zip(_parts(current(m)), _parts(proposed(m)), strict=True):
                diff = max(diff, float(np.max(np.abs(np.asarray(x) - np.asarray(y)))))
        err = f"  max|diff| {diff:.1e}"
    print(f"  {label:60s} {ca:7.2f} -> {cb:6.2f} us (saves {ca - cb:6.2f}){err}")
    return ca - cb


def lean_kinematics(system):
    """``(J, Jdot)`` for one constraint without per-call allocations of constants."""
    model, data = system.robot.model, system.robot.model.createData()
    ((c, fid),) = system._pairs
    H = c.hessian(np.zeros(3))[0]  # constant for spheres and planes

    def kin(m):
        pin.computeJointJacobiansTimeVariation(model, data, m.q, m.dq)
        X = pin.updateFramePlacement(model, data, fid).translation
        Jp = pin.getFrameJacobian(model, data, fid, LWA)[:3]
        dJp = pin.getFrameJacobianTimeVariation(model, data, fid, LWA)[:3]
        g = c.gradient(X)
        return g @ Jp, (H @ (Jp @ m.dq)) @ Jp + g @ dJp

    return kin


def lean_L(system):
    """``L, L'`` for kappa = 1: closed-form singular check, one reciprocal, no solve."""
    n, ind, dep = system.n, system.independent, int(system.dependent[0])
    E = np.zeros((n, system.n_free))
    E[ind, np.arange(system.n_free)] = 1.0
    tol = system.singular_tol

    def L_Ld(J, Jdot):
        a = J[0, dep]
        if abs(a) < tol * max(1.0, float(np.sqrt(J[0] @ J[0]))):
            raise ValueError("singular")
        L = E.copy()
        L[dep] = J[0, ind] * (-1.0 / a)
        Ld = np.zeros_like(L)
        Ld[dep] = (Jdot @ L)[0] * (-1.0 / a)
        return L, Ld

    return L_Ld


def proposals(name):
    """Run every proposal on one robot."""
    case = bench.iris_case() if name == "iris" else bench.arm_case(name)
    items = bench.record(case, 200)
    known, system = case.controller("two-stage")
    adaptive, _ = case.controller("adaptive-robust")
    model = system.robot.model
    data = model.createData()
    print(f"{name} (n = {system.n}, kappa = {system.kappa}), {len(items)} measurements")
    step = med(known.step, items, 5)
    print(f"  two-stage known step now: {step:.1f} us")
    total = 0.0

    # 1-3. J_c, J_c', L, L' (the motion stage's kinematics): generic constraint loop with
    # per-call Hessian/gradient arrays, matrix inverse of the kappa x kappa block
    LL, lk = lean_L(system), lean_kinematics(system)
    if hasattr(system, "reduced_kinematics"):

        def current(m):
            J, Jd, L, Ld = system.reduced_kinematics(m.q, m.dq)
            return J, Jd, L, Ld
    else:  # before 540df87

        def current(m):
            kin = system.kinematics(m.q, m.dq)
            return (kin.J, kin.Jdot, *system.L_and_Ldot(m.q, m.dq, kin))

    def proposed(m):
        J, Jd = lk(m)
        return (J, Jd, *LL(J, Jd))

    if system.kappa == 1:
        total += compare(
            "J, J', L, L': one constraint, constant Hessian, closed-form L",
            current,
            proposed,
            items,
        )

    # 4. q'' estimate (15): numpy projection + solve -> pin.forwardDynamics (KKT in C++)
    terms = {}
    for m in items:
        tm = known.motion.desired_torque(m.t, m.q, m.dq, known.motion.z)
        terms[id(m)] = tm
    ind = system.independent

    def fd(m):
        tm = terms[id(m)]
        gamma = -(tm.J @ (tm.Ld @ m.dq[ind]))
        return pin.forwardDynamics(model, data, m.q, m.dq, m.tau_s, tm.J, gamma).copy()

    total += compare(
        "q'' (15): L^T D L solve in numpy -> pin.forwardDynamics",
        lambda m: known.motion.link_acceleration(m.q, m.dq, m.tau_s, terms[id(m)]),
        fd,
        items,
    )

    # 5. MotionTerms: frozen dataclass (9 fields) per step -> tuple / slots
    from flexjoint.controllers.motion import MotionTerms

    z = np.zeros(1)
    total += compare(
        "MotionTerms frozen dataclass -> plain tuple",
        lambda m: MotionTerms(z, z, z, z, z, z, None, None, None),
        lambda m: (z, z, z, z, z, z, None, None, None),
        items[:20],
        False,
    )

    # 6. polynomial reference: rows @ powers, outer -> same with Python floats (dim 1)
    traj = known.motion.reference.trajectory
    if traj.dim == 1:
        rows, s0, dl, T = (
            traj._derivative_rows,
            float(traj.start[0]),
            float(traj._delta[0]),
            traj.duration,
        )

        def poly(m):
            x = min(max(m.t / T, 0.0), 1.0)
            if x <= 0.0 or x >= 1.0:
                return traj.evaluate(m.t)
            p = x ** np.arange(rows.shape[1])
            out = (rows @ p * dl)[:, None]
            out[0] += s0
            return out

        total += compare(
            "polynomial reference (dim 1) -> column, no outer",
            lambda m: traj.evaluate(m.t),
            poly,
            items,
        )
    print(f"  two-stage known: estimated saving {total:.1f} us of {step:.1f} us")

    # adaptive: the regressor and the model sync
    am = adaptive.motion
    astep = med(adaptive.step, items, 5)
    print(f"  adaptive + robust step now: {astep:.1f} us")
    robot = am.robot
    rdata = robot.model.createData()
    zero = np.zeros(robot.n)
    m0, m4 = pin.Model(robot.model), pin.Model(robot.model)
    m0.gravity.linear = np.zeros(3)
    m4.gravity.linear = 4.0 * robot.model.gravity.linear
    d0, d4 = m0.createData(), m4.createData()
    rng = np.random.default_rng(0)
    ws = {id(m): (rng.normal(size=robot.n), rng.normal(size=robot.n)) for m in items}
    R = pin.computeJointTorqueRegressor

    def cur(m):
        w, dw = ws[id(m)]
        return slotine_li_regressor(robot, m.q, m.dq, w, dw, rdata)

    def three(m):
        w, dw = ws[id(m)]
        Y = R(robot.model, rdata, m.q, m.dq + w, dw + dw).copy()
        Y -= R(robot.model, rdata, m.q, m.dq - w, -(dw + dw))
        Y *= 0.25
        Y += R(robot.model, rdata, m.q, zero, zero)
        return Y

    def two(m):
        w, dw = ws[id(m)]
        Y = R(m4, d4, m.q, m.dq + w, dw + dw).copy()
        Y -= R(m0, d0, m.q, m.dq - w, -(dw + dw))
        Y *= 0.25
        return Y

    compare("Slotine-Li regressor: 5 calls + copies -> 3 calls in place", cur, three, items)
    sav = compare("Slotine-Li regressor: 5 calls -> 2 (models with 4 g and 0 g)", cur, two, items)
    P = am.P_hat.copy()
    sav += compare(
        "_sync_model: n x Inertia.FromDynamicParameters per step",
        lambda m: am._sync_model(P),
        lambda m: None,
        items,
        False,
    )
    aterms = {id(m): am.desired_torque(m.t, m.q, m.dq, am.z) for m in items}
    sav += compare(
        "parameter_rate twice per step (step + advance) -> once",
        lambda m: (am.parameter_rate(0.0, aterms[id(m)]), am.parameter_rate(0.0, aterms[id(m)])),
        lambda m: am.parameter_rate(0.0, aterms[id(m)]),
        items,
        False,
    )
    print(f"  adaptive: further saving {sav:.1f} us of {astep:.1f} us")

    # simulation: Plant.measure solves the KKT at x twice (derivative, constraint_force)
    plant = case.plant
    x = case.x0
    u = np.zeros(plant.n)

    def measure_reuse(m):
        xd = plant.derivative(x, u)
        lam = plant._data.lambda_c.copy()
        h = 1e-6
        dlam = (plant.constraint_force(x + h * xd) - plant.constraint_force(x - h * xd)) / (2 * h)
        return xd, lam, dlam

    def measure_now(m):
        me = plant.measure(0.0, x, u)
        return plant.derivative(x, u), me.lam, me.dlam

    compare(
        "Plant.measure: lambda from the derivative's KKT (1 solve less)",
        lambda m: plant.measure(0.0, x, u),
        measure_reuse,
        items[:50],
        False,
    )
    now, new = measure_now(None)[1:], measure_reuse(None)[1:]
    diff = max(float(np.max(np.abs(a - b))) for a, b in zip(now, new, strict=True))
    print(f"    (lambda, lambda' differ by {diff:.1e})")


def main(names):
    """Run every proposal on each robot."""
    for name in names:
        proposals(name)


if __name__ == "__main__":
    main(sys.argv[1:] or ["iris", "panda"])

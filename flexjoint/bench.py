"""Benchmarks of issue 5 for ``flexjoint bench`` (:func:`add_bench_parser`, :func:`run_bench`).

In one run: **step**, ``controller.step`` replayed (after ``reset()``) on measurements
recorded from a short closed loop, for the two-stage known, adaptive + robust and rigid
controllers on IRIS (circle), UR5 and Panda (plane); **floor**, interleaved on the same
measurements, the Pinocchio calls a step cannot avoid (:func:`floor_calls`), and the ratio
step / floor; **sim**, wall time of the IRIS scenarios (ratio = simulated / wall);
**scaling**, step and floor on generated chains of 2 to 30 joints. Medians, IQRs and 90th
percentiles [us]; the machine is shared: compare ratios from one run only.
"""

from __future__ import annotations

import argparse
import itertools
import json
import platform
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from .constraints import Plane, Sphere
from .controllers.base import Controller, ControlOutput
from .controllers.gains import MotionGains, TorqueGains, check_gains
from .controllers.motion import AdaptiveMotionController as Adaptive
from .controllers.motion import ConstrainedMotionController as Known
from .controllers.motion import RigidMotionController as Rigid
from .controllers.reference import ConstrainedReference
from .controllers.rigid import RigidBaselineController
from .controllers.torque import JointTorqueController, RobustTorqueController
from .controllers.two_stage import TwoStageController
from .drives import Drives, JointDrive
from .loading import load_example_robot, load_iris, load_urdf
from .measurement import Measurement
from .plant import Plant
from .reduced import ConstrainedRobot
from .robot import FlexibleJointRobot
from .simulation import simulate
from .trajectories import Polynomial

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
CONTROLLERS: tuple[str, ...] = ("two-stage", "adaptive-robust", "rigid")
ROBOTS: tuple[str, ...] = ("iris", "ur5", "panda")
#: Settings per mode: recorded ticks, timing passes, simulated seconds, chain sizes.
MODES: dict[str, dict[str, Any]] = {
    "full": dict(
        ticks=300,
        passes=10,
        sim_s=10.0,
        chain=(2, 4, 7, 10, 15, 20, 25, 30),
        chain_ticks=100,
        chain_passes=5,
    ),
    "quick": dict(ticks=30, passes=2, sim_s=0.5, chain=(2, 5, 10), chain_ticks=20, chain_passes=2),
}
IRIS_Q0 = np.array([-np.pi / 2, np.pi / 3])
IRIS_RADIUS = 0.3313305483867716
#: K_tD = 0.02 with the default drives (I_m / K_s = 1e-5 s^2) puts the sampled torque-loop
#: pole at K_tD T / I_ts = 2 (unstable at 1 kHz: UR5 and Panda diverge at 0.29 s); 0.01 is stable.
ARM_GAINS = {"K_lD": 5.0, "Lambda_l": 10.0, "k_I": 5.0, "K_tD": 0.01, "Lambda_t": 30.0}
ARMS: dict[str, tuple[str, tuple[float, ...]]] = {  # constrained frame, start configuration
    "panda": ("panda_hand_tcp", (0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785)),
    "ur5": ("tool0", (0.0, -1.2, 1.5, -1.9, -1.57, 0.3)),
}


def summary(samples_ns: Sequence[float] | np.ndarray) -> dict[str, float]:
    """Median, interquartile range and 90th percentile [us] of timings given in [ns]."""
    a = np.asarray(samples_ns, dtype=float) * 1e-3
    p25, p50, p75, p90 = np.percentile(a, [25, 50, 75, 90])
    return {
        "median_us": float(p50),
        "iqr_us": float(p75 - p25),
        "p90_us": float(p90),
        "n": int(a.size),
    }


def _timed(fns: Sequence[Callable], items: Sequence[Any], out: list[int]) -> None:
    clock = time.perf_counter_ns
    for m in items:
        t0 = clock()
        for f in fns:
            f(m)
        out.append(clock() - t0)


class Case:
    """A robot to benchmark: true plant, start state x0, and :meth:`controller`.

    ``load()`` gives a fresh robot (each controller gets its own model), ``system(robot)``
    its :class:`ConstrainedRobot`; ``q_start`` [rad] is projected onto the constraint;
    ``gains``: ``K_lD, Lambda_l, k_I, K_tD, Lambda_t``; ``wrong``: ``robot.scaled``
    keywords of the adaptive model, ``adaptation_gain`` its ``Gamma^-1``.
    """

    def __init__(
        self,
        name: str,
        load: Callable[[], FlexibleJointRobot],
        system: Callable[[FlexibleJointRobot], ConstrainedRobot],
        q_start: np.ndarray,
        gains: dict[str, Any],
        wrong: dict[str, Any],
        adaptation_gain: float,
        trajectory: Callable[[np.ndarray], Polynomial],
    ) -> None:
        self.name, self._load, self._system = name, load, system
        self.gains, self.wrong, self.adaptation_gain = gains, wrong, adaptation_gain
        truth = system(load())
        self.plant = Plant(truth)
        self.q0 = truth.project(np.asarray(q_start, dtype=float))
        self.x0 = self.plant.state(self.q0)
        self.n, self.kappa = truth.n, truth.kappa
        self.trajectory = trajectory(self.q0[truth.independent])

    def controller(self, kind: str, backend: str = "auto") -> tuple[Controller, ConstrainedRobot]:
        """A fresh controller of ``kind`` (one of :data:`CONTROLLERS`) and its model.

        ``backend`` goes to the controller (``"python"``: the reference step).
        """
        robot = self._load()
        robot = robot.scaled(**self.wrong) if kind == "adaptive-robust" else robot
        system = self._system(robot)
        ref = ConstrainedReference(system, self.trajectory, 10.0, q_guess=self.q0)
        g = self.gains
        mg = MotionGains.make(self.n, self.kappa, g["K_lD"], g["Lambda_l"], g["k_I"])
        tg = TorqueGains.make(self.n, g["K_tD"], g["Lambda_t"])
        assert check_gains(mg, tg).ok, f"{self.name}: {check_gains(mg, tg)}"
        if kind == "two-stage":
            ctrl: Controller = TwoStageController(
                Known(system, ref, mg), JointTorqueController(robot, tg), backend=backend
            )
        elif kind == "adaptive-robust":
            ctrl = TwoStageController(
                Adaptive(system, ref, mg, self.adaptation_gain),
                RobustTorqueController(robot, tg, law="per-parameter"),
                backend=backend,
            )
        else:
            ctrl = RigidBaselineController(Rigid(system, ref, mg), "link", backend=backend)
        return ctrl, system


def iris_case() -> Case:
    """IRIS on its circle (SPEC 3-4.1) with the paper's gains."""
    gains = dict(K_lD=2.0, Lambda_l=25.0, k_I=10.0, K_tD=(0.015, 0.012), Lambda_t=(20.0, 25.0))
    wrong = {"link_factors": [1.3, 0.7], "inertia": 1.3, "damping": 0.7, "stiffness": 1.3}
    circle = Sphere("tool", (0, 0, 0), IRIS_RADIUS)
    return Case(
        "iris",
        load_iris,
        lambda r: ConstrainedRobot(r, circle, q_ref=IRIS_Q0),
        IRIS_Q0,
        gains,
        wrong,
        0.1,
        lambda q1: Polynomial([-np.pi / 2], [np.deg2rad(10.0)], 2.0),
    )


def plane_case(
    name: str, load: Callable[[], FlexibleJointRobot], frame: str, q_start: Sequence[float]
) -> Case:
    """``frame`` on the horizontal plane through its position at ``q_start``; q^1 moves 0.1 rad."""
    q0 = np.asarray(q_start, dtype=float)
    probe = load()
    data = probe.model.createData()
    pin.framesForwardKinematics(probe.model, data, q0)
    point = data.oMf[probe.frame_id(frame)].translation.copy()
    factors = np.where(np.arange(probe.n) % 2 == 0, 1.3, 0.7)
    wrong = {"link_factors": factors, "inertia": 1.3, "damping": 0.7, "stiffness": 1.3}
    return Case(
        name,
        load,
        lambda r: ConstrainedRobot(r, Plane(frame, point, (0, 0, 1)), q_ref=q0),
        q0,
        ARM_GAINS,
        wrong,
        0.01,
        lambda q1: Polynomial(q1, q1 + 0.1, 2.0),
    )


def arm_case(name: str) -> Case:
    """UR5 or Panda (fingers locked, default drives) on a plane through its tool point."""
    frame, q = ARMS[name]
    return plane_case(name, lambda: load_example_robot(name), frame, q)


def chain_urdf(n: int, length: float = 0.08, mass: float = 0.3) -> str:
    """URDF of an n-joint chain: rods of ``length`` [m], ``mass`` [kg] along x, axes z, y, z, ..."""
    ixx, iyy = 1e-4 * mass, mass * length**2 / 12 + 1e-4 * mass
    parts = [f'<robot name="chain{n}"><link name="l-1"/>']
    for i in range(n):
        parts.append(
            f'<link name="l{i}"><inertial><origin xyz="{length / 2} 0 0"/><mass value="{mass}"/>'
            f'<inertia ixx="{ixx}" iyy="{iyy}" izz="{iyy}" ixy="0" ixz="0" iyz="0"/></inertial>'
            f'</link><joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child '
            f'link="l{i}"/><origin xyz="{length if i else 0} 0 0"/><axis xyz="0 {i % 2} '
            f'{1 - i % 2}"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>'
        )
    parts.append(
        f'<link name="tip"/><joint name="tip_joint" type="fixed"><parent link="l{n - 1}"/>'
        f'<child link="tip"/><origin xyz="{length} 0 0"/></joint></robot>'
    )
    return "".join(parts)


def chain_case(n: int) -> Case:
    """The generated n-joint chain, one :class:`JointDrive` per joint, a plane on its tip."""
    text = chain_urdf(n)
    drives = Drives.uniform([f"j{i}" for i in range(n)], JointDrive(0.02, 0.2, 2000.0))
    q = 0.3 * np.sin(1.0 + np.arange(n))
    return plane_case(f"chain-{n}", lambda: load_urdf(text, drives, name=f"chain{n}"), "tip", q)


def record(case: Case, ticks: int) -> list[Measurement]:
    """Measurements (with rotor angles) of ``ticks`` ticks of a two-stage known closed loop."""
    ctrl, kept = case.controller("two-stage")[0], []
    inner = ctrl.step

    def step(m: Measurement) -> ControlOutput:
        kept.append(m)
        return inner(m)

    ctrl.step = step  # type: ignore[method-assign,assignment]
    ctrl.uses_rotor_angles = True  # RotorMeasurement is a Measurement: it feeds every controller
    simulate(
        case.plant,
        ctrl,
        case.x0,
        (ticks - 0.5) * ctrl.period,
        progress=False,
        raise_on_divergence=False,
    )
    return kept


def floor_calls(system: ConstrainedRobot, regressor: bool) -> dict[str, Callable]:
    """The Pinocchio calls a step cannot avoid, by name, on a private ``pin.Data``.

    Kinematics (joint Jacobians and their rate, the constraint frames' placement,
    Jacobian and Jacobian rate), ``crba``, Coriolis matrix, gravity; with
    ``regressor`` also the three joint-torque regressors of the polarized
    Slotine-Li regressor ``Y = [R(q'+w, 2w') - R(q'-w, -2w')] / 4 + R(0, 0)``.
    """
    model = system.robot.model
    data = model.createData()
    zero = np.zeros(system.n)

    def kinematics(m: Measurement) -> None:
        pin.computeJointJacobiansTimeVariation(model, data, m.q, m.dq)
        for fid in system.frame_ids:
            pin.updateFramePlacement(model, data, fid)
            pin.getFrameJacobian(model, data, fid, LWA)
            pin.getFrameJacobianTimeVariation(model, data, fid, LWA)

    calls: dict[str, Callable] = {
        "kinematics": kinematics,
        "crba": lambda m: pin.crba(model, data, m.q),
        "coriolis": lambda m: pin.computeCoriolisMatrix(model, data, m.q, m.dq),
        "gravity": lambda m: pin.computeGeneralizedGravity(model, data, m.q),
    }
    if regressor:

        def regressors(m: Measurement) -> None:
            q, v = m.q, m.dq  # stand-ins for (q' + w, 2 w'), (q' - w, -2 w'): same cost
            pin.computeJointTorqueRegressor(model, data, q, v, v)
            pin.computeJointTorqueRegressor(model, data, q, -v, v)
            pin.computeJointTorqueRegressor(model, data, q, zero, zero)

        calls["regressor x3"] = regressors
    return calls


def bench_case(
    case: Case, ticks: int, passes: int, breakdown: bool = True, python: bool = True
) -> list[dict]:
    """Rows ``step``, ``floor`` (and ``call:*``, ``step:python``) for every controller on one case.

    ``step`` is the controller as built by default (``backend="auto"``: the compiled
    step where available); with ``python``, ``step:python`` times the Python reference
    step in the same passes (its ``ratio``: python median / step median).
    """
    meas = record(case, ticks)
    ctrls, slow, calls = {}, {}, {}
    steps: dict[str, list[int]] = {k: [] for k in CONTROLLERS}
    slow_t: dict[str, list[int]] = {k: [] for k in CONTROLLERS}
    floor_t: dict[str, list[int]] = {k: [] for k in CONTROLLERS}  # interleaved with the steps
    for kind in CONTROLLERS:
        ctrls[kind], system = case.controller(kind)
        if python:
            slow[kind] = case.controller(kind, backend="python")[0]
        calls[kind] = floor_calls(system, regressor=kind == "adaptive-robust")
    for p in range(passes + 1):  # pass 0 warms up and is dropped
        for kind in CONTROLLERS:
            ctrls[kind].reset()
            _timed((ctrls[kind].step,), meas, steps[kind])
            _timed(tuple(calls[kind].values()), meas, floor_t[kind])
            if python:
                slow[kind].reset()
                _timed((slow[kind].step,), meas, slow_t[kind])
            if p == 0:
                steps[kind], floor_t[kind], slow_t[kind] = [], [], []
    rows = []
    base = {"robot": case.name, "n_joints": case.n}
    for kind in CONTROLLERS:
        s, f = summary(steps[kind]), summary(floor_t[kind])
        rows.append(
            {
                **base,
                "controller": kind,
                "metric": "step",
                **s,
                "ratio": s["median_us"] / f["median_us"],
            }
        )
        rows.append({**base, "controller": kind, "metric": "floor", **f, "ratio": 1.0})
        if python:
            ps = summary(slow_t[kind])
            rows.append(
                {
                    **base,
                    "controller": kind,
                    "metric": "step:python",
                    **ps,
                    "ratio": ps["median_us"] / s["median_us"],
                }
            )
    if breakdown:
        for name, fn in calls["adaptive-robust"].items():
            out: list[int] = []
            _timed((fn,), meas * passes, out)
            rows.append(
                {
                    **base,
                    "controller": "pinocchio",
                    "metric": f"call:{name}",
                    **summary(out),
                    "ratio": 1.0,
                }
            )
    return rows


def bench_simulation(
    sim_s: float,
    names: Sequence[str] | None = None,
    integrators: Sequence[str] = ("rk4", "dopri5"),
) -> list[dict]:
    """Rows ``sim`` (per-tick wall time, real-time factor) for each IRIS scenario.

    One row per scenario and integrator: metric ``sim`` for ``"rk4"`` at 1e-4 s (the
    default), ``sim:dopri5`` for ``"dopri5"``; ``backend`` says whether the plant ran
    natively.
    """
    from . import scenarios

    rows, stamps = [], []  # stamps: the start, then one per control tick

    def on_tick(t: float, x: np.ndarray, out: ControlOutput) -> None:
        stamps.append(time.perf_counter_ns())

    for name, integrator in itertools.product(names or scenarios.IRIS_SCENARIOS, integrators):
        built = scenarios.build(name, sim_s)
        stamps[:] = [time.perf_counter_ns()]
        log = simulate(
            built.plant,
            built.controller,
            built.x0,
            built.duration,
            integrator=integrator,
            progress=False,
            on_tick=on_tick,
            raise_on_divergence=False,
        )
        wall = (time.perf_counter_ns() - stamps[0]) * 1e-9
        simulated = max(len(stamps) - 2, 1) * built.controller.period  # ticks at 0, T, ..., t_end
        stamps += [] if len(stamps) > 1 else [time.perf_counter_ns()]
        rows.append(
            {
                "robot": "iris",
                "controller": name,
                "metric": "sim" if integrator == "rk4" else f"sim:{integrator}",
                "n_joints": 2,
                **summary(np.diff(stamps)),
                "sim_s": simulated,
                "wall_s": wall,
                "ratio": simulated / wall,
                "status": log.metadata.get("status", "?"),
                "integrator": integrator,
                "backend": built.plant.backend,
            }
        )
    return rows


def run(
    quick: bool = False,
    robots: Sequence[str] | None = None,
    simulation: bool = True,
    scaling: bool = True,
) -> dict[str, Any]:
    """Run the benchmarks; ``{"meta": {...}, "rows": [...]}`` (see the module docstring)."""
    robots = ROBOTS if robots is None else robots
    cfg = MODES["quick" if quick else "full"]
    rows: list[dict] = []
    started = time.perf_counter()
    for name in robots:
        case = iris_case() if name == "iris" else arm_case(name)
        rows += bench_case(case, cfg["ticks"], cfg["passes"])
    if simulation:
        rows += bench_simulation(cfg["sim_s"])
    if scaling:
        for n in cfg["chain"]:
            rows += bench_case(
                chain_case(n), cfg["chain_ticks"], cfg["chain_passes"], False, python=False
            )
    meta = {
        "mode": "quick" if quick else "full",
        **{k: v for k, v in cfg.items()},
        "python": platform.python_version(),
        "pinocchio": pin.__version__,
        "numpy": np.__version__,
        "machine": platform.machine(),
        "date": time.ctime(),
        "elapsed_s": time.perf_counter() - started,
    }
    return {"meta": meta, "rows": rows}


def markdown(result: dict[str, Any]) -> str:
    """Markdown tables of :func:`run`'s result: steps, Pinocchio calls, simulation, scaling."""
    rows = result["rows"]
    floor = {(r["robot"], r["controller"]): r for r in rows if r["metric"] == "floor"}
    slow = {(r["robot"], r["controller"]): r for r in rows if r["metric"] == "step:python"}

    def python_cells(r: dict) -> str:
        ps = slow.get((r["robot"], r["controller"]))
        return "- | -" if ps is None else f"{ps['median_us']:.1f} | {ps['ratio']:.1f}"

    out = [
        f"flexjoint bench ({result['meta']['mode']}): times per step [us]",
        "",
        "| robot | controller | step median | IQR | p90 | floor median | step / floor | steps "
        "| python step | python / step |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    out += [
        f"| {r['robot']} | {r['controller']} | {r['median_us']:.1f} | {r['iqr_us']:.1f} | "
        f"{r['p90_us']:.1f} | {floor[r['robot'], r['controller']]['median_us']:.1f} | "
        f"{r['ratio']:.2f} | {r['n']} | {python_cells(r)} |"
        for r in rows
        if r["metric"] == "step" and not r["robot"].startswith("chain-")
    ]
    out += [
        "",
        "| robot | floor part (Pinocchio) | median [us] | IQR [us] |",
        "| --- | --- | ---: | ---: |",
    ]
    out += [
        f"| {r['robot']} | {r['metric'][5:]} | {r['median_us']:.2f} | {r['iqr_us']:.2f} |"
        for r in rows
        if r["metric"].startswith("call:")
    ]
    out += [
        "",
        "| scenario | integrator | plant | simulated [s] | wall [s] | real-time factor "
        "| tick median [us] | tick p90 [us] | status |",
        "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | --- |",
    ]
    out += [
        f"| {r['controller']} | {r.get('integrator', 'rk4')} | {r.get('backend', 'python')} | "
        f"{r['sim_s']:.3f} | {r['wall_s']:.2f} | {r['ratio']:.2f} | "
        f"{r['median_us']:.0f} | {r['p90_us']:.0f} | {r['status']} |"
        for r in rows
        if r["metric"].startswith("sim")
    ]
    return "\n".join(out + scaling_table(rows)) + "\n"


def _scaling(rows: Sequence[dict]) -> dict[int, dict[str, float]]:
    table: dict[int, dict[str, float]] = {}
    for r in rows:
        if r["robot"].startswith("chain-") and r["metric"] in ("step", "floor"):
            table.setdefault(r["n_joints"], {})[f"{r['controller']}/{r['metric']}"] = r["median_us"]
    return dict(sorted(table.items()))


def scaling_table(rows: Sequence[dict]) -> list[str]:
    """Markdown lines: step and floor medians [us] against the chain's number of joints."""
    t = _scaling(rows)
    if not t:
        return []
    head = " | ".join(f"{c} step | floor | ratio" for c in CONTROLLERS)
    out = ["", f"| joints | {head} |", "| ---: |" + " ---: |" * (3 * len(CONTROLLERS))]
    for n, v in t.items():
        out.append(
            f"| {n} | "
            + " | ".join(
                f"{v[c + '/step']:.0f} | {v[c + '/floor']:.0f} | "
                f"{v[c + '/step'] / v[c + '/floor']:.2f}"
                for c in CONTROLLERS
            )
            + " |"
        )
    lo, hi = t[min(t)], t[max(t)]
    out.append(
        f"| growth {min(t)} -> {max(t)} | "
        + " | ".join(
            f"x{hi[c + '/step'] / lo[c + '/step']:.1f} | "
            f"x{hi[c + '/floor'] / lo[c + '/floor']:.1f} | "
            for c in CONTROLLERS
        )
        + " |"
    )
    return out


def plot_scaling(rows: Sequence[dict], path: str) -> None:
    """Write the scaling figure (step and floor medians [us] against joints) as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = _scaling(rows)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for i, c in enumerate(CONTROLLERS):
        ax.plot(list(t), [v[c + "/step"] for v in t.values()], "o-", color=f"C{i}", label=c)
        ax.plot(
            list(t),
            [v[c + "/floor"] for v in t.values()],
            "s--",
            color=f"C{i}",
            alpha=0.6,
            label=f"{c} floor",
        )
    ax.set(
        yscale="log",
        xlabel="joints n",
        ylabel="median time per step [us]",
        title="controller step vs Pinocchio floor (serial chain, plane on the tip)",
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def add_bench_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``bench`` sub-command to an ``argparse`` sub-parser collection."""
    p = subparsers.add_parser("bench", help="benchmark controller steps, the floor, simulation")
    p.add_argument("--quick", action="store_true", help="a short run that proves it works")
    p.add_argument("--json", default=None, metavar="FILE", help="write the rows as JSON")
    p.add_argument("--plot", default=None, metavar="FILE", help="write the scaling figure (PNG)")
    p.add_argument("--robots", nargs="+", default=list(ROBOTS), choices=ROBOTS)
    p.add_argument("--no-sim", action="store_true", help="skip the simulation-speed benchmark")
    p.add_argument("--no-scaling", action="store_true", help="skip the scaling benchmark")
    p.set_defaults(func=run_bench)
    return p


def run_bench(args: argparse.Namespace) -> int:
    """Run ``flexjoint bench`` from parsed arguments; print Markdown; return 0."""
    result = run(
        args.quick,
        getattr(args, "robots", None),
        not getattr(args, "no_sim", False),
        not getattr(args, "no_scaling", False) or bool(args.plot),
    )
    print(markdown(result), end="")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(result, fh, indent=1)
    if args.plot:
        plot_scaling(result["rows"], args.plot)
    return 0


__all__ = [
    "CONTROLLERS",
    "ROBOTS",
    "Case",
    "add_bench_parser",
    "arm_case",
    "bench_case",
    "bench_simulation",
    "chain_case",
    "chain_urdf",
    "floor_calls",
    "iris_case",
    "markdown",
    "plot_scaling",
    "record",
    "run",
    "run_bench",
    "summary",
]

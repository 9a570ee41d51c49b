"""The free flexible Panda under a fixed torque: flexjoint's native loop against MuJoCo.

Run ``python benchmarks/bench_mujoco.py [--seconds 10] [--repeat 3]`` (needs the ``bench``
extra: ``pip install -e .[bench]``, which brings ``mujoco``). Both simulators run the same
model, built here from flexjoint's Pinocchio model of Panda (fingers locked, default
drives): the links as nested bodies with the same placements and inertias, one rotor hinge
per joint (a world-fixed body with ``armature = I_m`` and ``damping = B_m``) and a fixed
tendon spring ``K_s (q_m - q)`` between rotor and link, no contacts, gravity -9.81 z,
``integrator="RK4"`` at ``timestep = 1e-4`` s, a motor on each rotor holding the fixed
torque. flexjoint: ``ConstantTorque`` at 1 kHz in the whole-run native loop, once with RK4
steps of 1e-4 s (the same steps) and once with ``integrator="rk8"`` (the order-8 formula of
DOP853) in one step of 1e-3 s a tick: 12 derivatives a tick instead of 40. The start: the
static equilibrium of ``u = G(q0)`` (links at ``q0``, the arm hanging down, ``q_m = q0 +
K_s^-1 G(q0)``) with every rotor turned 0.01 rad further, at rest: the arm vibrates on its
springs and the joints with vertical axes drift (no chaotic swinging, so that the step
error, not the sensitivity of the motion, is what the accuracy measures). Accuracy: each
simulator against itself with RK4 at an 8 times finer step (the largest |q - q_fine| [rad]
at the 1 s samples), and the two fine runs against each other. Wall times are medians of
``--repeat`` runs, measured in the same process, one after the other.
"""

from __future__ import annotations

import argparse
import statistics
import time

import mujoco
import numpy as np
import pinocchio as pin

import flexjoint as fj

#: The arm hanging down (shoulder turned by pi, slightly bent): with a fixed torque only a
#: gravity minimum is a stable rest (the rotors add no position feedback).
Q0 = np.array([0.0, np.pi, 0.0, -0.3, 0.0, 0.3, 0.0])
AXES = {"JointModelRX": "1 0 0", "JointModelRY": "0 1 0", "JointModelRZ": "0 0 1"}


def _v(a: np.ndarray) -> str:
    return " ".join(f"{x:.17g}" for x in np.asarray(a).ravel())


def mjcf(robot: fj.FlexibleJointRobot, timestep: float) -> str:
    """The MJCF of ``robot`` (links, rotor hinges with armature, tendon springs)."""
    model = robot.model
    children: dict[int, list[int]] = {}
    for j in range(1, model.njoints):
        children.setdefault(int(model.parents[j]), []).append(j)

    def body(j: int) -> str:
        M = model.jointPlacements[j]
        Y = model.inertias[j]
        quat = pin.Quaternion(M.rotation)
        J = Y.inertia
        full = [J[0, 0], J[1, 1], J[2, 2], J[0, 1], J[0, 2], J[1, 2]]
        axis = AXES[model.joints[j].shortname()]
        inner = "".join(body(c) for c in children.get(j, []))
        return (
            f'<body name="link{j}" pos="{_v(M.translation)}" '
            f'quat="{quat.w:.17g} {quat.x:.17g} {quat.y:.17g} {quat.z:.17g}">'
            f'<inertial pos="{_v(Y.lever)}" mass="{Y.mass:.17g}" fullinertia="{_v(full)}"/>'
            f'<joint name="q{j}" type="hinge" axis="{axis}" '
            f'armature="{model.armature[j - 1]:.17g}"/>{inner}</body>'
        )

    n = robot.n
    rotors = "".join(
        f'<body name="rotor{i}"><inertial pos="0 0 0" mass="1e-9" diaginertia="1e-12 1e-12 '
        f'1e-12"/><joint name="m{i}" type="hinge" axis="0 0 1" '
        f'armature="{robot.rotor_inertia[i]:.17g}" damping="{robot.rotor_damping[i]:.17g}"/>'
        "</body>"
        for i in range(n)
    )
    tendons = "".join(
        f'<fixed stiffness="{robot.stiffness[i]:.17g}" springlength="0">'
        f'<joint joint="m{i}" coef="1"/><joint joint="q{i + 1}" coef="-1"/></fixed>'
        for i in range(n)
    )
    motors = "".join(f'<motor joint="m{i}" gear="1"/>' for i in range(n))
    links = "".join(body(c) for c in children.get(0, []))
    return (
        f'<mujoco><option timestep="{timestep:.17g}" integrator="RK4" gravity="0 0 -9.81">'
        '<flag contact="disable"/></option>'
        f"<worldbody>{links}{rotors}</worldbody><tendon>{tendons}</tendon>"
        f"<actuator>{motors}</actuator></mujoco>"
    )


def rest_start(robot: fj.FlexibleJointRobot) -> tuple[np.ndarray, np.ndarray]:
    """(u, q_m0): the fixed torque G(q0) [N m] and the rotors' start [rad]."""
    u = robot.gravity(Q0)
    return u, Q0 + u / robot.stiffness + 0.01


def run_mujoco(robot: fj.FlexibleJointRobot, seconds: float, h: float, u: np.ndarray):
    """(wall [s], q at each whole second (S, n)) of MuJoCo with step h [s]."""
    m = mujoco.MjModel.from_xml_string(mjcf(robot, h))
    d = mujoco.MjData(m)
    n = robot.n
    d.qpos[:n] = Q0
    d.qpos[n:] = rest_start(robot)[1]
    d.ctrl[:] = u
    per = int(round(1.0 / h))
    samples = []
    start = time.perf_counter()
    for _ in range(int(round(seconds))):
        mujoco.mj_step(m, d, nstep=per)
        samples.append(d.qpos[:n].copy())
    return time.perf_counter() - start, np.array(samples)


def run_flexjoint(
    robot: fj.FlexibleJointRobot, seconds: float, h: float, u: np.ndarray, integrator: str = "rk4"
):
    """(wall [s], q at each whole second (S, n)) of flexjoint's native loop with steps h."""
    plant = fj.Plant(fj.ConstrainedRobot(robot, []), backend="native")
    x0 = np.concatenate([Q0, np.zeros(robot.n), rest_start(robot)[1], np.zeros(robot.n)])
    ctrl = fj.ConstantTorque(u)
    start = time.perf_counter()
    log = fj.simulate(
        plant, ctrl, x0, seconds, max_step=h, integrator=integrator, progress=False, loop="native"
    )
    wall = time.perf_counter() - start
    every = int(round(1.0 / ctrl.period))
    return wall, log.q[every::every]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated time [s]")
    parser.add_argument("--repeat", type=int, default=3, help="timed runs of each")
    args = parser.parse_args(argv)
    robot = fj.load_example_robot("panda").with_urdf_friction(False)  # MJCF has none
    u = rest_start(robot)[0]
    h, fine = 1e-4, 1e-4 / 8
    walls: dict[str, list[float]] = {"flexjoint": [], "rk8": [], "mujoco": []}
    for _ in range(args.repeat):  # alternated, so that load changes hit all
        w, q_fj = run_flexjoint(robot, args.seconds, h, u)
        walls["flexjoint"].append(w)
        w, q_rk8 = run_flexjoint(robot, args.seconds, 1e-3, u, "rk8")
        walls["rk8"].append(w)
        w, q_mj = run_mujoco(robot, args.seconds, h, u)
        walls["mujoco"].append(w)
    _, q_fj_fine = run_flexjoint(robot, args.seconds, fine, u)
    _, q_mj_fine = run_mujoco(robot, args.seconds, fine, u)
    t_fj, t_mj = statistics.median(walls["flexjoint"]), statistics.median(walls["mujoco"])
    t_rk8 = statistics.median(walls["rk8"])
    print(f"free flexible Panda, fixed torque G(q0), {args.seconds:g} s, RK4 at {h:g} s")
    print(f"mujoco {mujoco.__version__}, flexjoint {fj.__version__}, median of {args.repeat}")
    print("| simulator | wall [s] | max abs(q - q_fine) at 1 s samples [rad] |")
    print("| --- | ---: | ---: |")
    print(f"| flexjoint (native loop) | {t_fj:.3f} | {np.max(np.abs(q_fj - q_fj_fine)):.2e} |")
    err_rk8 = np.max(np.abs(q_rk8 - q_fj_fine))
    print(f"| flexjoint (native loop, rk8 at 1e-3 s) | {t_rk8:.3f} | {err_rk8:.2e} |")
    print(f"| MuJoCo | {t_mj:.3f} | {np.max(np.abs(q_mj - q_mj_fine)):.2e} |")
    print(f"flexjoint / MuJoCo wall: RK4 {t_fj / t_mj:.3f}, rk8 {t_rk8 / t_mj:.3f}")
    print(f"fine runs, flexjoint vs MuJoCo: {np.max(np.abs(q_fj_fine - q_mj_fine)):.2e} rad")
    print(f"motion: max abs(q - q0) at the samples = {np.max(np.abs(q_fj - Q0)):.3e} rad")


if __name__ == "__main__":
    main()

"""What a real controller can measure (assumption A1), as immutable records.

A controller receives a :class:`Measurement` and nothing else from the plant:
``q_l, q_l', tau_s, tau_s', lambda, lambda'`` and the time. Baselines that
the paper feeds with rotor angles receive a :class:`RotorMeasurement`, which
adds ``q_m, q_m'``.

With rigid joints (docs/rigid_joints.md) the spring signals ``tau_s``, ``tau_s'``
and the rotor angles ``q_m``, ``q_m'`` have one entry per **flexible** joint
(n_f,), in joint order (``robot.flexible_joints``); a rigid joint has no spring.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, slots=True)
class Measurement:
    """Sensor readings at one control tick (A1).

    Attributes
    ----------
    t
        Time [s].
    q
        Link angles q_l (n,) [rad].
    dq
        Link velocities q_l' (n,) [rad/s].
    tau_s
        Joint (spring) torques (n_f,) [N m] of the flexible joints (n_f = n when
        no joint is rigid).
    dtau_s
        Their rates tau_s' (n_f,) [N m/s].
    lam
        Constraint multipliers lambda (kappa,) [units of the constraint's Phi].
    dlam
        Their rates lambda' (kappa,) [per s].
    """

    t: float
    q: np.ndarray
    dq: np.ndarray
    tau_s: np.ndarray
    dtau_s: np.ndarray
    lam: np.ndarray
    dlam: np.ndarray


@dataclass(frozen=True, slots=True)
class RotorMeasurement(Measurement):
    """A1 plus the link-side rotor angles, for the rigid baseline with rotor feedback.

    Attributes
    ----------
    qm
        Link-side rotor angles q_m (n_f,) [rad] of the flexible joints.
    dqm
        Their rates (n_f,) [rad/s].
    """

    qm: np.ndarray = None  # type: ignore[assignment]
    dqm: np.ndarray = None  # type: ignore[assignment]


A1_FIELDS: tuple[str, ...] = ("t", "q", "dq", "tau_s", "dtau_s", "lam", "dlam")

__all__ = ["A1_FIELDS", "Measurement", "RotorMeasurement"]

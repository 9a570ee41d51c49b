"""What a real controller can measure (assumption A1), as immutable records.

A controller receives a :class:`Measurement` and nothing else from the plant:
``q_l, q_l', tau_s, tau_s', lambda, lambda'`` and the time. Baselines that
the paper feeds with rotor angles receive a :class:`RotorMeasurement`, which
adds ``q_m, q_m'``.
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
        Joint (spring) torques (n,) [N m].
    dtau_s
        Their rates tau_s' (n,) [N m/s].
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
        Link-side rotor angles q_m (n,) [rad].
    dqm
        Their rates (n,) [rad/s].
    """

    qm: np.ndarray = None  # type: ignore[assignment]
    dqm: np.ndarray = None  # type: ignore[assignment]


A1_FIELDS: tuple[str, ...] = ("t", "q", "dq", "tau_s", "dtau_s", "lam", "dlam")

__all__ = ["A1_FIELDS", "Measurement", "RotorMeasurement"]

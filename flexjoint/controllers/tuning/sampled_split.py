"""The tick-map Jacobian by the chain rule: the plant's part once, the controller's per gain set.

:func:`~.sampled.tick_jacobian` differences the whole period's map (the plant on the
constraint, the measurement, the controller's tick, the plant integrated over ``T``)
in every direction, for every controller it is asked about. The gain design asks about
many controllers that differ only in their gains, at the same points of the same
reference (docs/gain_design.md, "What it costs"). The map is a composition

``xi -> (x, m)`` (the state on the constraint and the measurement; no gains),
``(m, c) -> (u, c')`` (the controller's tick, ``c`` its state: the gains are here),
``(x, u) -> y`` (the plant over one period, ``u`` held; no gains),

so :class:`PlantPart` differences the two plant maps once per point, and
:func:`split_jacobian` differences only the controller's tick per controller and
multiplies the three. It equals :func:`~.sampled.tick_jacobian` to the accuracy of the
differences (``tests/test_sampled_split.py``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from flexjoint.controllers.state import ControllerState
from flexjoint.controllers.tuning.loops import radius
from flexjoint.controllers.tuning.sampled import SampledMargin, TickMap, dominant_joint
from flexjoint.plant.measurement import Measurement, RotorMeasurement
from flexjoint.plant.plant import Plant


def _difference(f: Callable[[np.ndarray], np.ndarray], x0: np.ndarray, step: float) -> np.ndarray:
    """Central-difference Jacobian of ``f`` at ``x0``, relative step ``step`` (as tick_jacobian)."""
    cols = []
    for i in range(x0.size):
        h = step * max(1.0, abs(x0[i]))
        e = np.zeros_like(x0)
        e[i] = h
        cols.append((f(x0 + e) - f(x0 - e)) / (2 * h))
    return np.array(cols).T


def _fields(rotor: bool) -> tuple[str, ...]:
    base = ("q", "dq", "tau_s", "dtau_s", "lam", "dlam")
    return base + ("qm", "dqm") if rotor else base


class PlantPart:
    """The gain-free parts of one period's map at a point of the reference, differenced once.

    Parameters
    ----------
    controller
        A composed controller (its reference and time give the point; any gains).
    plant
        The loop's plant.
    t
        The reference time [s].
    step
        Relative finite-difference step.
    """

    def __init__(self, controller: Any, plant: Plant, t: float, step: float = 1e-6) -> None:
        F = TickMap(controller, plant, t)
        self.t, self.step, self.map = float(t), float(step), F
        self.rotor = bool(getattr(controller, "uses_rotor_angles", False))
        self.n, self.k, self.f, self.nf = F.n, F.k, F.f, F.nf
        self.ind = F.sys.independent
        self.xi0 = F.xi0
        self.x0, m = self._measured(self.xi0)
        self.sizes = [np.size(getattr(m, name)) for name in _fields(self.rotor)]
        self.m0 = self._vector(m)
        self.D = _difference(lambda xi: np.concatenate(self._split(xi)), self.xi0, step)
        c = self.xi0[2 * self.f + 2 * self.nf :]
        state = ControllerState(c[: self.k], F.P, c[self.k : self.k + self.n],
                                c[self.k + self.n : self.k + 2 * self.n])  # fmt: skip
        u = np.asarray(controller.tick(m, state)[0].u, dtype=float)  # the u advanced with at xi0
        nx = self.x0.size
        advance = lambda z: plant.advance(z[:nx], z[nx:], controller.period)  # noqa: E731
        self.A = _difference(advance, np.concatenate([self.x0, u]), step)

    def _measured(self, xi: np.ndarray) -> tuple[np.ndarray, Measurement]:
        F, f, nf, k, n = self.map, self.f, self.nf, self.k, self.n
        q1, dq1 = xi[:f], xi[f : 2 * f]
        rotors, c = xi[2 * f : 2 * f + 2 * nf], xi[2 * f + 2 * nf :]
        q = F.sys.full(q1, F.sys.sigma(q1, F.q2_guess))
        x = np.concatenate([q, F.sys.L(q) @ dq1, rotors])
        return x, F.p.measure(F.t, x, c[k + 2 * n :], rotor=self.rotor)

    def _vector(self, m: Measurement) -> np.ndarray:
        return np.concatenate([np.atleast_1d(np.asarray(getattr(m, name), float))
                               for name in _fields(self.rotor)])  # fmt: skip

    def _split(self, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x, m = self._measured(xi)
        return x, self._vector(m)

    def measurement(self, vector: np.ndarray) -> Measurement:
        """The measurement at time t with the fields of ``vector`` (as :meth:`_vector` lays out)."""
        parts, i = [], 0
        for size in self.sizes:
            parts.append(vector[i : i + size].copy())
            i += size
        cls = RotorMeasurement if self.rotor else Measurement
        return cls(self.t, *parts)


def split_jacobian(controller: Any, part: PlantPart) -> np.ndarray:
    """The tick map's Jacobian at ``part``'s point for ``controller``, by the chain rule.

    Only the controller's tick is differenced (with respect to the measurement and its
    own state ``z, tau_sd_prev, tau_sd'_prev``); ``part`` gives the rest.
    """
    n, k, f, nf = part.n, part.k, part.f, part.nf
    P = controller.state.P_hat
    nm, nc = part.m0.size, k + 2 * n
    xi0, nx = part.xi0, part.x0.size
    c0 = xi0[2 * f + 2 * nf : 2 * f + 2 * nf + nc]  # z, tau_sd_prev, tau_sd'_prev

    def tick(w: np.ndarray) -> np.ndarray:
        m = part.measurement(w[:nm])
        c = w[nm:]
        state = ControllerState(c[:k], P, c[k : k + n], c[k + n :])
        out, new = controller.tick(m, state)
        parts = (out.u, new.z, new.tau_sd_prev, new.tau_sd_dot_prev)
        return np.concatenate([np.asarray(p, dtype=float) for p in parts])

    C = _difference(tick, np.concatenate([part.m0, c0]), part.step)
    S = np.zeros((nc, xi0.size))  # the controller state's rows of xi
    S[:, 2 * f + 2 * nf : 2 * f + 2 * nf + nc] = np.eye(nc)
    inputs = np.vstack([part.D[nx:], S])  # d(m, c) / d xi
    out = C @ inputs  # d(u, c') / d xi
    du = out[:n]
    dy = part.A[:, :nx] @ part.D[:nx] + part.A[:, nx:] @ du
    ind = part.ind
    rows = np.concatenate([ind, n + ind, np.arange(2 * n, 2 * n + 2 * nf)])
    return np.vstack([dy[rows], out[n:], du])


def split_margin(controller: Any, parts: list[PlantPart]) -> SampledMargin:
    """:func:`~.sampled.sampled_margin` of ``controller`` at the points of ``parts``."""
    radii, joints = np.zeros(len(parts)), np.zeros(len(parts), dtype=int)
    for i, part in enumerate(parts):
        J = split_jacobian(controller, part)
        radii[i] = radius(J)
        joints[i] = dominant_joint(J, part.map.p)
    return SampledMargin(np.array([p.t for p in parts]), radii, joints)


__all__ = ["PlantPart", "split_jacobian", "split_margin"]

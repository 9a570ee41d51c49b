"""Physical rotational inertias: the check, every violation at once, and the nearest valid one.

A body's inertia tensor about its centre of mass ``I`` (3 x 3, symmetric) is physical
when its principal moments ``d`` (eigenvalues) are >= 0 and satisfy the triangle
inequality ``d_a + d_b >= d_c`` for every ordering (both follow from ``I = int
(|r|^2 1 - r r^T) dm`` with ``dm >= 0``). :func:`inertia_problem` says what is wrong
with one tensor; :func:`check_inertias` reads every ``<inertial>`` of a URDF and
raises **one** error naming every link at fault (or repairs them).

Repair (:func:`nearest_physical_inertia`): the nearest physical tensor in the
Frobenius norm ``||I' - I||_F``. The set of physical tensors is convex and depends on
the eigenvalues only (it is invariant under rotations and permutations), so the
nearest one keeps the principal axes ``R`` of ``I = R diag(d) R^T`` and replaces
``d`` by its Euclidean projection onto the polyhedral cone ``{d_i >= 0, d_a + d_b >=
d_c}`` (Lewis 1996, "Convex analysis on the Hermitian matrices", SIAM J. Optim. 6(1),
Theorem 4.3 for spectral sets; ``||I' - I||_F = ||d' - d||_2``). The projection onto
the cone is exact: every set of active constraints is tried and the nearest feasible
candidate kept. Mass and centre of mass are never changed. docs/your_own_arm.md.
"""

from __future__ import annotations

import itertools
import math
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from flexjoint.exceptions import RobotModelError

#: Relative tolerance of the inertia checks (eigenvalues, triangle inequality).
INERTIA_RTOL = 1e-9
#: Absolute tolerance of the inertia checks [kg m^2] (rounding in URDF files).
INERTIA_ATOL = 1e-12
#: The attributes of a URDF ``<inertia>`` element.
KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
#: The cone of physical principal moments: ``G @ d >= 0``.
_G = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 1, 1], [1, -1, 1], [1, 1, -1]], dtype=float)


def inertia_tolerance(moments: np.ndarray) -> float:
    """Tolerance [kg m^2] of the checks for a tensor with these principal moments."""
    return INERTIA_RTOL * float(np.max(np.abs(moments))) + INERTIA_ATOL


def inertia_problem(inertia: np.ndarray) -> str | None:
    """What makes ``inertia`` (3, 3) [kg m^2] unphysical, in words; None if it is physical."""
    d = np.linalg.eigvalsh(np.asarray(inertia, dtype=float))
    tol = inertia_tolerance(d)
    moments = np.round(d, 9).tolist()
    tensor = np.asarray(inertia, dtype=float)
    if d[0] < -tol:
        return (
            f"an inertia tensor that is not positive semi-definite (principal moments "
            f"{moments} [kg m^2], one negative; ixx={tensor[0, 0]:g}, iyy={tensor[1, 1]:g}, "
            f"izz={tensor[2, 2]:g})"
        )
    if d[0] + d[1] < d[2] - tol:
        return (
            f"an inertia tensor violating the triangle inequality: principal moments "
            f"{moments} [kg m^2] have {d[0]:.6g} + {d[1]:.6g} < {d[2]:.6g}"
        )
    return None


def _project_moments(d: np.ndarray) -> np.ndarray:
    """Euclidean projection of ``d`` (3,) onto the cone ``G d >= 0`` (exact, by active sets)."""
    if np.all(_G @ d >= -inertia_tolerance(d)):
        return d.copy()
    best, best_dist = np.zeros(3), float(np.linalg.norm(d))  # the apex is always feasible
    for size in (1, 2):
        for rows in itertools.combinations(range(len(_G)), size):
            A = _G[list(rows)]
            x = d - A.T @ np.linalg.lstsq(A @ A.T, A @ d, rcond=None)[0]
            dist = float(np.linalg.norm(x - d))
            if dist < best_dist and np.all(_G @ x >= -1e-15 * max(1.0, float(np.abs(d).max()))):
                best, best_dist = x, dist
    return best


def nearest_physical_inertia(inertia: np.ndarray) -> np.ndarray:
    """The physical tensor nearest to ``inertia`` (3, 3) [kg m^2] in the Frobenius norm.

    Same principal axes; principal moments projected onto ``{d_i >= 0, d_a + d_b >= d_c}``
    (module docstring). A physical tensor is returned unchanged.
    """
    inertia = 0.5 * (np.asarray(inertia, dtype=float) + np.asarray(inertia, dtype=float).T)
    d, R = np.linalg.eigh(inertia)
    projected = _project_moments(d)
    if np.array_equal(projected, d):
        return inertia
    out: np.ndarray = R @ np.diag(projected) @ R.T
    return 0.5 * (out + out.T)


@dataclass(frozen=True)
class InertiaRepair:
    """One link's inertia moved to the nearest physical one (:func:`nearest_physical_inertia`).

    Attributes
    ----------
    link
        The URDF link's name.
    before, after
        The tensor about the centre of mass as published and as repaired (3, 3) [kg m^2].
    """

    link: str
    before: np.ndarray
    after: np.ndarray

    @property
    def moved(self) -> float:
        """``||after - before||_F`` [kg m^2]."""
        return float(np.linalg.norm(self.after - self.before))

    @property
    def relative(self) -> float:
        """:attr:`moved` over ``||before||_F`` (0.01 is 1 %)."""
        size = float(np.linalg.norm(self.before))
        return self.moved / size if size > 0 else 0.0

    def describe(self) -> str:
        """One phrase: the link, how far its inertia moved (absolute and relative)."""
        return f"{self.link} moved {self.moved:.3g} kg m^2 ({100 * self.relative:.2g} %)"

    def to_dict(self) -> dict[str, object]:
        """A JSON-ready record: link, moved [kg m^2], relative, before and after (3 x 3)."""
        return {
            "link": self.link,
            "moved": self.moved,
            "relative": self.relative,
            "before": self.before.tolist(),
            "after": self.after.tolist(),
        }


def _tensor(element: ET.Element, where: str, link: str) -> np.ndarray:
    """The (3, 3) tensor of an ``<inertia>`` element, or a :class:`RobotModelError`."""
    v = {}
    for key in KEYS:
        text = element.get(key, "0")
        try:
            v[key] = float(text)
        except ValueError:
            v[key] = math.nan
        if not math.isfinite(v[key]):
            raise RobotModelError(
                f"{where}: link {link!r} inertia {key} is {text!r}; it must be 1 finite "
                "number(s): fix the URDF"
            )
    return np.array(
        [
            [v["ixx"], v["ixy"], v["ixz"]],
            [v["ixy"], v["iyy"], v["iyz"]],
            [v["ixz"], v["iyz"], v["izz"]],
        ]
    )


def check_inertias(
    links: Iterable[ET.Element], where: str, repair: bool = False
) -> list[InertiaRepair]:
    """Check every link's ``<inertial>``; one error for all the violations, or repair them.

    Parameters
    ----------
    links
        The ``<link>`` elements whose inertia enters the dynamics.
    where
        How to name the source in messages.
    repair
        Replace each unphysical tensor in the XML (in place) by the nearest physical
        one instead of refusing it.

    Returns
    -------
    list of InertiaRepair
        The links repaired (empty without ``repair``).

    Raises
    ------
    RobotModelError
        Listing every link with a negative or non-finite mass, and (without
        ``repair``) every unphysical inertia tensor, in one message.
    """
    problems: list[str] = []
    repairs: list[InertiaRepair] = []
    for link in links:
        name = str(link.get("name"))
        mass_el = link.find("inertial/mass")
        if mass_el is not None:
            raw = mass_el.get("value")
            try:
                mass = float(raw or "nan")
            except ValueError:
                mass = math.nan
            if not (math.isfinite(mass) and mass >= 0):
                problems.append(
                    f"link {name!r} has mass {raw!r} (masses must be >= 0 [kg] and finite)"
                )
        element = link.find("inertial/inertia")
        if element is None:
            continue
        tensor = _tensor(element, where, name)
        problem = inertia_problem(tensor)
        if problem is None:
            continue
        if not repair:
            problems.append(f"link {name!r} has {problem}")
            continue
        after = nearest_physical_inertia(tensor)
        for key, (i, j) in zip(KEYS, ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)), strict=True):
            element.set(key, repr(float(after[i, j])))
        repairs.append(InertiaRepair(name, tensor, after))
    if problems:
        fix = (
            "; masses cannot be repaired: fix the URDF"
            if repair or all("mass" in p for p in problems)
            else "; no body has such inertias: fix the URDF, or load it with "
            "repair_inertia=True (CLI: --repair-inertia) to use the nearest physical ones"
        )
        count = f"{len(problems)} physical problem{'s' if len(problems) > 1 else ''}"
        raise RobotModelError(f"{where}: {count}: " + "; ".join(problems) + fix)
    return repairs


__all__ = [
    "INERTIA_ATOL",
    "INERTIA_RTOL",
    "InertiaRepair",
    "check_inertias",
    "inertia_problem",
    "inertia_tolerance",
    "nearest_physical_inertia",
]

"""Why no gains exist: the physical causes of a joint's loop that the design cannot stabilise.

:func:`~flexjoint.controllers.tuning.design.design_gains` searches rates; when none is stable
with the margin it raises :class:`~flexjoint.controllers.errors.NoGainsError`, and the message
says which joint, which loop, and what in the arm's physics makes it hard at this period
(docs/gain_design.md, "When no gains exist"), each with its numbers:

* **a spring mode above the Nyquist rate** ``pi / T``: the free mode of the link
  (effective inertia ``a``) against the rotor (``I_m``) on the spring ``K_s``,
  ``sqrt(K_s (1/a + 1/I_m))``, underdamped (the link's friction slope ``c`` below
  ``2 sqrt(a K_s)``), or the rotor on its spring with the link held,
  ``sqrt(K_s / I_m)``: sampled once per period, the controller sees it aliased and
  cannot damp it;
* **a steep friction slope**: ``c T / a`` of order 1 or more: the model compensates the
  friction at the measured velocity, a period late;
* **a light link on a heavy rotor**: ``I_m / a`` large: the link moves the rotor only
  through the spring, and Lemma 1's floor on ``K_lD`` (``1 / (4 Lambda_t^2 K_tD)``) is
  large against the motion loop's own limit (about ``2 a / T``).

:func:`~.period.period_with_gains` finds a shorter period with gains.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flexjoint.controllers.errors import NoGainsError
from flexjoint.controllers.tuning.loops import link_friction_slopes

#: Friction slopes ``c T / a`` from this on are named.
FRICTION_SLOPE = 1.0
#: Rotor-to-link inertia ratios ``I_m / a`` from this on are named.
INERTIA_RATIO = 100.0


def causes(robot: Any, inertia: np.ndarray, j: int, T: float) -> tuple[list[str], float | None]:
    """The physical causes (one line each, with numbers) that make joint ``j`` hard at ``T``.

    ``inertia``: the effective link inertias ``a`` (n,) [kg m^2] the design used. Also
    the period [s] below which a spring mode named is below the Nyquist rate (or None).
    """
    a = float(inertia[j])
    I_m, K_s = float(robot.rotor_inertia[j]), float(robot.joint_stiffness[j])
    slopes = link_friction_slopes(robot) or (np.zeros(robot.n),)
    c_lo, c_hi = float(min(s[j] for s in slopes)), float(max(s[j] for s in slopes))
    nyquist = np.pi / T
    out, below = [], None
    if np.isfinite(K_s):
        spring = np.sqrt(K_s * (1.0 / a + 1.0 / I_m)) if np.isfinite(a) else np.sqrt(K_s / I_m)
        rotor = np.sqrt(K_s / I_m)
        underdamped = not np.isfinite(a) or c_lo < 2.0 * np.sqrt(a * K_s)
        if spring > nyquist and underdamped:
            what = (
                f"link a = {a:.3g} kg m^2 against rotor I_m = {I_m:.3g} kg m^2"
                if np.isfinite(a)
                else f"rotor I_m = {I_m:.3g} kg m^2, link held"
            )
            out.append(
                f"spring mode above the Nyquist rate: {what} on K_s = {K_s:.4g} N m/rad "
                f"rings at {spring:.4g} rad/s, above pi/T = {nyquist:.4g} rad/s at T = {T:g} s "
                f"(sampled that slowly it aliases; it is below Nyquist for T < "
                f"{np.pi / spring:.3g} s)"
            )
            below = float(np.pi / spring)
        elif rotor > nyquist:
            out.append(
                f"the rotor on its spring rings at sqrt(K_s / I_m) = {rotor:.4g} rad/s, above "
                f"pi/T = {nyquist:.4g} rad/s (below it for T < {np.pi / rotor:.3g} s)"
            )
            below = float(np.pi / rotor)
    if np.isfinite(a) and c_hi * T / a >= FRICTION_SLOPE:
        out.append(
            f"friction slope: the link damping c = {c_lo:.3g}..{c_hi:.3g} N m s/rad (URDF "
            f"damping + friction / width) on a = {a:.3g} kg m^2 gives c T / a = "
            f"{c_hi * T / a:.3g}: compensated a period late"
        )
    if np.isfinite(a) and np.isfinite(K_s) and I_m / a >= INERTIA_RATIO:
        out.append(
            f"rotor inertia ratio I_m / a = {I_m / a:.3g}: a light link on a heavy rotor "
            f"(Lemma 1's floor on K_lD is large against the motion loop's limit 2 a / T = "
            f"{2 * a / T:.3g} N m s/rad)"
        )
    return out, below


def no_gains(
    robot: Any, inertia: np.ndarray, j: int, T: float, m: float, loop: str, what: str
) -> NoGainsError:
    """The :class:`NoGainsError` for joint ``j``'s ``loop``: ``what`` failed, why, the options."""
    name = robot.joint_names[j]
    found, below = causes(robot, inertia, j, T)
    why = "; ".join(found) if found else (
        "no single physical cause stands out (the modes are below the Nyquist rate, the "
        "friction slope and the rotor ratio moderate): the margin may be too large"
    )  # fmt: skip
    options = (
        f"options: a shorter period (--period / period= [s]); a smaller margin (--margin / "
        f"margin=, >= 1, now {m:g}); other drives (--drives FILE.toml: a softer spring or a "
        f"heavier rotor lowers the spring mode); joint {name!r} rigid (--rigid {name}); "
        "gains of your own"
    )
    message = (
        f"no gains for joint {name!r} at T = {T:g} s with margin {m:g}: {what} (the {loop} loop). "
        f"Cause: {why}. {options}"
    )
    return NoGainsError(message, joint=name, loop=loop, causes=tuple(found), below=below)


__all__ = [
    "FRICTION_SLOPE",
    "INERTIA_RATIO",
    "causes",
    "no_gains",
]

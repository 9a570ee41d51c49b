"""A controller's deliberately wrong model, by parameter group: :class:`ModelError`.

The scenarios' wrong model (docs/scenario.md, parameter uncertainty) scales
link 1's inertial parameters by 1.3, link 2's by 0.7, J_m by 1.3, b_m by 0.7 and
K_s by 1.3. :class:`ModelError` writes such a model as a *size* ``e`` and a
*pattern* of signs: factor = 1 + s e per group, with the signs s of the pattern;
pattern 0 is the scenarios' (links alternately +, -, joint 1 +; drives +, -, +),
so ``ModelError(size=0.3)`` is exactly IRIS's wrong model and ``arm_wrong(n)``.
Patterns >= 1 draw each sign at random (seeded by the pattern number: the same
pattern always gives the same signs). On top, a scale per group multiplies the
factors: ``links`` (every link's 10 inertial parameters), ``inertia`` (J_m),
``damping`` (b_m), ``stiffness`` (K_s).
"""

from __future__ import annotations

import math
import random
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from flexjoint.scenarios.errors import ScenarioError

#: The groups a :class:`ModelError` scales besides the links (``robot.scaled`` keywords).
DRIVE_GROUPS: tuple[str, ...] = ("inertia", "damping", "stiffness")
#: The drive signs of pattern 0 (IRIS's wrong model: J_m x1.3, b_m x0.7, K_s x1.3).
PATTERN0_DRIVE_SIGNS: tuple[int, ...] = (1, -1, 1)


@dataclass(frozen=True)
class ModelError:
    """The controller's model error: a size and sign pattern, and a scale per group.

    Attributes
    ----------
    size
        ``e`` [-], in [0, 1): each group's factor is ``1 + s e`` with the sign ``s``
        of :attr:`pattern` (0: the model is right, up to the scales below).
    pattern
        Which signs: 0 the scenarios' (links +, -, +, ... from joint 1; J_m +,
        b_m -, K_s +); ``p >= 1`` signs drawn at random, seeded by ``p``.
    links, inertia, damping, stiffness
        Scale [-] (> 0) of every link's inertial parameters, of J_m, b_m and K_s.
    """

    size: float = 0.0
    pattern: int = 0
    links: float = 1.0
    inertia: float = 1.0
    damping: float = 1.0
    stiffness: float = 1.0

    def __post_init__(self) -> None:
        if isinstance(self.size, bool) or not isinstance(self.size, (int, float)):
            raise ScenarioError(f"ModelError.size must be a number, got {self.size!r}")
        if not (math.isfinite(self.size) and 0.0 <= self.size < 1.0):
            raise ScenarioError(
                f"ModelError.size must be in [0, 1) (factors 1 +- size stay > 0), got {self.size!r}"
            )
        if isinstance(self.pattern, bool) or not isinstance(self.pattern, (int, np.integer)):
            raise ScenarioError(f"ModelError.pattern must be an integer >= 0, got {self.pattern!r}")
        if self.pattern < 0:
            raise ScenarioError(f"ModelError.pattern must be >= 0, got {self.pattern!r}")
        for name in ("links", *DRIVE_GROUPS):
            value = getattr(self, name)
            ok = not isinstance(value, bool) and isinstance(value, (int, float))
            if not (ok and math.isfinite(value) and value > 0):
                raise ScenarioError(f"ModelError.{name} must be a number > 0, got {value!r}")

    def signs(self, n: int) -> tuple[np.ndarray, tuple[int, ...]]:
        """The signs of :attr:`pattern`: (n,) for the links, and (J_m, b_m, K_s)'s."""
        if self.pattern == 0:
            links = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
            return links, PATTERN0_DRIVE_SIGNS
        rng = random.Random(f"flexjoint-model-error-pattern/{int(self.pattern)}")
        draws = [1 if rng.random() < 0.5 else -1 for _ in range(n + len(DRIVE_GROUPS))]
        return np.array(draws[:n], dtype=float), tuple(draws[n:])

    def keywords(self, n: int) -> dict[str, Any]:
        """The ``FlexibleJointRobot.scaled`` keywords of this error for an n-joint robot."""
        links, drives = self.signs(n)
        out: dict[str, Any] = {"link_factors": self.links * (1.0 + self.size * links)}
        for name, s in zip(DRIVE_GROUPS, drives, strict=True):
            out[name] = float(getattr(self, name) * (1.0 + self.size * s))
        return out

    def as_dict(self) -> dict[str, Any]:
        """The fields (for a run log's metadata)."""
        return asdict(self)


__all__ = ["DRIVE_GROUPS", "PATTERN0_DRIVE_SIGNS", "ModelError"]

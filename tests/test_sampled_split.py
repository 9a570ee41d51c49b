"""The tick-map Jacobian by the chain rule (flexjoint.controllers.tuning.sampled_split).

Against the reference: the whole period's map differenced in every direction
(flexjoint.controllers.tuning.sampled.tick_jacobian), for two gain sets at one plant part,
on both backends.
"""

from __future__ import annotations

import numpy as np
import pytest
from design_cases import design_case

from flexjoint.controllers.tuning.design import _controller, _lowered, design_gains
from flexjoint.controllers.tuning.sampled import sampled_margin, tick_jacobian
from flexjoint.controllers.tuning.sampled_split import PlantPart, split_jacobian, split_margin
from flexjoint.plant.plant import Plant


@pytest.mark.parametrize("backend", [pytest.param("python", marks=pytest.mark.slow), "native"])
def test_the_split_jacobian_is_the_whole_one(backend) -> None:
    system, ref, q0 = design_case("kinova")
    g = design_gains(system, 1e-3, q=q0, verify=False)
    plant = Plant(system, backend=backend)
    parts = None
    for factor in (1.0, 2.0):  # the part is differenced with the first gains only
        c = _controller(system, ref, _lowered(g, factor, factor), 1e-3, "difference")
        if parts is None:
            parts = [PlantPart(c, plant, t) for t in (0.0, 2.0)]
        for part in parts:
            J = tick_jacobian(c, plant, part.t)
            Js = split_jacobian(c, part)
            assert np.max(np.abs(Js - J)) <= 1e-8 * np.max(np.abs(J))
        # the slowest modes are nearly defective (a double or triple eigenvalue split by the
        # gains): their eigenvalue moves as the square or cube root of a change in the matrix,
        # so two differencings that agree to 1e-9 give radii that agree to about 1e-3
        whole = sampled_margin(c, plant, times=[0.0, 2.0])
        split = split_margin(c, parts)
        assert np.allclose(split.radii, whole.radii, rtol=0, atol=2e-3)
        assert np.all(split.radii < 1.0) == np.all(whole.radii < 1.0)

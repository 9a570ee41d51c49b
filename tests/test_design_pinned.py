"""The faster gain design designs the gains the design of deec800 designed (issue 19).

tests/data/design_pinned.json holds the gains ``design_gains`` gave at commit deec800
(before the batched rate search and the split whole-loop check) for the cases of
tests/design_cases.py: with a reference (verified), at the start only (not verified), and
at another period and margin. The design of this tree must give them to rounding: the rate
search exactly, but the whole-loop check differences its map another way
(flexjoint.controllers.tuning.sampled_split), and where two of its tries lower the radius equally
it may take them in the other order (the same factors, multiplied in another order: a
relative difference of about 1e-15).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from design_cases import CASES, design_case

from flexjoint.controllers.tuning.design import design_gains

PINNED = json.loads((Path(__file__).parent / "data" / "design_pinned.json").read_text())


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_design_is_the_one_of_deec800(name) -> None:
    assert PINNED["commit"].startswith("deec800")
    system, ref, q0 = design_case(name)
    runs = {
        "q": lambda: design_gains(system, 1e-3, q=q0, verify=False),
        "reference": lambda: design_gains(system, 1e-3, reference=ref),
    }
    if name in ("panda", "xarm7"):
        runs["T05ms_margin2.5"] = lambda: design_gains(system, 5e-4, reference=ref, margin=2.5)
    for key, run in runs.items():
        got = run().as_dict()
        for gain, value in PINNED["cases"][name][key].items():
            assert np.allclose(got[gain], value, rtol=1e-12, atol=0), (name, key, gain)

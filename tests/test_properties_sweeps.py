"""Random sweep specs (TOML within and outside the schema) and random sensor settings.

Within the schema a spec parses, counts its runs without making them (``size``
equals the runs made), gives unique run ids and survives the database's round
trip (``as_dict`` -> ``parse_spec_dict``). Outside it -- any TOML document, any
bytes -- parsing gives a spec or a ``SweepSpecError``, never another exception.
Sensor settings: a ``Channel``, ``Difference`` or ``Sensors`` is made or refused
with a ``SensorError`` naming the bad value; never another exception.
"""

from __future__ import annotations

import math
import os
import tomllib

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flexjoint.sensors import Channel, Difference, Sensors
from flexjoint.sensors.errors import SensorError
from flexjoint.sweeps.errors import SweepSpecError
from flexjoint.sweeps.spec import parse_spec, parse_spec_dict, spec_from_text

CI = os.environ.get("CI", "").lower() == "true"
SETTINGS = settings(
    derandomize=CI, max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)

NAMES = ["model.size", "model.links", "option.order", "gains.K_lD", "sim.max_step", "option.base"]
scalars = st.one_of(
    st.booleans(),
    st.integers(-10, 10),
    st.floats(allow_nan=True, allow_infinity=True, width=32),
    st.text(max_size=5),
)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'


@st.composite
def valid_specs(draw) -> str:
    """TOML text of a spec within the schema (grids of distinct values, random axes)."""
    names = draw(st.lists(st.sampled_from(NAMES), min_size=0, max_size=3, unique=True))
    lines = ["[sweep]", 'scenario = "iris-known"', "duration = 2.0", "settle = 1.0"]
    random_axis = False
    body = []
    for name in names:
        kind = draw(st.sampled_from(["values", "linspace", "uniform", "normal"]))
        body.append(f'[axes."{name}"]')
        if kind == "values":
            values = draw(st.lists(st.integers(0, 50), min_size=1, max_size=4, unique=True))
            body.append(f"values = [{', '.join(str(v / 100) for v in values)}]")
        elif kind == "linspace":
            num = draw(st.integers(1, 5))
            body.append(f"linspace = [0.0, {draw(st.integers(1, 9)) / 10}, {num}]")
        elif kind == "uniform":
            body += [
                'distribution = "uniform"',
                "low = 0.1",
                f"high = {0.1 + draw(st.integers(1, 5))}",
            ]
            random_axis = True
        else:
            body += [
                'distribution = "normal"',
                "mean = 1.0",
                f"std = {draw(st.integers(1, 5)) / 10}",
            ]
            random_axis = True
    samples = draw(st.integers(1, 4)) if random_axis else 1
    lines += [f"samples = {samples}", f"seed = {draw(st.integers(0, 1000))}"]
    return "\n".join(lines + body) + "\n"


@SETTINGS
@given(valid_specs())
def test_valid_specs_count_and_round_trip(text):
    spec = spec_from_text(text)
    runs = spec.runs()
    assert spec.size() == len(runs) == spec.check_size()
    assert len({r.run_id for r in runs}) == len(runs)
    assert [r.run_id for r in spec.iter_runs()] == [r.run_id for r in runs]
    back = parse_spec_dict(tomllib.loads(text) and spec.as_dict())
    assert back.canonical() == spec.canonical()
    assert [r.run_id for r in back.runs()] == [r.run_id for r in runs]


@st.composite
def any_specs(draw) -> dict:
    """Parsed TOML of any shape near the schema: wrong keys, types, values, tables."""
    sweep = draw(
        st.dictionaries(
            st.sampled_from(["scenario", "duration", "settle", "samples", "seed", "extra"]),
            st.one_of(scalars, st.lists(scalars, max_size=3)),
            max_size=6,
        )
    )
    axis = st.dictionaries(
        st.sampled_from(["values", "linspace", "logspace", "distribution", "low", "high", "mean"]),
        st.one_of(scalars, st.lists(scalars, max_size=4)),
        max_size=4,
    )
    axes = draw(
        st.dictionaries(st.sampled_from(NAMES + ["bad", "model.nope", "x.y"]), axis, max_size=3)
    )
    fixed = draw(st.dictionaries(st.sampled_from(NAMES + ["z"]), scalars, max_size=3))
    data = draw(
        st.fixed_dictionaries(
            {},
            optional={
                "sweep": st.just(sweep),
                "axes": st.one_of(st.just(axes), scalars),
                "fixed": st.one_of(st.just(fixed), scalars),
                "other": scalars,
            },
        )
    )
    return data


@SETTINGS
@given(any_specs())
def test_any_spec_parses_or_is_refused_by_name(data):
    try:
        spec = parse_spec(data)
    except SweepSpecError as exc:
        assert str(exc)  # a message, never another exception type
        return
    n = spec.size()
    assert n >= 1
    if n <= 1000:
        assert len(spec.runs()) == n


@SETTINGS
@given(st.binary(max_size=200))
def test_any_bytes_as_a_spec_file(tmp_path_factory, data):
    from flexjoint.sweeps.spec import load_spec

    path = tmp_path_factory.mktemp("spec") / "s.toml"
    path.write_bytes(data)
    try:
        load_spec(path)
    except SweepSpecError as exc:
        assert str(path) in str(exc) or "TOML" in str(exc) or "[sweep]" in str(exc)


per_element = st.one_of(
    scalars,
    st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), max_size=3),
    st.none(),
)
channel_kwargs = st.fixed_dictionaries(
    {},
    optional={
        "noise": per_element,
        "bias": per_element,
        "counts": st.one_of(st.none(), st.integers(-5, 2**20), st.floats(width=32), st.booleans()),
        "gear_ratio": per_element,
        "step": per_element,
        "bandwidth": st.one_of(st.none(), scalars),
        "delay": st.one_of(
            st.integers(-3, 1000), st.floats(width=32), st.booleans(), st.text(max_size=2)
        ),
    },
)


def _shown(value) -> str:
    return repr(value)


@SETTINGS
@given(channel_kwargs)
def test_random_channels_are_made_or_refused_naming_the_value(kwargs):
    try:
        c = Channel(**kwargs)
    except SensorError as exc:
        msg = str(exc)
        assert any(_shown(v) in msg for v in kwargs.values()) or "counts" in msg, (kwargs, msg)
        return
    assert isinstance(c.delay, int) and c.delay >= 0
    for name in ("noise", "step", "gear_ratio"):
        v = np.atleast_1d(getattr(c, name))
        assert np.all(np.isfinite(v)) and np.all(v >= 0)
    assert c.to_dict()["kind"] == "measured"


@SETTINGS
@given(
    st.one_of(st.none(), scalars),
    st.dictionaries(st.sampled_from(["q", "dq", "lam", "qq", "seed", "dlam"]), scalars, max_size=3),
)
def test_random_differences_and_sensors(cutoff, kwargs):
    try:
        Difference(cutoff)
    except SensorError as exc:
        assert repr(cutoff) in str(exc)
    try:
        Sensors(**kwargs)
    except SensorError as exc:
        assert any(k in str(exc) for k in kwargs), (kwargs, str(exc))

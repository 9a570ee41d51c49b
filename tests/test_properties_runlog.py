"""Run-log corruption: a damaged file loads the same data or raises RunLogError, never else."""

import os

import numpy as np
import pytest
from hostile_fixtures import same_log, small_log
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import flexjoint as fj

#: Under CI the examples are fixed (reproducible runs); elsewhere they vary run to run.
CI = os.environ.get("CI", "").lower() == "true"


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    log = small_log(N=2)
    path = log.save(tmp_path_factory.mktemp("log") / "run.npz")
    return log, path.read_bytes()


def _load_or_error(tmp_path, data: bytes, log: fj.RunLog) -> str:
    path = tmp_path / "damaged.npz"
    path.write_bytes(data)
    try:
        back = fj.RunLog.load(path)
    except fj.loop.RunLogError as exc:
        assert str(path) in str(exc)
        return "error"
    assert same_log(back, log), "a damaged log loaded different data without an error"
    return "same"


@pytest.mark.slow  # a load of the log per byte of it
def test_every_byte_flipped(saved, tmp_path):
    log, data = saved
    outcomes = {"same": 0, "error": 0}
    for i in range(len(data)):
        damaged = bytearray(data)
        damaged[i] ^= 0xFF
        outcomes[_load_or_error(tmp_path, bytes(damaged), log)] += 1
    assert outcomes["error"] > len(data) // 2  # most bytes matter (the CRCs catch them)
    assert sum(outcomes.values()) == len(data)


def test_every_truncation(saved, tmp_path):
    log, data = saved
    for size in range(0, len(data), 7):
        assert _load_or_error(tmp_path, data[:size], log) == "error"


@settings(
    derandomize=CI,
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(st.data())
def test_random_overwrites(saved, tmp_path, data):
    log, raw = saved
    start = data.draw(st.integers(0, len(raw) - 1), label="start")
    chunk = data.draw(st.binary(min_size=1, max_size=32), label="bytes")
    damaged = raw[:start] + chunk + raw[start + len(chunk) :]
    _load_or_error(tmp_path, damaged, log)


json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(2**53), 2**53)
    | st.floats(allow_nan=False)
    | st.text(max_size=10),
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=5), inner, max_size=4)
    ),
    max_leaves=10,
)


@settings(
    derandomize=CI,
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(
    rows=st.integers(1, 6),
    n=st.integers(1, 4),
    k=st.integers(0, 3),
    meta=st.dictionaries(st.text(min_size=1, max_size=8), json_values, max_size=5),
)
def test_round_trip_of_random_logs(tmp_path, rows, n, k, meta):
    log = small_log(N=rows, n=n, k=k)
    reserved = {"format", "format_version", "flexjoint_version", "array_shapes"}
    log.metadata.update({key: v for key, v in meta.items() if key not in reserved})
    back = fj.RunLog.load(log.save(tmp_path / "run.npz"))
    assert same_log(back, log)
    for key, value in log.metadata.items():
        assert back.metadata[key] == value
    assert back.lam.shape == (rows, k) and back.q.shape == (rows, n)
    assert np.array_equal(back.t, log.t)

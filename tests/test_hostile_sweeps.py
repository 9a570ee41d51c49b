"""Hostile sweeps: scheduler addresses that are not Dask, huge or duplicate specs, bad values.

Every case asserts the error type and that the message names the bad value;
nothing is written (no database) when a sweep is refused.
"""

from __future__ import annotations

import socket
import time

import pytest
from fake_servers import KINDS, FakeServer
from hostile_fixtures import check

from flexjoint.cli import main
from flexjoint.sweeps import spec_from_text
from flexjoint.sweeps.axes import repeated, same_value
from flexjoint.sweeps.errors import SchedulerError, SweepError, SweepSpecError
from flexjoint.sweeps.probe import check_timeout, probe_scheduler, split_address
from flexjoint.sweeps.runner import connect, pending, run_sweep
from flexjoint.sweeps.spec import MAX_RUNS, Run, load_spec
from flexjoint.sweeps.validate import check_runs, check_spec_parameters

HEAD = '[sweep]\nscenario = "{scenario}"\nduration = 1.0\nsettle = 0.5\n'


def spec_text(body: str = "", scenario: str = "iris-known") -> str:
    """A spec of ``scenario`` with ``body`` (axes, fixed) after its [sweep] table."""
    return HEAD.format(scenario=scenario) + body


def cli(capsys, *argv: str) -> tuple[int, str, str]:
    """Run the command in this process: (exit status, stdout, stderr); never a traceback."""
    code = main(list(argv))
    out = capsys.readouterr()
    assert "Traceback" not in out.err + out.out and "internal error" not in out.err, out.err
    return code, out.out, out.err


# ------------------------------------------------------------ scheduler deadlines
@pytest.fixture(scope="module")
def servers(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tls")
    started = {kind: FakeServer(kind, folder) for kind in KINDS}
    yield started
    for server in started.values():
        server.close()


@pytest.mark.parametrize("kind", KINDS)
def test_not_a_scheduler_fails_within_the_timeout(servers, kind):
    address = servers[kind].address
    start = time.monotonic()
    err = check(lambda: connect(None, address, timeout=1.5), SchedulerError, address)
    elapsed = time.monotonic() - start
    assert "not a Dask scheduler" in str(err) and "nothing was written" in str(err)
    assert elapsed < 1.5 + 0.5, elapsed


@pytest.mark.parametrize("kind", ["http", "silent"])
def test_a_tls_address_has_a_deadline_too(servers, kind):
    address = servers[kind].address.replace("tcp://", "tls://")
    start = time.monotonic()
    check(lambda: connect(None, address, timeout=1.5), SchedulerError, address)
    assert time.monotonic() - start < 1.5 + 0.5


def test_probe_names_the_other_protocol(servers):
    err = check(lambda: probe_scheduler(servers["ssh"].address, 2.0), SchedulerError, "SSH-2.0")
    assert "not a Dask scheduler" in str(err)


@pytest.mark.parametrize("kind", ["http", "ssh"])
def test_cli_sweep_against_a_non_scheduler_writes_nothing(servers, tmp_path, capsys, kind):
    spec = tmp_path / "s.toml"
    spec.write_text(spec_text())
    db = tmp_path / "r.db"
    address = servers[kind].address
    code, _, err = cli(
        capsys, "sweep", str(spec), "--out", str(db), "--scheduler", address, "--timeout", "1.5"
    )
    assert code == 2 and "not a Dask scheduler" in err and address in err
    assert not db.exists() and not list(tmp_path.glob("r.db*"))


def test_a_closed_port_is_unreachable():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # closed again when the block ends
    address = f"tcp://127.0.0.1:{port}"
    err = check(lambda: connect(None, address, timeout=1.0), SchedulerError, address)
    assert "cannot reach" in str(err)


@pytest.mark.parametrize(
    "address", ["tcp://127.0.0.1", "tcp://:8786", "tcp://host:port", "tcp://h:0", "tcp://h:70000"]
)
def test_malformed_scheduler_address(address):
    check(lambda: split_address(address), SchedulerError, repr(address))


@pytest.mark.parametrize("timeout", [float("nan"), -1.0, 0.0, float("inf"), "3", True])
def test_bad_timeout(timeout):
    check(lambda: check_timeout(timeout), SchedulerError, repr(timeout))


@pytest.mark.parametrize("value", ["nan", "-1", "0", "inf"])
def test_cli_bad_timeout_is_refused_before_anything(tmp_path, capsys, value):
    spec = tmp_path / "s.toml"
    spec.write_text(spec_text())
    code, _, err = cli(
        capsys, "sweep", str(spec), "--out", str(tmp_path / "r.db"), "--timeout", value
    )
    assert code == 2 and "--timeout" in err and value in err.lower()
    assert not (tmp_path / "r.db").exists()


# ------------------------------------------------------------ counts before runs
BIG = """
[axes."model.size"]
linspace = [0, 0.5, 1000]
[axes."model.links"]
linspace = [0.5, 1.5, 1000]
[axes."gains.K_lD"]
linspace = [1, 10, 100]
"""


def test_dry_run_of_a_huge_spec_is_counted_not_made(tmp_path, capsys):
    spec = tmp_path / "big.toml"
    spec.write_text(spec_text(BIG))
    start = time.perf_counter()
    code, _, err = cli(capsys, "sweep", str(spec), "--dry-run")
    assert time.perf_counter() - start < 10.0
    assert code == 2 and "100000000 runs" in err and "1000 model.size" in err
    assert "--max-runs" in err


def test_the_run_limit_can_be_raised(tmp_path, capsys):
    body = '[axes."model.size"]\nlinspace = [0, 0.5, 400]\n[axes."model.links"]\n'
    body += "linspace = [0.5, 1.5, 251]\n"  # 100400 runs: just above the default limit
    spec = tmp_path / "s.toml"
    spec.write_text(spec_text(body))
    code, _, err = cli(capsys, "sweep", str(spec), "--dry-run")
    assert code == 2 and "100400 runs" in err and str(MAX_RUNS) in err
    small = tmp_path / "small.toml"
    small.write_text(spec_text('[axes."model.size"]\nlinspace = [0, 0.5, 12]\n'))
    code, _, err = cli(capsys, "sweep", str(small), "--dry-run", "--max-runs", "11")
    assert code == 2 and "12 runs" in err and "limit 11" in err
    code, out, _ = cli(capsys, "sweep", str(small), "--dry-run", "--max-runs", "12")
    assert code == 0 and out.startswith("12 runs (12 to do")


def test_run_sweep_refuses_above_max_runs_and_writes_nothing(tmp_path):
    spec = spec_from_text(spec_text('[axes."model.size"]\nvalues = [0.1, 0.2, 0.3]\n'))
    db = tmp_path / "r.db"
    check(lambda: run_sweep(spec, db, max_runs=2), SweepSpecError, "3 runs", "limit 2")
    assert not db.exists()


@pytest.mark.parametrize("limit", [0, -5, 2.5, True])
def test_bad_max_runs(limit):
    spec = spec_from_text(spec_text())
    check(lambda: spec.check_size(limit), SweepSpecError, repr(limit))


# ------------------------------------------------------------ duplicates, by value
@pytest.mark.parametrize(
    ("values", "shown"),
    [
        ("[0.1, 0.1]", "0.1 and 0.1"),
        ("[0, 0.0]", "0 and 0.0"),
        ("[1, 2, 1.0]", "1 and 1.0"),
        ('["a", "b", "a"]', "'a' and 'a'"),
        ("[true, true]", "True and True"),
    ],
    ids=["float", "int-float", "late", "string", "bool"],
)
def test_duplicate_grid_values_by_value(values, shown):
    text = spec_text(f'[axes."option.order"]\nvalues = {values}\n')
    check(lambda: spec_from_text(text), SweepSpecError, "'option.order'", shown)


def test_true_and_one_are_different_values():
    spec = spec_from_text(spec_text('[axes."option.base"]\nvalues = [true, 1]\n'))
    assert spec.size() == 2


def test_linspace_repeating_a_value():
    text = spec_text('[axes."model.size"]\nlinspace = [0.2, 0.2, 3]\n')
    check(lambda: spec_from_text(text), SweepSpecError, "'model.size'", "0.2 and 0.2")


def test_duplicates_are_found_by_dry_run(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text(spec_text('[axes."model.size"]\nvalues = [0, 0.0]\n'))
    code, out, err = cli(capsys, "sweep", str(spec), "--dry-run")
    assert code == 2 and "same value" in err and "0 and 0.0" in err and not out


def test_a_scenario_listed_twice():
    text = spec_text().replace('"iris-known"', '["iris-known", "iris-nonadaptive", "iris-known"]')
    err = check(lambda: spec_from_text(text), SweepSpecError, "'iris-known'", "sweep.scenario")
    assert "grid" not in str(err)


def test_repeated_finds_the_first_pair():
    assert repeated(["a", "b", "c"]) is None
    assert repeated(["a", "b", "a", "b"]) == (0, 2)
    assert repeated([same_value(v) for v in (1, True, 2, 1.0)]) == (0, 3)  # True is not 1


def test_identical_runs_are_refused_naming_both_not_a_grid():
    # the spec refuses repeats first (above); this is the defence behind it, for runs made
    # any other way: the message names the runs, the scenario and the parameters
    spec = spec_from_text(spec_text('[axes."model.size"]\nvalues = [0.1, 0.2]\n'))
    runs = spec.runs()
    check_runs(runs)  # distinct runs pass
    twin = Run(runs[0].run_id, 2, runs[0].scenario, dict(runs[0].params))
    err = check(
        lambda: check_runs([*runs, twin]),
        SweepSpecError,
        "runs 0 and 2 are the same run",
        "'iris-known'",
        "{'model.size': 0.1}",
        "differ in its scenario or a parameter",
    )
    assert "grid" not in str(err)


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_non_finite_grid_and_fixed_values(value):
    text = spec_text(f'[axes."model.size"]\nvalues = [0.1, {value}]\n')
    check(lambda: spec_from_text(text), SweepSpecError, "'model.size'", value.lstrip("-"))
    text = spec_text(f'[fixed]\n"model.size" = {value}\n')
    check(lambda: spec_from_text(text), SweepSpecError, "'model.size'", value.lstrip("-"))


# ------------------------------------------------------------ against the scenario
@pytest.mark.parametrize(
    ("scenario", "body", "parts"),
    [
        ("iris-known", '"option.adaptation_gain" = 0.1', ["'adaptation_gain'", "option.order"]),
        ("iris-known", '"option.base" = true', ["'base'", "'iris-known'"]),
        ("iris-rigid-link", '"option.derivatives" = "model"', ["'derivatives'", "option.order"]),
        ("iris-rigid-rotor", '"gains.K_tD" = 5.0', ["'K_tD'", "'Lambda_l'"]),
        ("ur5-rigid-wrist", '"model.size" = 0.1', ["model.*", "'ur5-rigid-wrist'"]),
        ("ur5-rigid-wrist", '"gains.K_lD" = 5.0', ["gains.*", "option.derivatives"]),
        ("panda-table", '"option.order" = 9', ["'order'", "option.backend"]),
        ("iris-known", '"option.seed" = 3', ["'seed'", "'iris-known'"]),
        ("iris-known", '"option.colour" = "red"', ["'colour'", "option.derivatives"]),
    ],
    ids=[
        "iris-known-gain",
        "iris-known-base",
        "rigid-derivatives",
        "rigid-torque-gain",
        "ur5-model",
        "ur5-gains",
        "panda-order",
        "seed-without-sensors",
        "unknown-option",
    ],
)
def test_an_option_the_scenario_ignores_is_an_error(scenario, body, parts):
    spec = spec_from_text(spec_text(f"[fixed]\n{body}\n", scenario=scenario))
    check(lambda: check_spec_parameters(spec), SweepSpecError, *parts)


def test_a_sensor_scenario_takes_a_seed():
    spec = spec_from_text(spec_text('[fixed]\n"option.seed" = 3\n', "iris-known-sensors"))
    check_spec_parameters(spec)  # accepted: no error


def test_an_unknown_scenario():
    spec = spec_from_text(spec_text(scenario="iris-unknown"))
    check(lambda: check_spec_parameters(spec), SweepSpecError, "'iris-unknown'")


@pytest.mark.parametrize(
    ("body", "parts"),
    [
        ('"sim.max_step" = -1', ["sim.max_step", "-1", "max_step"]),
        ('"sim.max_step" = 0', ["sim.max_step", "0"]),
        ('"sim.integrator" = "euler"', ["'euler'", "rk4"]),
        ('"sim.rtol" = 0', ["sim.rtol", "rtol must be finite and > 0"]),
        ('"sim.atol" = -1e-9', ["sim.atol", "-1e-09"]),
        ('"sim.start_tolerance" = -0.5', ["-0.5", "start_tolerance"]),
        ('"sim.loop" = "gpu"', ["'gpu'", "native"]),
        ('"sim.project_start" = "yes"', ["'yes'", "project_start"]),
        ('"sim.bounds" = 3', ["sim.bounds", "object"]),
        ('"sim.sensors" = "ideal"', ["sim.sensors", "object"]),
        ('"model.size" = 1.5', ["1.5", "[0, 1)"]),
        ('"model.links" = -1', ["model.links", "-1"]),
        ('"gains.K_lD" = "big"', ["'big'", "gains.K_lD"]),
        ('"gains.k_I" = -3', ["-3", "gains.k_I"]),
    ],
    ids=[
        "max-step-negative",
        "max-step-zero",
        "integrator",
        "rtol-zero",
        "atol-negative",
        "start-tolerance",
        "loop",
        "project-start",
        "bounds",
        "sensors",
        "model-size",
        "model-links",
        "gain-text",
        "gain-negative",
    ],
)
def test_a_value_every_run_would_refuse_is_caught_before_the_runs(tmp_path, body, parts):
    spec = spec_from_text(spec_text(f"[fixed]\n{body}\n"))
    db = tmp_path / "r.db"
    check(lambda: pending(spec, db), SweepSpecError, *parts)
    check(lambda: run_sweep(spec, db, workers=1), SweepSpecError, *parts)
    assert not db.exists()


def test_a_bad_value_in_a_grid_names_its_place():
    body = '[axes."sim.integrator"]\nvalues = ["rk4", "euler"]\n'
    spec = spec_from_text(spec_text(body))
    check(lambda: check_spec_parameters(spec), SweepSpecError, "value 1", "'euler'")


def test_a_bound_of_a_random_axis_is_checked():
    body = '[axes."model.size"]\ndistribution = "uniform"\nlow = 0.5\nhigh = 1.5\n'
    spec = spec_from_text(spec_text(body))
    check(lambda: check_spec_parameters(spec), SweepSpecError, "1.5", "random axis")


def test_cli_sweep_with_bad_sim_keyword_exits_2_and_writes_nothing(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text(spec_text('[fixed]\n"sim.max_step" = -1\n'))
    db = tmp_path / "r.db"
    code, _, err = cli(capsys, "sweep", str(spec), "--out", str(db), "--workers", "1")
    assert code == 2 and "sim.max_step" in err and "-1" in err
    assert not db.exists()


# ------------------------------------------------------------ file inputs
def test_a_latin1_spec(tmp_path):
    path = tmp_path / "latin.toml"
    path.write_bytes(spec_text("# caf\xe9\n").encode("latin-1"))
    check(lambda: load_spec(path), SweepSpecError, str(path), "UTF-8", r"b'\xe9'", "line 5")


def test_the_database_given_as_the_spec(tmp_path):
    import sqlite3

    path = tmp_path / "results.db"
    con = sqlite3.connect(path)
    con.execute("CREATE TABLE t (x)")
    con.commit()
    con.close()
    check(lambda: load_spec(path), SweepSpecError, str(path), "SQLite database", "--out")


@pytest.mark.parametrize(
    ("content", "part"),
    [
        (b"\x00\x01\x02binary", "not valid TOML"),
        (b"", "no [sweep] table"),
        (b"[sweep\n", "not valid TOML"),
        (b'[sweep]\nscenario = "iris-known"\n', "'duration'"),
    ],
    ids=["binary", "empty", "broken", "incomplete"],
)
def test_a_spec_that_is_not_a_spec(tmp_path, content, part):
    path = tmp_path / "s.toml"
    path.write_bytes(content)
    check(lambda: load_spec(path), SweepSpecError, part)


def test_a_folder_as_the_spec(tmp_path):
    check(lambda: load_spec(tmp_path), SweepSpecError, str(tmp_path), "directory")


# ------------------------------------------------------------ counts of the CLI
@pytest.mark.parametrize(
    ("argv", "part"),
    [
        (["sweep", "{spec}", "--dry-run", "--show", "-1"], "--show"),
        (["sweep-report", "{db}", "--out", "{out}", "--worst", "-3"], "--worst"),
        (["sweep", "{spec}", "--dry-run", "--max-runs", "0"], "--max-runs"),
        (["sweep", "{spec}", "--out", "{db2}", "--workers", "0"], "--workers"),
    ],
    ids=["show", "worst", "max-runs", "workers"],
)
def test_negative_counts_are_refused(tmp_path, capsys, argv, part):
    from flexjoint.sweeps.store import SweepStore

    spec_path = tmp_path / "s.toml"
    spec_path.write_text(spec_text())
    spec = spec_from_text(spec_text())
    db = tmp_path / "r.db"
    with SweepStore(db, spec.canonical(), spec.parameters) as store:
        run = spec.runs()[0]
        store.add(run.run_id, 0, run.scenario, run.params, {"status": "stable"})
    names = {"{spec}": str(spec_path), "{db}": str(db), "{out}": str(tmp_path / "rep")}
    names["{db2}"] = str(tmp_path / "new.db")
    code, out, err = cli(capsys, *[names.get(a, a) for a in argv])
    assert code == 2 and part in err and not (tmp_path / "rep" / "report.md").exists()
    assert "worst runs" not in out


def test_report_count_from_python(tmp_path):
    from flexjoint.sweeps.report import write_report

    check(lambda: write_report(tmp_path / "r.db", tmp_path, None, -3), SweepError, "-3")

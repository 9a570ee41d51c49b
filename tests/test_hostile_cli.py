"""Every documented command with its documented options at their edge values: no "internal error".

The CLI's catch-all ("internal error: ... a bug") is for bugs only. Each case runs
one command in this process with one option (or positional argument) set to an
edge value -- NaN, infinities, negative, zero, huge, tiny, text where a number
goes, empty, unknown names, files of the wrong kind or encoding, missing files,
folders -- on a base command line that is cheap (a 0.01 s run, a dry run). The
command must end with exit status 0 (it was valid), 1 (a run failed) or 2 (bad
input, one line naming it), without a traceback and without reaching the
catch-all. The table below covers every command and option of ``flexjoint
--help``; tests/test_hostile_cli.py::test_every_option_has_edge_cases checks that.
"""

from __future__ import annotations

import argparse
import sqlite3

import pytest
from hostile_fixtures import two_link_urdf

from flexjoint.cli import build_parser, main

#: Edge values of a float option, and of an int option.
FLOATS = ["nan", "inf", "-inf", "-1", "0", "1e308", "1e-300", "abc", ""]
INTS = ["-1", "0", "99999999999999999999", "2.5", "abc"]

#: Files of every wrong kind, by name (made by the ``files`` fixture).
BAD_FILES = ["{missing}", "{folder}", "{text}", "{latin1}", "{binary}", "{empty}", "{sqlite}"]

#: The run options of the ROS commands (the options of simulate) at edge values.
ROS_RUN_OPTIONS: dict[str, list] = {
    "--scenario": ["", "iris-nowhere", "iris-known-sensors"],
    "--robot": ["{urdf}"],  # with --scenario: a usage error
    "--duration": ["nan", "inf", "-1", "0", "1e308", "1e-300"],
    "--integrator": ["euler"],
    "--max-step": ["nan", "-1", "0", "abc"],
    "--rtol": ["nan", "-1", "0", "abc"],
    "--atol": ["inf", "0"],
    "--backend": ["gpu"],
    "--derivatives": ["exact"],
    "--estimator": ["ekf", "kalman"],
    "--order": ["7", "abc"],
    "--base-parameters": [None],
    "--tool": ["no_such_frame"],
    "--surface": ["ceiling"],
    "--force": ["nan"],
    "--rigid": ["j9"],
    "--q0": ["a,b"],
    "--period": ["nan", "-1"],
    "--margin": ["nan"],
    "--drives": ["{missing}.toml"],
    "--repair-inertia": [None],
    "--package-dirs": ["{missing}"],
    "--description": ["{missing}"],
    "--save-description": ["{folder}", "{text}/d.json"],
    "--domain-id": INTS + ["233"],
    "--ros-args": ["-p", "--nonsense x", "-r"],
}

#: (command base argv, {option: edge values}); "{...}" are files of the fixture.
TABLE: list[tuple[str, list[str], dict[str, list[str]]]] = [
    ("scenarios", ["scenarios"], {}),
    (
        "simulate",
        ["simulate", "--scenario", "iris-known", "--duration", "0.01", "--backend", "python"],
        {
            "--duration": FLOATS,
            "--settle": FLOATS,
            "--max-step": FLOATS,
            "--rtol": FLOATS,
            "--atol": FLOATS,
            "--order": INTS + ["7"],
            "--integrator": ["euler", ""],
            "--backend": ["gpu"],
            "--derivatives": ["exact"],
            "--estimator": ["ekf", "", "kalman"],  # kalman: iris-known has no sensors
            "--scenario": ["", "iris-nowhere", "panda"],
            "--out": ["{folder}", "{text}/run.npz"],
            "--plot": ["{text}"],
            "--speed": ["0", "-1", "nan", "fast"],
        },
    ),
    (
        "simulate-robot",
        ["simulate", "--robot", "{urdf}", "--duration", "0.02"],
        {
            "--robot": ["", "{missing}.urdf", "{text}", "no_such_robot", "{latin1}"],
            "--duration": ["nan", "inf", "-1", "0", "1e308", "1e-300"],
            "--force": ["nan", "inf", "-10", "1e308"],
            "--surface": ["", "ceiling"],
            "--rigid": [",", "j1,,j2", "j9", "j1,j1", "j1,j2"],
            "--q0": ["", "nan,nan", "1", "a,b", "1e308,0", "0,0,0"],
            "--tool": ["", "no_such_frame", "base"],
            "--order": ["5"],
            "--base-parameters": [None],
            "--drives": ["{missing}.toml", "{text}", "{latin1}", "{folder}", "{binary}"],
            "--repair-inertia": [None],
            "--package-dirs": ["{missing}", "{text}"],
            "--force-scale": ["nan", "-1", "0", "inf", "abc"],
            "--period": ["nan", "inf", "-1", "0", "1e308", "1e-300", "abc"],
            "--margin": ["nan", "inf", "-1", "0", "1e308", "abc"],
        },
    ),
    (
        "reproduce",
        ["reproduce", "--only", "iris-known", "--duration", "0.01", "--no-html", "--out", "{rep}"],
        {
            "--duration": ["nan", "-1", "0", "1e308"],
            "--settle": ["nan", "-1", "1e308"],
            "--only": ["iris-nowhere", ""],
            "--out": ["{text}"],
        },
    ),
    (
        "replay",
        ["replay", "{log}", "--html", "{html}", "--no-browser"],
        {
            "run": BAD_FILES + ["{spec}"],
            "--fps": ["nan", "inf", "-1", "0", "1e308", "abc"],
            "--port": ["-1", "70000", "abc"],
            "--speed": ["0", "-1", "nan", "inf", "fast"],
            "--detail": ["ultra"],
            "--html": ["{folder}", "{text}/r.html"],
            "--force-scale": ["nan", "-1", "0", "inf"],
            "--repair-inertia": [None],
            "--package-dirs": ["{missing}", "{text}"],
        },
    ),
    (
        "plot",
        ["plot", "{log}", "--out", "{figs}"],
        {
            "runs": BAD_FILES,
            "--labels": ["a b c"],
            "--out": ["{text}"],
        },
    ),
    (
        "bench",
        ["bench", "--no-sim", "--no-scaling", "--robots", "no_such_robot"],
        {
            "--robots": ["", "{missing}.urdf", "{text}"],
            "--json": ["{folder}"],
            "--plot": ["{folder}"],
            "--quick": [None],
            "--repair-inertia": [None],
        },
    ),
    (
        "arms",
        ["arms", "--robots", "no_such_robot", "--out", "{arms}"],
        {
            "--duration": ["nan", "-1", "0", "inf"],
            "--robots": ["", "{text}"],
            "--backend": ["gpu"],
            "--out": ["{folder}"],
            "--repair-inertia": [None],
        },
    ),
    (  # ROS 2 nodes (docs/ros.md): without a peer they stop after 0.3 s (exit 1)
        "ros-sim",
        ["ros-sim", "--scenario", "iris-known", "--duration", "0.01", "--backend", "python"]
        + ["--start-timeout", "0.3", "--domain-id", "231"],
        {
            **ROS_RUN_OPTIONS,
            "--mode": ["fast", ""],
            "--real-time-factor": ["nan", "inf", "-1", "0", "1e308", "1e-300", "abc"],
            "--hold-timeout": FLOATS,
            "--start-timeout": ["nan", "inf", "-1", "0", "abc", ""],
            "--out": ["{folder}", "{text}/run.npz"],
        },
    ),
    (
        "ros-control",
        ["ros-control", "--scenario", "iris-known", "--idle-timeout", "0.3", "--domain-id", "232"],
        {
            **ROS_RUN_OPTIONS,
            "--idle-timeout": ["nan", "inf", "-1", "0", "abc", ""],
            "--report-every": FLOATS,
        },
    ),
    (
        "ros-control-description",
        ["ros-control", "--description", "{text}", "--idle-timeout", "0.3", "--domain-id", "232"],
        {"--description": BAD_FILES + ["{log}"], "--scenario": ["iris-known"]},
    ),
    (
        "sweep",
        ["sweep", "{spec}", "--dry-run"],
        {
            "spec": BAD_FILES + ["{sqlite}"],
            "--timeout": FLOATS,
            "--max-runs": INTS,
            "--show": INTS,
            "--workers": INTS,
            "--scheduler": ["nonsense", "tcp://", "tcp://127.0.0.1:0"],
            "--out": ["{folder}", "{text}", "{sqlite}", "{binary}"],
            "--example": [None],
            "--fresh": [None],
            "--no-progress": [None],
        },
    ),
    (
        "sweep-run",
        ["sweep", "{spec}", "--out", "{newdb}", "--no-progress"],
        {"--workers": ["-1", "0"], "--scheduler": ["tcp://127.0.0.1:1", "ucx://"]},
    ),
    (
        "sweep-report",
        ["sweep-report", "{db}", "--out", "{rep}"],
        {
            "db": BAD_FILES,
            "--worst": [v for v in INTS if v != "0"],
            "--heatmap": ["a", "a,b,c", ",", "model.size,nope"],
            "--out": ["{text}"],
        },
    ),
    (
        "sweep-export",
        ["sweep-export", "{db}", "--csv", "{csv}"],
        {
            "db": BAD_FILES,
            "--csv": ["{folder}", "{text}/x.csv"],
            "--parquet": ["{folder}"],
        },
    ),
    (
        "sweep-rerun",
        ["sweep-rerun", "{db}", "nosuchrun"],
        {"db": BAD_FILES, "run_id": ["", "'; DROP TABLE runs; --"], "--out": ["{folder}"]},
    ),
]


def _cases():
    for name, base, options in TABLE:
        if name != "sweep-run":  # a whole sweep on local workers: tests/test_sweeps_runner.py
            yield pytest.param(base, None, None, id=f"{name}-base")
        for option, values in options.items():
            for value in values:
                yield pytest.param(base, option, value, id=f"{name}{option}={value}")


def _argv(base: list[str], option: str | None, value: str | None) -> list[str]:
    argv = list(base)
    if option is None:
        return argv
    if not option.startswith("-"):  # a positional: the first one of the base is replaced
        positions = {"run": 1, "runs": 1, "spec": 1, "db": 1, "run_id": 2}
        argv[positions[option]] = str(value)
        return argv
    if option in argv and value is not None:
        i = argv.index(option)
        argv[i : i + 2] = [f"{option}={value}"]
        return argv
    if value is None:
        return [*argv, option]
    if value.startswith("-"):  # "-inf": a value, not an option (as a user would write it)
        return [*argv, f"{option}={value}"]
    return [*argv, option, *str(value).split(" ")]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Every file the table names, made once: a real run log, a sweep database, bad files."""
    from test_hostile_store import fake_db

    from flexjoint.sweeps.spec import EXAMPLE_TOML

    tmp = tmp_path_factory.mktemp("cli")
    (tmp / "folder").mkdir()
    (tmp / "text").write_text("just some text\n")
    (tmp / "latin1").write_bytes("caf\xe9 = 1\n".encode("latin-1"))
    (tmp / "binary").write_bytes(bytes(range(256)) * 4)
    (tmp / "empty").write_bytes(b"")
    con = sqlite3.connect(tmp / "other.db")
    con.execute("CREATE TABLE customers (name)")
    con.commit()
    con.close()
    (tmp / "arm.urdf").write_text(two_link_urdf())
    spec = tmp / "spec.toml"
    text = EXAMPLE_TOML.replace('"iris-adaptive-robust"', '"iris-known"')
    for old, new in (
        ('"option.adaptation_gain"', '"model.links"'),
        ('"log-uniform"', '"uniform"'),
        ("low = 0.03", "low = 0.8"),
        ("high = 0.3", "high = 1.2"),
    ):
        text = text.replace(old, new)
    spec.write_text(text)
    log = tmp / "run.npz"
    assert (
        main(["simulate", "--scenario", "iris-known", "--duration", "0.05", "--out", str(log)]) == 0
    )
    db = fake_db(tmp / "results.db")
    made = {"spec": spec.name, "log": log.name, "db": db.name, "sqlite": "other.db"}
    made |= {"urdf": "arm.urdf", "newdb": "new.db", "html": "r.html", "csv": "r.csv"}
    made |= {"arms": "arms.md", "figs": "figs", "rep": "rep"}
    bad = ("missing", "folder", "text", "latin1", "binary", "empty")
    made |= {name: name for name in bad}
    return {f"{{{key}}}": str(tmp / name) for key, name in made.items()}


def _fill(argv: list[str], names: dict[str, str]) -> list[str]:
    out = []
    for a in argv:
        for key, value in names.items():
            a = a.replace(key, value)
        out.append(a)
    return out


@pytest.mark.parametrize(("base", "option", "value"), list(_cases()))
def test_no_edge_value_reaches_the_catch_all(files, capsys, monkeypatch, base, option, value):
    monkeypatch.delenv("FLEXJOINT_TRACEBACK", raising=False)
    argv = _fill(_argv(base, option, value), files)
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's usage errors
        code = exc.code
    out = capsys.readouterr()
    assert "internal error" not in out.err, (argv, out.err)
    assert "Traceback" not in out.err + out.out, (argv, out.err)
    assert code in (0, 1, 2), (argv, code, out.err)
    if code == 2:
        errors = [line for line in out.err.splitlines() if "error" in line]
        assert errors, (argv, out.err)
        assert _named(option, value, files, out.err), (argv, out.err)


def _spellings(text: str) -> set[str]:
    out = {text}
    try:
        number = float(text)
    except (ValueError, OverflowError):
        return out
    out |= {f"{number:g}", repr(number)}
    if number.is_integer() and abs(number) < 1e18:
        out.add(str(int(number)))
    return out


def _named(option: str | None, value: str | None, files: dict[str, str], err: str) -> bool:
    """Whether the error names the edge value (a file by its path, a number in any spelling,
    each item of a comma list) or, for a flag that does not fit, the option itself."""
    named = option is not None and option.lstrip("-") in err
    if value is None:  # a flag (or the base command): no value to name
        return True
    if not value or value.startswith("'"):
        return True  # an empty value, or a quoted text: nothing to look for
    text = _fill([value], files)[0]
    low = err.lower()
    if named or any(s.lower() in low for s in _spellings(text)):
        return True
    pieces = [p for p in text.replace(" ", ",").split(",") if p]
    return bool(pieces) and all(any(s.lower() in low for s in _spellings(p)) for p in pieces)


def test_every_option_has_edge_cases():
    """The table names every command and every option of ``flexjoint --help``."""
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    tested: dict[str, set[str]] = {}
    for _name, base, options in TABLE:
        command = base[0]
        tested.setdefault(command, set()).update(options)
        tested[command].update(a for a in base if a.startswith("--"))
    missing = []
    for command, p in sub.choices.items():
        for action in p._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            key = action.option_strings[0] if action.option_strings else action.dest
            if key not in tested.get(command, set()) and key not in ("--viz", "--no-browser"):
                missing.append(f"{command} {key}")
    assert not missing, missing

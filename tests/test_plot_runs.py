"""Runs side by side (issue 12 item 4): ``flexjoint plot`` and `plots.plot_runs`.

Two real short runs (IRIS on its circle, Panda on its table) written by
``flexjoint simulate``; the figures' drawn data are read back and compared with
values computed here (the tool path by Pinocchio's forward kinematics of the
logged q on a freshly loaded robot).
"""

from __future__ import annotations

import functools
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import flexjoint as fj
from flexjoint.analysis import plots
from flexjoint.analysis.plots import RUN_FIGURES, plot_runs
from flexjoint.cli import main

PNG = b"\x89PNG\r\n\x1a\n"


@functools.cache
def _runs(folder: str) -> tuple[Path, Path]:
    out = Path(folder)
    a, b = out / "iris.npz", out / "panda.npz"
    assert main(["simulate", "--scenario", "iris-known", "--duration", "0.2", "--out", str(a)]) == 0
    assert (
        main(["simulate", "--scenario", "panda-table", "--duration", "0.1", "--out", str(b)]) == 0
    )
    return a, b


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    return _runs(str(tmp_path_factory.mktemp("runs")))


def _tcp(robot: fj.FlexibleJointRobot, frame: str, Q: np.ndarray) -> np.ndarray:
    data = robot.model.createData()
    fid = robot.model.getFrameId(frame)
    out = []
    for q in Q:
        pin.framesForwardKinematics(robot.model, data, q)
        out.append(data.oMf[fid].translation.copy())
    return np.array(out)


@pytest.mark.slow  # two runs of seconds and their figures
def test_the_plot_command_on_two_real_runs_writes_the_figures(
    runs: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    capsys.readouterr()
    out = tmp_path / "figs"
    assert main(["plot", str(runs[0]), str(runs[1]), "--out", str(out)]) == 0
    printed = capsys.readouterr().out.split()
    for name in RUN_FIGURES.values():
        path = out / name
        assert path.read_bytes()[:8] == PNG and path.stat().st_size > 10_000, name
        assert str(path) in printed
    assert sorted(p.name for p in out.iterdir()) == sorted(RUN_FIGURES.values())  # no temp files


def test_the_figures_draw_each_run_labelled_with_its_data(
    runs: tuple[Path, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    drawn: dict[str, Any] = {}
    save = plots._save

    def keep(plt: Any, fig: Any, path: Any) -> Path:
        lines = {}
        for ax in fig.axes:
            for line in ax.get_lines():
                if not line.get_label().startswith("_"):
                    lines[(ax.get_ylabel(), line.get_label())] = line
        drawn[Path(path).name] = {
            k: (np.asarray(v.get_data_3d() if hasattr(v, "get_data_3d") else v.get_data()))
            for k, v in lines.items()
        }
        return save(plt, fig, path)

    monkeypatch.setattr(plots, "_save", keep)
    iris, panda = (fj.RunLog.load(p) for p in runs)
    written = plot_runs(list(runs), out_dir=tmp_path)
    assert [p.name for p in written] == list(RUN_FIGURES.values())
    # labels: the scenario names
    track = drawn[RUN_FIGURES["tracking"]]
    labels = sorted(label for _, label in track)
    assert labels == ["iris-known", "panda-table"]
    # tracking error of IRIS: its independent joint 1 (docs/iris.md)
    (_, y) = next(v for (_, label), v in track.items() if label == "iris-known")
    np.testing.assert_allclose(y, np.maximum(np.abs(iris.q[:, 0] - iris.q_des[:, 0]), 1e-16))
    force = drawn[RUN_FIGURES["force"]]
    (_, y) = next(v for (_, label), v in force.items() if label == "panda-table")
    np.testing.assert_allclose(y, np.maximum(np.abs(panda.lam[:, 0] - panda.lam_des[:, 0]), 1e-16))
    # torques: one line per joint, u of Panda's first joint
    torques = drawn[RUN_FIGURES["torques"]]
    assert len(torques) == 2 + 7
    (_, y) = torques[("u [N m]", "panda_joint1")]
    np.testing.assert_array_equal(y, panda.u[:, 0])
    # the tool path: Panda's tcp by forward kinematics of the logged q on a fresh Panda
    path = drawn[RUN_FIGURES["tool_path"]]
    xyz = next(
        v for (ylabel, label), v in path.items() if label == "panda-table" and ylabel == "y [m]"
    )
    expected = _tcp(fj.load_example_robot("panda"), "panda_hand_tcp", panda.q)
    np.testing.assert_allclose(xyz.T, expected, atol=1e-12)
    assert np.ptp(expected[:, :2], axis=0).max() > 1e-5  # the tool moved on the table
    (_, d) = next(
        v for (ylabel, label), v in path.items() if label == "iris-known" and "|" in ylabel
    )
    tool = _tcp(fj.load_iris(), "tool", iris.q) - _tcp(fj.load_iris(), "tool", iris.q_des)
    np.testing.assert_allclose(d, np.maximum(np.linalg.norm(tool, axis=1), 1e-16), atol=1e-12)


def test_labels_given_and_repeated_runs_numbered(runs: tuple[Path, Path], tmp_path: Path) -> None:
    log = fj.RunLog.load(runs[0])
    written = plot_runs([log, runs[0]], out_dir=tmp_path / "same")  # one scenario twice
    assert len(written) == 4
    with pytest.raises(fj.loop.RunLogError, match="3 labels for 2 runs"):
        plot_runs(list(runs), labels=["a", "b", "c"], out_dir=tmp_path)
    with pytest.raises(fj.loop.RunLogError, match="at least one run log"):
        plot_runs([], out_dir=tmp_path)
    with pytest.raises(fj.loop.RunLogError, match="run 2 must be a RunLog or the path .* got int"):
        plot_runs([log, 3], out_dir=tmp_path)  # type: ignore[list-item]


@pytest.mark.parametrize("bad", ["missing", "folder", "not-a-log", "out-is-a-file", "labels"])
def test_bad_paths_are_refused_with_one_line_and_exit_2(
    bad: str, runs: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "figs"
    args = [str(runs[0])]
    if bad == "missing":
        args.append(str(tmp_path / "nope.npz"))
        expect = "nope.npz' does not exist"
    elif bad == "folder":
        args.append(str(tmp_path))
        expect = "is a folder; give the .npz file"
    elif bad == "not-a-log":
        text = tmp_path / "notes.npz"
        text.write_text("not a run log")
        args.append(str(text))
        expect = "damaged or not an .npz file"
    elif bad == "out-is-a-file":
        out = tmp_path / "file.png"
        out.write_text("x")
        expect = "is a file, not a folder"
    else:
        args += ["--labels", "a", "b"]
        expect = "2 labels for 1 runs"
    capsys.readouterr()
    assert main(["plot", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("flexjoint: error: ") and expect in err and err.count("\n") == 1
    if bad != "out-is-a-file":
        assert not out.exists()  # nothing drawn before every run log was read


def test_a_run_without_a_robot_source_takes_the_robot_given(
    runs: tuple[Path, Path], tmp_path: Path
) -> None:
    log = fj.RunLog.load(runs[0])
    log.metadata["robot"] = {"kind": "unknown"}  # e.g. a robot built in code
    with pytest.warns(UserWarning, match="iris-known: no tool path .*no usable robot source"):
        written = plot_runs(log, out_dir=tmp_path / "a")
    assert written[-1].name == RUN_FIGURES["tool_path"] and written[-1].stat().st_size > 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        plot_runs(log, out_dir=tmp_path / "b", robots=[fj.load_iris()])
    with pytest.raises(fj.loop.RunLogError, match="2 robots for 1 runs"):
        plot_runs(log, out_dir=tmp_path / "c", robots=[None, None])

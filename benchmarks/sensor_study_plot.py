"""The figure and table of the estimator study (benchmarks/sweeps/sensor_study.toml).

    flexjoint sweep benchmarks/sweeps/sensor_study.toml --out sensor_study.db --workers 2
    python benchmarks/sensor_study_plot.py sensor_study.db --out docs/figures

Reads the sweep's runs (:func:`flexjoint.sweeps.store.read_runs`, a pandas frame) and
draws, per scenario, the tracking error and the force error after the settle time
against the noise factor (at the presets' delay of 1 tick) and against the delay (at
the preset's noise), one line per estimator; a run that did not end "stable" is drawn
as a hollow marker at its error, a diverged one as a cross above the grey line. Writes
``sensor_study.png`` and ``sensor_study.md`` (every run: status, errors, max |u|)
atomically under ``--out``.
"""

from __future__ import annotations

import argparse
import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from flexjoint.files import write_bytes, write_text  # noqa: E402
from flexjoint.sweeps.store import read_runs  # noqa: E402

ESTIMATORS = ("none", "kalman", "savgol")
LABELS = {
    "none": "raw readings (differences)",
    "kalman": "Kalman filter",
    "savgol": "Savitzky-Golay",
}
METRICS = (
    ("max_tracking_error", "max |q - q_d| [rad]"),
    ("max_force_error", "max |lambda - lambda_d| [N]"),
)


def figure(runs, out: Path) -> Path:
    """The 2 x 4 grid of panels (scenario rows; metric x axis columns)."""
    scenarios = sorted(runs["scenario"].unique())
    fig, axes = plt.subplots(len(scenarios), 4, figsize=(17, 4 * len(scenarios)), squeeze=False)
    for row, name in enumerate(scenarios):
        mine = runs[runs["scenario"] == name]
        for col, ((metric, label), (axis, fixed, value)) in enumerate(
            (m, a)
            for m in METRICS
            for a in (("option.noise", "option.delay", 1), ("option.delay", "option.noise", 1.0))
        ):
            ax = axes[row][col]
            top = 10 * np.nanmax(mine[metric])  # diverged runs (no error) are drawn up here
            for i, est in enumerate(ESTIMATORS):
                line = mine[(mine["option.estimator"] == est) & (mine[fixed] == value)]
                line = line.sort_values(axis)
                x, y = line[axis].to_numpy(), line[metric].to_numpy()
                ok = (line["status"] == "stable").to_numpy()
                gone = line["status"].str.startswith("diverged").to_numpy()
                (h,) = ax.plot(x[~gone], y[~gone], "-", label=LABELS[est])
                c = h.get_color()
                ax.plot(x[ok], y[ok], "o", color=c)
                ax.plot(x[~ok & ~gone], y[~ok & ~gone], "o", mfc="none", color=c)
                ax.plot(x[gone], np.full(gone.sum(), top * 1.6 ** (i + 1)), "x", color=c, ms=8)
            ax.axhline(top, color="0.6", lw=0.8)
            ax.text(
                0.02,
                0.97,
                "x above the line: diverged",
                transform=ax.transAxes,
                va="top",
                fontsize=7,
                color="0.4",
            )
            ax.set_yscale("log")
            ax.set_xlabel(
                "noise factor (x the preset)" if axis == "option.noise" else "delay [ticks]"
            )
            ax.set_ylabel(label)
            ax.set_title(f"{name}, {'delay 1 tick' if fixed == 'option.delay' else 'preset noise'}")
            ax.grid(True, which="both", alpha=0.3)
        axes[row][0].legend(
            loc="center right",
            fontsize=8,
            title="filled: stable; hollow: oscillating or chattering",
            title_fontsize=8,
        )
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return write_bytes(out / "sensor_study.png", buf.getvalue())


def table(runs) -> str:
    """Every run as a Markdown row."""
    cols = ["scenario", "option.estimator", "option.noise", "option.delay", "status"]
    lines = [
        "| scenario | estimator | noise | delay | status | max abs(q - q_d) [rad] | "
        "max abs(lam - lam_d) [N] | max abs(u) [N m] | t_end [s] |",
        "| --- | --- | ---: | ---: | --- | ---: | ---: | ---: | ---: |",
    ]
    order = runs.sort_values(cols[:4])
    for _, r in order.iterrows():
        lines.append(
            f"| {r['scenario']} | {r['option.estimator']} | {r['option.noise']:g} | "
            f"{int(r['option.delay'])} | {r['status']} | {r['max_tracking_error']:.3g} | "
            f"{r['max_force_error']:.3g} | {r['max_input']:.3g} | {r['t_end']:.3g} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Write the figure and the table (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("db")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    runs = read_runs(args.db)
    args.out.mkdir(parents=True, exist_ok=True)
    png = figure(runs, args.out)
    md = write_text(args.out / "sensor_study.md", table(runs))
    print(f"wrote {png} and {md} ({len(runs)} runs)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The summary of a sweep: success rates, a heatmap, error histograms and the worst runs.

A run *succeeds* when its status is ``"stable"`` (:func:`flexjoint.analysis.status.run_status`:
its errors settled within the tolerances after the spec's settle time).
:func:`write_report` writes into a folder, each file atomically:

* ``success_<axis>.png`` per axis: the success rate against the axis's values (a
  random axis in quantile bins), one line per scenario;
* ``heatmap_<a>_<b>.png`` when asked: the success rate over two axes;
* ``errors.png``: histograms of the tracking and force errors after settling;
* ``report.md``: the counts per status, and the worst runs with their
  parameters and the command that reruns each alone (``flexjoint sweep-rerun``).
"""

from __future__ import annotations

import json
import math
import shlex
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from flexjoint.files import write_text, write_with
from flexjoint.sweeps.errors import SweepError
from flexjoint.sweeps.spec import SweepSpec, parse_spec_dict
from flexjoint.sweeps.store import read_meta, read_runs

#: Numeric axes with more distinct values than this are binned (quantiles).
MAX_LEVELS = 12
#: Number of quantile bins of a binned axis.
BINS = 8
#: Status ranks of "worst": stopped runs first, then unsettled ones, then stable.
STATUS_RANK = {"failed": 0, "diverged": 0, "interrupted": 0}


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


def status_counts(df: Any) -> Any:
    """Runs per scenario and kind of status (``"diverged at t = 1.3 s"`` counts as diverged)."""
    kind = df["status"].astype(str).str.split(" at t = ").str[0]
    return df.assign(kind=kind).groupby(["scenario", "kind"]).size().reset_index(name="runs")


def levels(df: Any, axis: str) -> Any:
    """The values of ``axis`` as plotting levels: themselves, or quantile-bin medians."""
    import pandas as pd

    col = df[axis]
    numeric = pd.api.types.is_numeric_dtype(col) and not pd.api.types.is_bool_dtype(col)
    if not numeric or col.nunique() <= MAX_LEVELS:
        return col
    bins = pd.qcut(col, min(BINS, col.nunique()), duplicates="drop")
    return col.groupby(bins, observed=True).transform("median")


def success_rates(df: Any, axis: str) -> Any:
    """Runs and success rate per scenario and level of ``axis`` (a DataFrame)."""
    work = df.assign(level=levels(df, axis), success=(df["status"] == "stable"))
    out = work.groupby(["scenario", "level"], observed=True)["success"].agg(["size", "mean"])
    return out.rename(columns={"size": "runs", "mean": "rate"}).reset_index()


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: Path) -> Path:
    plt = _plt()
    try:
        write_with(path, lambda fh: fig.savefig(fh, dpi=110, format="png"))
    finally:
        plt.close(fig)
    return path


def plot_success(df: Any, axis: str, path: Path) -> Path:
    """The success rate and the median tracking error against ``axis``, a line per scenario."""
    plt = _plt()
    table = success_rates(df, axis)
    work = df.assign(level=levels(df, axis))
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for scenario, part in table.groupby("scenario"):
        x = part["level"]
        numeric = np.issubdtype(np.asarray(x).dtype, np.number)
        pos = x if numeric else np.arange(len(x))
        ax.plot(pos, 100 * part["rate"], "o-", label=f"{scenario}")
        errors = work[work["scenario"] == scenario].groupby("level", observed=True)
        median = errors["max_tracking_error"].median().reindex(x.to_numpy())
        ax2.semilogy(pos, median.to_numpy(dtype=float), "o-", label=f"{scenario}")
        if not numeric:
            for a in (ax, ax2):
                a.set_xticks(pos, [str(v) for v in x])
    ax.set_ylabel("stable runs [%]")
    ax.set_ylim(-5, 105)
    ax.set_title(f"success rate against {axis} ({len(df)} runs)", fontsize=10)
    ax2.set_ylabel("median max abs(q - q_d) after settling [rad]")
    ax2.set_title("median tracking error (runs that did not stop)", fontsize=10)
    for a in (ax, ax2):
        a.set_xlabel(axis)
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def plot_heatmap(df: Any, a: str, b: str, path: Path) -> Path:
    """The success rate over axes ``a`` (x) and ``b`` (y), one panel per scenario."""
    plt = _plt()
    scenarios = sorted(df["scenario"].unique())
    fig, axes = plt.subplots(
        1, len(scenarios), figsize=(5 * len(scenarios), 4.5), squeeze=False, layout="constrained"
    )
    work = df.assign(la=levels(df, a), lb=levels(df, b), success=(df["status"] == "stable"))
    image = None
    for ax, scenario in zip(axes[0], scenarios, strict=True):
        part = work[work["scenario"] == scenario]
        grid = part.pivot_table(index="lb", columns="la", values="success", aggfunc="mean")
        image = ax.imshow(
            100 * grid.to_numpy(dtype=float), origin="lower", vmin=0, vmax=100, aspect="auto"
        )
        ax.set_xticks(
            range(grid.shape[1]),
            [f"{v:.3g}" if isinstance(v, float) else str(v) for v in grid.columns],
            rotation=45,
        )
        ax.set_yticks(
            range(grid.shape[0]),
            [f"{v:.3g}" if isinstance(v, float) else str(v) for v in grid.index],
        )
        ax.set_xlabel(a)
        ax.set_ylabel(b)
        ax.set_title(scenario, fontsize=9)
    if image is not None:
        fig.colorbar(image, ax=axes[0].tolist(), label="stable runs [%]")
    return _save(fig, path)


def plot_errors(df: Any, path: Path) -> Path:
    """Histograms of the tracking and force errors after settling (log scale)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, col, unit in zip(
        axes, ("max_tracking_error", "max_force_error"), ("rad", "N"), strict=True
    ):
        for scenario, part in df.groupby("scenario"):
            v = part[col].to_numpy(dtype=float)
            v = v[np.isfinite(v) & (v > 0)]
            if v.size:
                edges = np.logspace(np.log10(v.min()) - 0.1, np.log10(v.max()) + 0.1, 30)
                ax.hist(v, bins=edges, alpha=0.5, label=f"{scenario} ({v.size})")
        ax.set_xscale("log")
        ax.set_xlabel(f"{col} after settling [{unit}]")
        ax.set_ylabel("runs")
        if ax.get_legend_handles_labels()[0]:  # none when every run failed
            ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def worst(df: Any, count: int = 10) -> Any:
    """The ``count`` worst runs: stopped first, then unsettled, by tracking error."""
    rank = df["status"].map(lambda s: STATUS_RANK.get(str(s).split()[0], 1 if s != "stable" else 2))
    err = df["max_tracking_error"].astype(float).fillna(math.inf)
    order = df.assign(_rank=rank, _err=-err).sort_values(["_rank", "_err"], kind="stable")
    return order.drop(columns=["_rank", "_err"]).head(count)


def rerun_command(db: str | Path, run_id: str) -> str:
    """The command that reruns one run alone and saves its log."""
    return f"flexjoint sweep-rerun {shlex.quote(str(db))} {run_id} --out {run_id}.npz"


def rerun_call(spec: SweepSpec, row: Any) -> str:
    """The Python call that reruns one run alone (its run log)."""
    params = json.loads(row["params"])
    return f"flexjoint.sweeps.simulate_run({row['scenario']!r}, {spec.duration!r}, {params!r})"


def _g(value: Any) -> str:
    """A metric as text: ``"none"`` for a run that has none (it failed before any tick)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return "none"
    return "none" if math.isnan(v) else f"{v:.3g}"


def run_costs(df: Any, last_sweep: str | None = None) -> dict[str, float]:
    """Where a sweep's time went, per run [s]: medians over the runs that report them.

    ``simulation`` (``simulate`` alone), ``overhead`` (the rest of a run on its worker:
    build, metrics; ``wall_s - sim_s``), and from the last sweep's record (``meta``
    ``last_sweep``, :func:`~flexjoint.sweeps.runner.run_sweep`) ``outside`` (the sweep's
    wall time times its workers, less the runs' own time, per run: Dask and the client)
    and ``store`` (writing the results, per run). Keys without data are left out.
    """
    out: dict[str, float] = {}
    timed = df.dropna(subset=["wall_s", "sim_s"]) if "sim_s" in df else df.iloc[:0]
    if len(timed):
        out["simulation"] = float(timed["sim_s"].median())
        out["overhead"] = float((timed["wall_s"] - timed["sim_s"]).median())
    if last_sweep:
        costs = json.loads(last_sweep)
        runs = max(1, int(costs["runs"]))
        last = df.sort_values("finished").tail(runs)  # the last sweep's runs
        busy = float(last["wall_s"].dropna().sum())
        out["outside"] = max(0.0, costs["wall_s"] * costs["workers"] - busy) / runs
        out["store"] = costs["store_s"] / runs
    return out


def _cost_lines(costs: dict[str, float]) -> list[str]:
    if not costs:
        return []
    names = {
        "simulation": "simulation (median)",
        "overhead": "overhead on the worker: build, metrics (median of wall - simulation)",
        "outside": "outside the runs: Dask and the client (last sweep, per run)",
        "store": "writing the results to SQLite (last sweep, per run)",
    }
    lines = ["## Time per run", "", "| part | ms |", "| --- | ---: |"]
    lines += [f"| {names[k]} | {1e3 * v:.1f} |" for k, v in costs.items()]
    return [*lines, ""]


def _markdown(
    df: Any,
    spec: SweepSpec,
    db: Path,
    figures: Sequence[Path],
    count: int,
    costs: dict[str, float] | None = None,
) -> str:
    lines = [f"# Sweep report: {db.name}", "", f"{len(df)} runs of {spec.size()} in the spec.", ""]
    lines += ["| scenario | status | runs |", "| --- | --- | --- |"]
    lines += [f"| {r.scenario} | {r.kind} | {r.runs} |" for r in status_counts(df).itertuples()]
    lines += ["", *_cost_lines(costs or {})]
    lines += ["Figures: " + ", ".join(f"`{p.name}`" for p in figures), ""]
    lines += [f"## The {min(count, len(df))} worst runs", ""]
    for _, row in worst(df, count).iterrows():
        lines += [
            f"- `{row['run_id']}` ({row['scenario']}): **{row['status']}**, "
            f"max abs(q - q_d) = {_g(row['max_tracking_error'])} rad, max abs(lambda - "
            f"lambda_d) = {_g(row['max_force_error'])}, max abs(u) = {_g(row['max_input'])} "
            f"N m; parameters `{row['params']}`"
            + (f"; error: {row['error']}" if row["error"] else ""),
            f"  - rerun: `{rerun_command(db, row['run_id'])}`",
            f"  - Python: `{rerun_call(spec, row)}`",
        ]
    return "\n".join(lines) + "\n"


def write_report(
    db: str | Path, out: str | Path, heatmap: Sequence[str] | None = None, count: int = 10
) -> list[Path]:
    """Write the figures and ``report.md`` of a sweep database into ``out``; the paths."""
    if isinstance(count, bool) or not isinstance(count, int) or count < 0:
        raise SweepError(f"the number of worst runs (--worst) must be >= 0, got {count!r}")
    db, out = Path(db), Path(out)
    meta = read_meta(db)
    if meta is None:
        raise SweepError(f"{str(db)!r} is not a sweep database (missing or empty)")
    spec = parse_spec_dict(json.loads(meta["spec"]))
    df = read_runs(db)
    if df.empty:
        raise SweepError(f"{str(db)!r} holds no finished run yet; run the sweep first")
    axes = [a.name for a in spec.axes]
    if heatmap is not None:
        unknown = [h for h in heatmap if h not in axes]
        if len(heatmap) != 2 or unknown:
            raise SweepError(f"--heatmap takes two of the sweep's axes {axes}, got {list(heatmap)}")
    figures = [plot_success(df, a, out / f"success_{_safe(a)}.png") for a in axes]
    if heatmap is not None:
        a, b = heatmap
        figures.append(plot_heatmap(df, a, b, out / f"heatmap_{_safe(a)}_{_safe(b)}.png"))
    figures.append(plot_errors(df, out / "errors.png"))
    costs = run_costs(df, meta.get("last_sweep"))
    md = write_text(out / "report.md", _markdown(df, spec, db, figures, count, costs))
    return [*figures, md]


__all__ = [
    "levels",
    "run_costs",
    "plot_errors",
    "plot_heatmap",
    "plot_success",
    "rerun_call",
    "rerun_command",
    "status_counts",
    "success_rates",
    "worst",
    "write_report",
]

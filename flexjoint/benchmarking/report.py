"""Reports of ``flexjoint bench``: Markdown tables and the scaling figure."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from flexjoint.benchmarking.cases import CONTROLLERS
from flexjoint.files import write_with


def markdown(result: dict[str, Any]) -> str:
    """Markdown tables of a run's result: steps, Pinocchio calls, simulation, scaling."""
    rows = result["rows"]
    floor = {(r["robot"], r["controller"]): r for r in rows if r["metric"] == "floor"}
    slow = {(r["robot"], r["controller"]): r for r in rows if r["metric"] == "step:python"}

    def python_cells(r: dict) -> str:
        ps = slow.get((r["robot"], r["controller"]))
        return "- | -" if ps is None else f"{ps['median_us']:.1f} | {ps['ratio']:.1f}"

    out = [
        f"flexjoint bench ({result['meta']['mode']}): times per step [us]",
        "",
        "| robot | controller | step median | IQR | p90 | floor median | step / floor | steps "
        "| python step | python / step |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    out += [
        f"| {r['robot']} | {r['controller']} | {r['median_us']:.1f} | {r['iqr_us']:.1f} | "
        f"{r['p90_us']:.1f} | {floor[r['robot'], r['controller']]['median_us']:.1f} | "
        f"{r['ratio']:.2f} | {r['n']} | {python_cells(r)} |"
        for r in rows
        if r["metric"] == "step" and not r["robot"].startswith("chain-")
    ]
    out += [
        "",
        "| robot | floor part (Pinocchio) | median [us] | IQR [us] |",
        "| --- | --- | ---: | ---: |",
    ]
    out += [
        f"| {r['robot']} | {r['metric'][5:]} | {r['median_us']:.2f} | {r['iqr_us']:.2f} |"
        for r in rows
        if r["metric"].startswith("call:")
    ]
    out += [
        "",
        "| scenario | integrator | plant | simulated [s] | wall [s] | real-time factor "
        "| tick median [us] | tick p90 [us] | status |",
        "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | --- |",
    ]
    out += [
        f"| {r['controller']} | {r.get('integrator', 'rk4')} | {r.get('backend', 'python')} | "
        f"{r['sim_s']:.3f} | {r['wall_s']:.2f} | {r['ratio']:.2f} | "
        f"{r['median_us']:.0f} | {r['p90_us']:.0f} | {r['status']} |"
        for r in rows
        if r["metric"].startswith("sim")
    ]
    sensing = [r for r in rows if r["metric"] == "sensors"]  # flexjoint.benchmarking.sensing
    if sensing:
        out += ["", "| scenario | plant | clean tick [us] | with sensors [us] | ratio | status |"]
        out += ["| --- | --- | ---: | ---: | ---: | --- |"]
        out += [
            f"| {r['controller']} | {r['backend']} | {r['clean_us']:.0f} | {r['median_us']:.0f} "
            f"| {r['ratio']:.3f} | {r['status']} |"
            for r in sensing
        ]
    return "\n".join(out + scaling_table(rows)) + "\n"


def _scaling(rows: Sequence[dict]) -> dict[int, dict[str, float]]:
    table: dict[int, dict[str, float]] = {}
    for r in rows:
        if r["robot"].startswith("chain-") and r["metric"] in ("step", "floor"):
            table.setdefault(r["n_joints"], {})[f"{r['controller']}/{r['metric']}"] = r["median_us"]
    return dict(sorted(table.items()))


def scaling_table(rows: Sequence[dict]) -> list[str]:
    """Markdown lines: step and floor medians [us] against the chain's number of joints."""
    t = _scaling(rows)
    if not t:
        return []
    head = " | ".join(f"{c} step | floor | ratio" for c in CONTROLLERS)
    out = ["", f"| joints | {head} |", "| ---: |" + " ---: |" * (3 * len(CONTROLLERS))]
    for n, v in t.items():
        out.append(
            f"| {n} | "
            + " | ".join(
                f"{v[c + '/step']:.0f} | {v[c + '/floor']:.0f} | "
                f"{v[c + '/step'] / v[c + '/floor']:.2f}"
                for c in CONTROLLERS
            )
            + " |"
        )
    lo, hi = t[min(t)], t[max(t)]
    out.append(
        f"| growth {min(t)} -> {max(t)} | "
        + " | ".join(
            f"x{hi[c + '/step'] / lo[c + '/step']:.1f} | "
            f"x{hi[c + '/floor'] / lo[c + '/floor']:.1f} | "
            for c in CONTROLLERS
        )
        + " |"
    )
    return out


def plot_scaling(rows: Sequence[dict], path: str) -> None:
    """Write the scaling figure (step and floor medians [us] against joints) as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = _scaling(rows)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for i, c in enumerate(CONTROLLERS):
        ax.plot(list(t), [v[c + "/step"] for v in t.values()], "o-", color=f"C{i}", label=c)
        ax.plot(
            list(t),
            [v[c + "/floor"] for v in t.values()],
            "s--",
            color=f"C{i}",
            alpha=0.6,
            label=f"{c} floor",
        )
    ax.set(
        yscale="log",
        xlabel="joints n",
        ylabel="median time per step [us]",
        title="controller step vs Pinocchio floor (serial chain, plane on the tip)",
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    try:  # atomic: a failed write keeps the previous figure
        fmt = Path(path).suffix[1:].lower() or "png"
        write_with(path, lambda fh: fig.savefig(fh, dpi=120, format=fmt))
    finally:
        plt.close(fig)


__all__ = ["markdown", "plot_scaling", "scaling_table"]

"""How long a Panda HTML replay takes to load in headless Chromium, per mesh detail.

The 2.5 s ``panda-table`` run is written with :func:`flexjoint.viewer.write_replay_html`
at each detail; each file is opened ``--repeats`` times in a fresh page of Debian's
Chromium (headless, SwiftShader WebGL, driven by Playwright) and timed from ``goto`` to
the moment every link mesh and every ghost clone is in the scene, the animation is
loaded and two frames are drawn (as ``tests/test_viewer_browser.py`` waits). Prints the
file sizes, the median load times and the median CPU time [s] all of Chromium's processes
(renderer, GPU process with its software rasterizer, browser) spent on each load, which
a busy machine inflates less than the wall time; ``--json`` keeps them.

    python benchmarks/bench_replay_load.py --repeats 5 --json benchmarks/measured/replay_load.json
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import tempfile
import time
from pathlib import Path

import flexjoint as fj
from flexjoint.viewer import animate, viewer_for_log, write_replay_html

CHROMIUM = "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--enable-unsafe-swiftshader", "--disable-quic"]
READY = """(names) => typeof flexjoint_ready !== "undefined" && flexjoint_ready
    && viewer.animator.duration > 0 && names.every(n => ["robot", "ghost"].every(g =>
        "<object>" in viewer.scene_tree.find(["meshcat", "flexjoint", g, "visuals", n])
            .children))"""


def chromium_cpu() -> float:
    """CPU time [s] (user + system) of this process's child processes so far (Chromium)."""
    import psutil

    total = 0.0
    for child in psutil.Process(os.getpid()).children(recursive=True):
        try:
            times = child.cpu_times()
        except psutil.Error:  # ended meanwhile
            continue
        total += times.user + times.system
    return total


def load_times(html: Path, names: list[str], repeats: int) -> tuple[list[float], list[float]]:
    """Seconds from ``goto`` to every mesh in and two frames drawn, and Chromium's CPU [s].

    ``repeats`` loads, each in a fresh page of one browser.
    """
    from playwright.sync_api import sync_playwright

    profile = tempfile.mkdtemp(prefix="flexjoint-bench-")
    out, cpu = [], []
    with sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            profile, executable_path=CHROMIUM, args=FLAGS, headless=True
        )
        try:
            for _ in range(repeats):
                page = context.new_page()
                cpu0 = chromium_cpu()
                start = time.perf_counter()
                page.goto(html.resolve().as_uri())
                page.wait_for_function(READY, arg=names, timeout=60_000, polling=20)
                page.evaluate(
                    "() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"
                )
                out.append(time.perf_counter() - start)
                cpu.append(chromium_cpu() - cpu0)
                page.close()
        finally:
            context.close()
            shutil.rmtree(profile, ignore_errors=True)
    return out, cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", default=None)
    parser.add_argument("--details", nargs="+", default=["full", "low"])
    args = parser.parse_args()
    log = fj.scenarios.build("panda-table", duration=2.5).simulate()
    folder = Path(tempfile.mkdtemp(prefix="flexjoint-replays-"))
    rows = []
    for detail in args.details:
        start = time.perf_counter()
        html = write_replay_html(log, folder / f"panda_{detail}.html", detail=detail)
        written = time.perf_counter() - start
        viewer = viewer_for_log(log, server=False, detail=detail)
        animate(viewer, log)
        names = [n.rsplit("/", 1)[1] for n in viewer.visual_nodes]
        times, cpu = load_times(html, names, args.repeats)
        row = {
            "detail": detail,
            "bytes": html.stat().st_size,
            "write_s": written,
            "load_s": times,
            "median_load_s": statistics.median(times),
            "cpu_s": cpu,
            "median_cpu_s": statistics.median(cpu),
            "load_average": os.getloadavg()[0],
        }
        rows.append(row)
        print(
            f"detail={detail}: {row['bytes'] / 1e6:.2f} MB, written in {written:.2f} s, "
            f"load median {row['median_load_s']:.2f} s over {len(times)} "
            f"(min {min(times):.2f}, max {max(times):.2f}); Chromium CPU median "
            f"{row['median_cpu_s']:.2f} s; load average {row['load_average']:.1f}",
            flush=True,
        )
    if args.json:
        fj.files.write_text(args.json, json.dumps({"rows": rows}, indent=1))  # atomic
    shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()

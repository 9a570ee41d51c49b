"""How long a Panda HTML replay takes to load in headless Chromium, per mesh detail.

The 2.5 s ``panda-table`` run is written with :func:`flexjoint.viewer.write_replay_html`
at each detail; each file is opened ``--repeats`` times in a fresh page of Debian's
Chromium (headless, SwiftShader WebGL, driven by Playwright) and timed from ``goto`` to
the moment every link mesh and every ghost clone is in the scene, the animation is
loaded and two frames are drawn (as ``tests/test_viewer_browser.py`` waits). Prints the
file sizes and the median load times; ``--json`` keeps them.

    python benchmarks/bench_replay_load.py --repeats 5 --json benchmarks/measured/replay_load.json
"""

from __future__ import annotations

import argparse
import json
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


def load_times(html: Path, names: list[str], repeats: int) -> list[float]:
    """Seconds from ``goto`` to every mesh in and two frames drawn, ``repeats`` times."""
    from playwright.sync_api import sync_playwright

    profile = tempfile.mkdtemp(prefix="flexjoint-bench-")
    out = []
    with sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            profile, executable_path=CHROMIUM, args=FLAGS, headless=True
        )
        try:
            for _ in range(repeats):
                page = context.new_page()
                start = time.perf_counter()
                page.goto(html.resolve().as_uri())
                page.wait_for_function(READY, arg=names, timeout=60_000, polling=20)
                page.evaluate(
                    "() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"
                )
                out.append(time.perf_counter() - start)
                page.close()
        finally:
            context.close()
            shutil.rmtree(profile, ignore_errors=True)
    return out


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
        times = load_times(html, names, args.repeats)
        row = {
            "detail": detail,
            "bytes": html.stat().st_size,
            "write_s": written,
            "load_s": times,
            "median_load_s": statistics.median(times),
        }
        rows.append(row)
        print(
            f"detail={detail}: {row['bytes'] / 1e6:.2f} MB, written in {written:.2f} s, "
            f"load median {row['median_load_s']:.2f} s over {len(times)} "
            f"(min {min(times):.2f}, max {max(times):.2f})",
            flush=True,
        )
    if args.json:
        Path(args.json).write_text(json.dumps({"rows": rows}, indent=1))
    shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()

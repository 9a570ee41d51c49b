"""Command-line glue: ``flexjoint replay`` and the ``--viz`` options of ``flexjoint simulate``.

``flexjoint/cli.py`` calls :func:`add_replay_parser` and
:func:`add_viz_arguments` while it builds its parser, and
:func:`make_live_callback` when ``simulate --viz`` starts a run. This module
imports neither meshcat nor the viewer until a command needs them.
"""

from __future__ import annotations

import argparse
import atexit
import sys
import time
import weakref
from pathlib import Path
from typing import Any

from flexjoint.viewer.errors import ViewerError

#: The live views :func:`finish_live` has finished (each is finished once).
_FINISHED: weakref.WeakSet[Any] = weakref.WeakSet()


def _speed(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"speed must be a number, got {text!r}") from None
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"speed must be >= 0, got {text!r}")
    return value


def _force_scale(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"force scale must be a number [m/N], got {text!r}"
        ) from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(
            f"force scale must be finite and > 0 [m/N], got {text!r} (leave it out: scaled to "
            "the arm)"
        )
    return value


def add_force_scale(parser: Any) -> None:
    """Add ``--force-scale M_PER_N`` (default: the arrow scaled to the arm)."""
    parser.add_argument(
        "--force-scale",
        type=_force_scale,
        default=None,
        metavar="M_PER_N",
        help="force arrow length per newton [m/N] (default: a quarter of the arm's reach at "
        "the run's largest force)",
    )


def add_viz_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--viz``, ``--speed S``, ``--no-browser`` and ``--force-scale`` to ``simulate``."""
    group = parser.add_argument_group("live view")
    group.add_argument(
        "--viz", action="store_true", help="show the run in the browser while it is computed"
    )
    group.add_argument(
        "--speed",
        type=_speed,
        default=1.0,
        help="run seconds per wall second for --viz (default 1 = real time; 0 = as fast as "
        "possible)",
    )
    group.add_argument(
        "--no-browser",
        action="store_true",
        help="do not open a browser (print the viewer's URL only)",
    )
    add_force_scale(group)


def hold(url: str | None, *, enabled: bool | None = None) -> None:
    """Keep the viewer's page served until Ctrl-C (only on a terminal unless ``enabled``)."""
    if enabled is None:
        enabled = sys.stdin is not None and sys.stdin.isatty()
    if not enabled or not url:
        return
    print(f"flexjoint viewer: scene kept at {url}; press Ctrl-C to quit", file=sys.stderr)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        print("", file=sys.stderr)


def finish_live(live: Any, *, wait: bool | None = None) -> None:
    """After a ``--viz`` run: draw the final state and paths, then :func:`hold` the page."""
    if live is None or live in _FINISHED:
        return
    _FINISHED.add(live)
    live.finish()
    hold(live.url, enabled=wait)


def make_live_callback(args: argparse.Namespace, plant: Any) -> Any:
    """The ``on_tick`` callback for ``simulate --viz`` (a :class:`LiveView`), or None.

    Reads ``args.viz``, ``args.speed`` and ``args.no_browser``. When the
    command ends, the final state is drawn and, on a terminal, the page stays
    served until Ctrl-C (an exit hook calls :func:`finish_live`; calling it
    yourself after ``simulate`` does the same earlier).
    """
    if not getattr(args, "viz", False):
        return None
    from flexjoint.viewer.live import LiveView

    speed = getattr(args, "speed", 1.0)
    live = LiveView(
        plant,
        speed=speed,
        open_browser=not getattr(args, "no_browser", False),
        port=getattr(args, "port", None),
        force_scale=getattr(args, "force_scale", None),
        package_dirs=getattr(args, "package_dirs", ()),
    )
    atexit.register(finish_live, live)
    return live


def add_replay_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``replay RUN.npz [--html OUT.html] [--detail low] [--no-browser] [--speed S]``.

    The parser's ``func`` default is :func:`run_replay`.
    """
    p = subparsers.add_parser(
        "replay",
        help="play a saved run in the browser, or write it as a self-contained HTML file",
        description="Play a run log (.npz) in the browser (meshcat), or with --html write a "
        "self-contained page that opens from disk without Python.",
    )
    p.add_argument("run", metavar="RUN.npz", help="run log written by `simulate --out`")
    p.add_argument("--html", metavar="OUT.html", default=None, help="write an HTML replay here")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.add_argument(
        "--speed",
        type=_speed,
        default=1.0,
        help="run seconds per playback second (default 1 = real time)",
    )
    p.add_argument("--fps", type=float, default=30.0, help="animation frames per second")
    p.add_argument("--port", type=int, default=None, help="web port (default: first free >= 7000)")
    p.add_argument(
        "--detail",
        choices=("full", "low"),
        default="full",
        help="meshes: the URDF's visuals (full, default) or simplified ones in one colour per "
        "link (low: a much smaller --html file)",
    )
    add_force_scale(p)
    from flexjoint.scenarios.arm_options import add_urdf_arguments

    add_urdf_arguments(p)
    p.set_defaults(func=run_replay)
    return p


def run_replay(args: argparse.Namespace, *, wait: bool | None = None) -> int:
    """Carry out ``flexjoint replay`` (see :func:`add_replay_parser`); returns the exit status.

    With ``--html`` only the file is written (no server). Otherwise the run
    plays in the browser and the page stays served until Ctrl-C (on a terminal).
    """
    from flexjoint.viewer.replay import replay, write_replay_html

    speed = float(args.speed)
    if speed <= 0:
        raise ViewerError(f"replay speed must be > 0 (1 = real time), got {speed:g}")
    drawing: dict[str, Any] = {
        "force_scale": getattr(args, "force_scale", None),
        "package_dirs": getattr(args, "package_dirs", ()),
        "repair_inertia": getattr(args, "repair_inertia", False),
    }
    if args.html:
        detail = getattr(args, "detail", "full")
        out = write_replay_html(
            args.run, Path(args.html), fps=args.fps, speed=speed, detail=detail, **drawing
        )
        print(f"HTML replay: {out.resolve()} ({out.stat().st_size / 1e6:.1f} MB)")
        return 0
    viewer = replay(
        args.run,
        speed=speed,
        fps=args.fps,
        port=getattr(args, "port", None),
        open_browser=not args.no_browser,
        quiet=True,
        detail=getattr(args, "detail", "full"),
        **drawing,
    )
    print(f"replay of {args.run}: {viewer.url}")
    try:
        hold(viewer.url, enabled=wait)
    finally:
        viewer.close()
    return 0


__all__ = [
    "add_replay_parser",
    "add_viz_arguments",
    "finish_live",
    "hold",
    "make_live_callback",
    "run_replay",
]

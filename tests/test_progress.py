"""The progress bar: shown on request, silent otherwise."""

from __future__ import annotations

import io

from flexjoint.loop.progress import Progress


def test_progress_writes_when_enabled() -> None:
    out = io.StringIO()
    bar = Progress(2.0, enabled=True, stream=out)
    bar.update(2.0)
    bar.close()
    text = out.getvalue()
    assert "2.00/2.00 s sim" in text and "#" * 30 in text and text.endswith("\n")


def test_progress_is_off_when_not_a_terminal() -> None:
    out = io.StringIO()  # isatty() is False
    bar = Progress(2.0, stream=out)
    bar.update(1.0)
    bar.close()
    assert out.getvalue() == ""

"""The run log: every signal at the control rate, saved to and loaded from ``.npz``.

Arrays are time-major: ``t (N,)``, ``q (N, n)`` link angles, ``dq (N, n)``,
``qm (N, n)`` link-side rotor angles, ``dqm (N, n)``, ``q_des (N, n)``,
``lam (N, kappa)``, ``lam_des (N, kappa)``, ``tau_s (N, n)``, ``tau_sd (N, n)``,
``u (N, n)``, ``psi (N, kappa)`` constraint residual; controller state (e.g.
parameter estimates) under ``extra/NAME``; metadata as JSON under ``__meta__``.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._version import __version__
from .exceptions import RunLogError

FORMAT = "flexjoint-runlog"
FORMAT_VERSION = 1
SIGNALS: tuple[str, ...] = (
    "t",
    "q",
    "dq",
    "qm",
    "dqm",
    "q_des",
    "lam",
    "lam_des",
    "tau_s",
    "tau_sd",
    "u",
    "psi",
)


@dataclass
class RunLog:
    """Signals of one run (see the module docstring for names and shapes).

    Attributes
    ----------
    signals
        ``{name: array}`` for every name in :data:`SIGNALS`.
    extras
        Controller state arrays, time-major (N, ...).
    metadata
        Robot source, scenario, settings, flexjoint version, status.
    """

    signals: dict[str, np.ndarray]
    extras: dict[str, np.ndarray] = field(default_factory=dict)
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        missing = [s for s in SIGNALS if s not in self.signals]
        if missing:
            raise RunLogError(f"run log lacks signals {missing}")
        N = len(self.signals["t"])
        for name, arr in {
            **self.signals,
            **{f"extra/{k}": v for k, v in self.extras.items()},
        }.items():
            if len(arr) != N:
                raise RunLogError(f"signal {name!r} has {len(arr)} rows, t has {N}")

    def __getattr__(self, name: str) -> np.ndarray:
        signals = self.__dict__.get("signals", {})
        if name in signals:
            return signals[name]
        raise AttributeError(name)

    def __len__(self) -> int:
        return len(self.signals["t"])

    @property
    def status(self) -> str:
        """``"completed"`` or ``"diverged"``."""
        return str(self.metadata.get("status", "completed"))

    @property
    def diverged(self) -> bool:
        """True when the run stopped on divergence."""
        return self.status == "diverged"

    def truncated(self, rows: int) -> RunLog:
        """The first ``rows`` rows."""
        return RunLog(
            {k: v[:rows] for k, v in self.signals.items()},
            {k: v[:rows] for k, v in self.extras.items()},
            dict(self.metadata),
        )

    # ------------------------------------------------------------------ I/O
    def save(self, path: str | Path) -> Path:
        """Write an ``.npz`` file; returns its path."""
        path = Path(path)
        meta = {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "flexjoint_version": __version__,
        }
        meta.update(self.metadata)
        arrays: dict[str, Any] = dict(self.signals)
        arrays.update({f"extra/{k}": v for k, v in self.extras.items()})
        arrays["__meta__"] = np.array(json.dumps(meta, default=_json_default))
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("wb") as fh:
            np.savez_compressed(fh, **arrays)
        return path

    @classmethod
    def load(cls, path: str | Path) -> RunLog:
        """Read a file written by :meth:`save`, with clear errors for bad files."""
        path = Path(path)
        if not path.exists():
            raise RunLogError(f"run log {str(path)!r} does not exist")
        if not zipfile.is_zipfile(path):
            raise RunLogError(
                f"run log {str(path)!r} is damaged or not an .npz file (no zip directory); "
                "write run logs with RunLog.save or `flexjoint simulate --out`"
            )
        try:
            with np.load(path, allow_pickle=False) as z:
                contents = {k: z[k] for k in z.files}
        except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
            raise RunLogError(
                f"run log {str(path)!r} is damaged or not an .npz file: {exc}"
            ) from None
        if "__meta__" not in contents:
            raise RunLogError(
                f"{str(path)!r} is an .npz file but not a flexjoint run log (no __meta__)"
            )
        try:
            meta = json.loads(str(contents.pop("__meta__")))
        except json.JSONDecodeError as exc:
            raise RunLogError(f"run log {str(path)!r} has damaged metadata: {exc}") from None
        if meta.get("format") != FORMAT:
            raise RunLogError(
                f"{str(path)!r} is not a flexjoint run log (format {meta.get('format')!r})"
            )
        version = meta.get("format_version")
        if version != FORMAT_VERSION:
            raise RunLogError(
                f"run log {str(path)!r} has format version {version!r} (written by flexjoint "
                f"{meta.get('flexjoint_version')!r}); this flexjoint {__version__} reads version "
                f"{FORMAT_VERSION}: re-run the simulation with this version"
            )
        signals = {k: v for k, v in contents.items() if not k.startswith("extra/")}
        extras = {k[len("extra/") :]: v for k, v in contents.items() if k.startswith("extra/")}
        return cls(signals, extras, meta)


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


__all__ = ["FORMAT_VERSION", "SIGNALS", "RunLog"]

"""The run log: every signal at the control rate, saved to and loaded from ``.npz``.

Arrays are time-major: ``t (N,)``, ``q (N, n)`` link angles, ``dq (N, n)``,
``qm (N, n)`` link-side rotor angles, ``dqm (N, n)``, ``q_des (N, n)``,
``lam (N, kappa)``, ``lam_des (N, kappa)``, ``tau_s (N, n)``, ``tau_sd (N, n)``,
``u (N, n)``, ``psi (N, kappa)`` constraint residual; runs of :func:`flexjoint.simulate`
also hold ``u_applied (N, n)``, the torque the motors applied (``u`` clipped by the
torque limits, docs/friction.md); controller state (e.g.
parameter estimates) under ``extra/NAME``; metadata as JSON under ``__meta__``.
A run with sensors (docs/sensors.md) adds what the controller received,
``meas_q``, ``meas_dq``, ``meas_tau_s``, ... (N, .), beside the truth.
"""

from __future__ import annotations

import dataclasses
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from flexjoint._version import __version__
from flexjoint.files import write_with
from flexjoint.loop.errors import RunLogError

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
        for what, table in (("signals", self.signals), ("extras", self.extras)):
            if not isinstance(table, dict):
                raise RunLogError(f"run log {what} must be a dict of arrays, got {table!r}")
            for name, arr in table.items():
                if np.ndim(arr) < 1:
                    raise RunLogError(
                        f"run log {what[:-1]} {name!r} must be an array with one row per tick, "
                        f"got {arr!r}"
                    )
        if not isinstance(self.metadata, dict):
            raise RunLogError(f"run log metadata must be a dict, got {self.metadata!r}")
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
        """``"completed"``, ``"diverged"``, ``"interrupted"`` (Ctrl-C) or ``"failed"`` (error)."""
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
        """Write an ``.npz`` file atomically; returns its path.

        The file is written next to ``path`` and renamed over it only when complete
        (:func:`flexjoint.files.atomic_open`): a failed save leaves the previous
        file intact. The metadata records every array's shape, so that a damaged
        file is recognised on :meth:`load`.

        Raises
        ------
        RunLogError
            A metadata value is not JSON-serialisable (the message names its key).
        FileWriteError
            The file cannot be written (the message names the path and the cause).
        """
        path = _path(path, "save")
        meta: dict[str, Any] = {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "flexjoint_version": __version__,
        }
        meta.update(self.metadata)
        arrays: dict[str, Any] = {k: np.asarray(v) for k, v in self.signals.items()}
        arrays.update({f"extra/{k}": np.asarray(v) for k, v in self.extras.items()})
        for name, arr in arrays.items():
            if arr.dtype.kind not in "biuf":
                raise RunLogError(
                    f"signal {name!r} has dtype {arr.dtype}; run logs hold numbers only"
                )
        meta[MANIFEST] = {name: list(arr.shape) for name, arr in arrays.items()}
        arrays["__meta__"] = np.array(_metadata_json(meta))
        return write_with(path, lambda fh: np.savez_compressed(fh, **arrays))

    @classmethod
    def load(cls, path: str | Path) -> RunLog:
        """Read a file written by :meth:`save`.

        Raises
        ------
        RunLogError
            For any file that is not an intact flexjoint run log of this format
            version (missing, a folder, damaged, foreign, inconsistent); the
            message names the path.
        """
        path = _path(path, "load")
        if not path.exists():
            raise RunLogError(f"run log {str(path)!r} does not exist")
        if path.is_dir():
            raise RunLogError(f"run log {str(path)!r} is a folder; give the .npz file")
        try:
            return cls._load(path)
        except RunLogError:
            raise
        except Exception as exc:  # any reader error means a damaged file
            raise RunLogError(
                f"run log {str(path)!r} is damaged or not an .npz file "
                f"({type(exc).__name__}: {exc})"
            ) from None

    @classmethod
    def _load(cls, path: Path) -> RunLog:
        if not zipfile.is_zipfile(path):
            raise RunLogError(
                f"run log {str(path)!r} is damaged or not an .npz file (no zip directory); "
                "write run logs with RunLog.save or `flexjoint simulate --out`"
            )
        with np.load(path, allow_pickle=False) as z:
            contents = {k: z[k] for k in z.files}
        if "__meta__" not in contents:
            raise RunLogError(
                f"{str(path)!r} is an .npz file but not a flexjoint run log (no __meta__)"
            )
        try:
            meta = json.loads(str(contents.pop("__meta__")))
        except (json.JSONDecodeError, UnicodeError) as exc:
            raise RunLogError(f"run log {str(path)!r} has damaged metadata: {exc}") from None
        if not isinstance(meta, dict):
            raise RunLogError(
                f"run log {str(path)!r} has damaged metadata: a JSON {type(meta).__name__}, "
                "not an object"
            )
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
        _check_arrays(path, contents, meta.get(MANIFEST))
        signals = {k: v for k, v in contents.items() if not k.startswith("extra/")}
        extras = {k[len("extra/") :]: v for k, v in contents.items() if k.startswith("extra/")}
        try:
            return cls(signals, extras, meta)
        except RunLogError as exc:
            raise RunLogError(f"run log {str(path)!r} is inconsistent: {exc}") from None


#: Metadata key of the ``{array name: shape}`` manifest written by :meth:`RunLog.save`.
MANIFEST = "array_shapes"


def _check_arrays(path: Path, contents: dict[str, np.ndarray], manifest: Any) -> None:
    """Shapes and dtypes of the arrays read, against the manifest when the file has one."""
    where = f"run log {str(path)!r}"
    if manifest is not None:
        if not isinstance(manifest, dict):
            raise RunLogError(f"{where} has damaged metadata: {MANIFEST} is not an object")
        got = {name: list(arr.shape) for name, arr in contents.items()}
        if got != manifest:
            missing = sorted(set(manifest) - set(got))
            extra = sorted(set(got) - set(manifest))
            changed = sorted(k for k in set(got) & set(manifest) if got[k] != manifest[k])
            raise RunLogError(
                f"{where} is damaged: its arrays differ from those it was saved with "
                f"(missing {missing}, unexpected {extra}, other shape {changed})"
            )
    for name, arr in contents.items():
        if arr.dtype.kind not in "biuf":
            raise RunLogError(f"{where}: array {name!r} has dtype {arr.dtype}, not numbers")
        want = 1 if name == "t" else 2 if name in SIGNALS or name.startswith("meas_") else None
        if want is not None and arr.ndim != want:
            raise RunLogError(
                f"{where}: signal {name!r} has shape {arr.shape}; it must be {want}-D (time-major)"
            )


def _path(path: Any, verb: str) -> Path:
    """``path`` as a :class:`Path`, or a :class:`RunLogError` naming it."""
    if not isinstance(path, (str, Path)) or str(path) == "":
        raise RunLogError(f"RunLog.{verb} needs a file path (str or Path), got {path!r}")
    return Path(path)


def _metadata_json(meta: dict[str, Any]) -> str:
    """``meta`` as JSON, or a :class:`RunLogError` naming the first key that cannot be."""
    for key, value in meta.items():
        if not isinstance(key, str):
            raise RunLogError(f"run log metadata keys must be strings, got {key!r}")
        try:
            json.dumps(value, default=_json_default, allow_nan=True)
        except (TypeError, ValueError) as exc:
            raise RunLogError(
                f"run log metadata {key!r} = {_short(value)} cannot be saved as JSON ({exc}); "
                "store numbers, strings, lists, dicts or numpy arrays"
            ) from None
    return json.dumps(meta, default=_json_default)


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):  # e.g. a drive's Friction
        return dataclasses.asdict(obj)
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")


__all__ = ["FORMAT_VERSION", "MANIFEST", "SIGNALS", "RunLog"]

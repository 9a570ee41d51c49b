"""What a ROS node runs: :class:`RunDescription`, the run options as a file or ROS parameters.

Both nodes build their objects from the same run options as ``flexjoint
simulate`` (:mod:`flexjoint.scenarios.run_options`): the simulator takes the
plant and the start from them, the controller node takes the controller (with
its own model). A description is written and read as JSON
(``--description FILE``) and declared by ``ros-control`` as its ROS parameters
(read back after ``--ros-args -p name:=value`` overrides), so a controller is
described by one file that a later C++ controller can load too.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from flexjoint.files import write_text
from flexjoint.ros.errors import RosError
from flexjoint.scenarios.base import Built
from flexjoint.scenarios.run_options import (
    RUN_OPTIONS,
    add_run_arguments,
    built_from_args,
    run_option_types,
)

#: The ROS parameter type of each run option; None is declared as "" (text) or 0 (numbers).
PARAMETER_TYPES: dict[str, type] = run_option_types()


def defaults() -> dict[str, Any]:
    """The run options' defaults, as :func:`~flexjoint.scenarios.run_options.add_run_arguments`."""
    parser = argparse.ArgumentParser(add_help=False)
    add_run_arguments(parser, required=False)
    values = vars(parser.parse_args([]))
    return {k: values[k] for k in RUN_OPTIONS}


@dataclass(frozen=True)
class RunDescription:
    """The run options of one run (see :data:`~flexjoint.scenarios.run_options.RUN_OPTIONS`).

    Attributes
    ----------
    options
        Every run option by its argparse name (``scenario``, ``robot``,
        ``surface``, ...); exactly one of ``scenario`` and ``robot`` is set.
    """

    options: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        unknown = sorted(set(self.options) - set(RUN_OPTIONS))
        if unknown:
            raise RosError(
                f"unknown run option(s) {unknown} in the description; known: {list(RUN_OPTIONS)}"
            )
        full = {**defaults(), **self.options}
        if (full["scenario"] is None) == (full["robot"] is None):
            raise RosError(
                "the description needs exactly one of scenario (a name from `flexjoint "
                f"scenarios`) and robot (an arm); got scenario={full['scenario']!r}, "
                f"robot={full['robot']!r}"
            )
        object.__setattr__(self, "options", full)

    @classmethod
    def from_args(cls, args: argparse.Namespace) -> RunDescription:
        """The run options of parsed arguments; ``args.description`` (a file) is merged under them.

        Options given on the command line (other than their defaults) win over the file's.

        Raises
        ------
        RosError
            Both a file and ``--scenario`` / ``--robot``, or neither.
        """
        given = {k: getattr(args, k) for k in RUN_OPTIONS}
        path = getattr(args, "description", None)
        if path is None:
            if given["scenario"] is None and given["robot"] is None:
                raise RosError("give --scenario, --robot or --description FILE.json")
            return cls(given)
        if given["scenario"] is not None or given["robot"] is not None:
            raise RosError("give --description FILE.json or --scenario / --robot, not both")
        base = cls.load(path).options
        changed = {k: v for k, v in given.items() if v != defaults()[k]}
        return cls({**base, **changed})

    @classmethod
    def load(cls, path: str | Path) -> RunDescription:
        """A description from a JSON file of run options (``{"scenario": "iris-known"}``)."""
        p = Path(path)
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
        except OSError as exc:
            raise RosError(f"cannot read the description {str(p)!r}: {exc.strerror}") from None
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise RosError(f"the description {str(p)!r} is not JSON: {exc}") from None
        if not isinstance(data, dict):
            raise RosError(f"the description {str(p)!r} must be a JSON object of run options")
        return cls(data)

    def save(self, path: str | Path) -> Path:
        """Write the description as JSON (atomically); returns the path."""
        return write_text(path, json.dumps(dict(self.options), indent=2) + "\n")

    def parameters(self) -> dict[str, Any]:
        """The scalar options as ROS parameter values (None as "" or 0: :data:`PARAMETER_TYPES`).

        List-valued options (``package_dirs``) are not parameters: they come from
        the command line or the file.
        """
        return {
            k: PARAMETER_TYPES[k]() if v is None else v
            for k, v in self.options.items()
            if not isinstance(v, (list, tuple))
        }

    def with_parameters(self, values: Mapping[str, Any]) -> RunDescription:
        """These options with ROS parameter ``values`` applied ("" or 0: the default None)."""
        unset = {k for k, v in defaults().items() if v is None}
        changed = {k: (None if k in unset and v in ("", 0) else v) for k, v in values.items()}
        return RunDescription({**self.options, **changed})

    def build(self) -> Built:
        """Plant, controller and start of these options (what ``flexjoint simulate`` runs)."""
        return built_from_args(argparse.Namespace(**self.options))


__all__ = ["PARAMETER_TYPES", "RunDescription", "defaults"]

"""The options that choose and build a run: ``--scenario`` or ``--robot`` and their settings.

``flexjoint simulate``, ``flexjoint ros-sim`` and ``flexjoint ros-control`` take
the same options (:func:`add_run_arguments`) and build the same objects from
them (:func:`built_from_args`), so a ROS node runs exactly what ``simulate``
would; :data:`RUN_OPTIONS` names the options that describe a run (the ROS
nodes record them as their description).
"""

from __future__ import annotations

import argparse
from typing import Any

from flexjoint.plant.integrators import INTEGRATORS
from flexjoint.scenarios.arm_options import add_arm_arguments, arm_from_args
from flexjoint.scenarios.base import Built


def add_run_arguments(parser: argparse.ArgumentParser, *, required: bool = True) -> None:
    """Add ``--scenario`` / ``--robot`` (one of them), the integrator, backend and arm options.

    ``required=False`` lets a command take the run from elsewhere (a description file).
    """
    which = parser.add_mutually_exclusive_group(required=required)
    which.add_argument("--scenario", help="a name from `flexjoint scenarios`")
    which.add_argument(
        "--robot", help="an example-robot-data name or a URDF path: any arm on a surface"
    )
    parser.add_argument("--duration", type=float, default=None, help="simulated time [s]")
    parser.add_argument(
        "--integrator",
        default="auto",
        choices=("auto", *INTEGRATORS),
        help="auto: chosen for the arm by accuracy per cost (docs/integrators.md)",
    )
    parser.add_argument(
        "--max-step",
        type=float,
        default=None,
        help="largest rk4/rk8 step [s] (default: chosen; rk4 alone: 1e-4 s)",
    )
    for name, default in (("rtol", 1e-9), ("atol", 1e-11)):
        parser.add_argument(
            f"--{name}",
            type=float,
            default=None,
            help=f"dopri5's / adaptive's {name} (default {default:g}; auto's fallback 1e-10/1e-12)",
        )
    parser.add_argument(
        "--backend",
        default="auto",
        choices=("auto", "native", "python"),
        help="compiled kernels where they apply (auto), always (native), or the Python path",
    )
    parser.add_argument(
        "--derivatives",
        choices=("difference", "model", "model-backward"),
        default=None,
        help="how the torque stage gets tau_sd', tau_sd'' (default: difference)",
    )
    parser.add_argument(
        "--order", type=int, choices=(5, 9), default=None, help="IRIS reference polynomial order"
    )
    parser.add_argument(
        "--estimator",
        choices=("none", "kalman", "savgol"),
        default=None,
        help="scenarios with sensors: the estimation stage (default: the scenario's; "
        "docs/estimation.md)",
    )
    parser.add_argument(
        "--base-parameters",
        action="store_true",
        help="adaptive IRIS scenarios: adapt the identifiable base parameters only",
    )
    add_arm_arguments(parser)


class _RecordingParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` that keeps every action added to it or to its groups."""

    def __init__(self) -> None:
        self.recorded: list[argparse.Action] = []
        self._built = False  # argparse adds its own groups while it is built
        super().__init__(add_help=False)
        self._built = True

    def add_argument(self, *args: Any, **kwargs: Any) -> argparse.Action:  # noqa: D102
        action = super().add_argument(*args, **kwargs)
        self.recorded.append(action)
        return action

    def add_argument_group(self, *args: Any, **kwargs: Any) -> Any:  # noqa: D102
        group = super().add_argument_group(*args, **kwargs)
        return _RecordingGroup(group, self.recorded) if self._built else group

    def add_mutually_exclusive_group(self, **kwargs: Any) -> Any:  # noqa: D102
        return _RecordingGroup(super().add_mutually_exclusive_group(**kwargs), self.recorded)


class _RecordingGroup:
    """An argument group whose ``add_argument`` also records the action."""

    def __init__(self, group: Any, recorded: list[argparse.Action]) -> None:
        self.group, self.recorded = group, recorded

    def add_argument(self, *args: Any, **kwargs: Any) -> argparse.Action:
        """The group's ``add_argument``, recorded."""
        action = self.group.add_argument(*args, **kwargs)
        self.recorded.append(action)
        return action


def run_option_types() -> dict[str, type]:
    """Every run option (argparse ``dest``) and the type of its value (str, int, float, bool).

    Read from :func:`add_run_arguments`, so an option added there is a run option
    everywhere (the ROS nodes' descriptions and parameters too).
    """
    parser = _RecordingParser()
    add_run_arguments(parser, required=False)
    types: dict[str, type] = {}
    for action in parser.recorded:
        if action.type in (int, float):
            types[action.dest] = action.type
        elif isinstance(action.default, (bool, int, float)):
            types[action.dest] = type(action.default)
        else:
            types[action.dest] = str
    return types


RUN_OPTIONS: tuple[str, ...] = tuple(run_option_types())


def run_tolerances(args: Any) -> dict[str, Any]:
    """``--rtol`` / ``--atol`` as given (None: the integrator's own), as ``simulate`` keywords."""
    return {k: getattr(args, k) for k in ("rtol", "atol") if getattr(args, k, None) is not None}


def built_from_args(args: argparse.Namespace) -> Built:
    """The plant, controller and start of the parsed run options (see :func:`add_run_arguments`).

    Raises
    ------
    FlexJointError
        A bad name or value, before anything runs (the command's exit status 2).
    """
    if args.robot is not None or args.drives is not None or args.repair_inertia:
        return arm_from_args(args)  # the arm options without --robot: its error
    from flexjoint.scenarios import build

    options: dict[str, Any] = {}
    if args.derivatives is not None:
        options["derivatives"] = args.derivatives
    if args.order is not None:
        options["order"] = args.order
    if args.estimator is not None:
        options["estimator"] = args.estimator
    if args.base_parameters:
        options["base"] = True
    if args.backend != "auto":
        options["backend"] = args.backend
    return build(args.scenario, args.duration, **options)


__all__ = [
    "RUN_OPTIONS",
    "add_run_arguments",
    "built_from_args",
    "run_option_types",
    "run_tolerances",
]

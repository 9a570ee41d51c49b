"""The stage names of the previous release, kept importable for one release with a warning."""

from __future__ import annotations

import warnings


def renamed(module: str, table: dict[str, type], name: str) -> type:
    """The class that replaces ``name`` in ``module`` (a DeprecationWarning says so).

    For a module's ``__getattr__``; ``table`` maps old names to the new classes.

    Raises
    ------
    AttributeError
        ``name`` is neither an old name nor an attribute of ``module``.
    """
    if name not in table:
        raise AttributeError(f"module {module!r} has no attribute {name!r}")
    new = table[name]
    warnings.warn(
        f"{name} is now {new.__name__} (flexjoint.controllers); the old name goes "
        "in the next release",
        DeprecationWarning,
        stacklevel=3,
    )
    return new


__all__ = ["renamed"]

"""A griffe extension: the docstrings' Sphinx roles become links of the API reference.

flexjoint's docstrings cross-reference in Sphinx's words (``:class:`~flexjoint.x.Y```,
``:func:`two_stage```, ``:mod:`.robot```, ``:data:``, ``:meth:``, ``:attr:``), and
document module constants with ``#:`` comments above them. mkdocstrings speaks
neither, so this extension (``mkdocs.yml``: ``extensions:`` of the python handler)
rewrites every docstring once the package is loaded:

* a ``#:`` comment block above an attribute that has no docstring becomes its docstring;
* a role becomes an autorefs link, ``[`Y`][flexjoint.x.Y]``, to the object's canonical
  path (re-exports followed), resolved as Sphinx would: a dotted path from the package,
  else the name in the scopes around the docstring (the object, its class, its module,
  the packages above), else, for ``.name``, the one object whose path ends so;
* a role that names something outside flexjoint (``pin.Model``, ``DeprecationWarning``,
  ``ast``) stays code text; one that names nothing is a warning, which
  ``mkdocs build --strict`` turns into an error.

A resolved object that the reference does not render (no docstring, a private name)
is linked through the closest object around it that is rendered (its class, its module).
"""

from __future__ import annotations

import builtins
import importlib.util
import re
from collections.abc import Iterator
from typing import Any

import griffe

#: ``:role:`body``` (optionally ``:py:role:``); the body is ``target``, ``~target``,
#: ``!target`` or ``title <target>``.
ROLE = re.compile(r":(?:py:)?(class|func|mod|data|meth|attr|exc|obj|const):`([^`]+)`")

#: Roles that Sphinx shows with ``()`` after the name.
CALLABLE_ROLES = frozenset({"func", "meth"})

_logger = griffe.get_logger("flexjoint.docs.roles")


class External(Exception):
    """A name that resolves to an object outside the package."""


def _target(obj: griffe.Object | griffe.Alias) -> griffe.Object:
    """The object behind ``obj`` (aliases followed), or :class:`External`."""
    if not obj.is_alias:
        return obj  # type: ignore[return-value]
    try:
        return obj.final_target  # type: ignore[union-attr]
    except (griffe.AliasResolutionError, griffe.CyclicAliasError):
        raise External(obj.target_path) from None  # type: ignore[union-attr]


def _walk(obj: griffe.Object | griffe.Alias, parts: list[str]) -> griffe.Object | None:
    """``obj.parts[0].parts[1]...`` with aliases followed; None where a part is missing."""
    here = _target(obj)
    for part in parts:
        members = here.all_members if here.is_class else here.members
        if part not in members:
            return None
        here = _target(members[part])
    return here


def _scopes(obj: griffe.Object) -> Iterator[griffe.Object]:
    """The object, then each object around it, up to the package."""
    here: griffe.Object | None = obj
    while here is not None:
        yield here
        here = here.parent


def _root(obj: griffe.Object) -> griffe.Object:
    return list(_scopes(obj))[-1]


def _objects(obj: griffe.Object) -> Iterator[griffe.Object]:
    """``obj`` and every object defined inside it (aliases left out)."""
    yield obj
    for member in obj.members.values():
        if not member.is_alias:
            yield from _objects(member)  # type: ignore[arg-type]


_BY_NAME: dict[int, dict[str, list[griffe.Object]]] = {}


def _named(root: griffe.Object, name: str) -> list[griffe.Object]:
    """Every object of the package ``root`` called ``name`` (indexed once per package)."""
    if id(root) not in _BY_NAME:
        index: dict[str, list[griffe.Object]] = {}
        for obj in _objects(root):
            index.setdefault(obj.name, []).append(obj)
        _BY_NAME[id(root)] = index
    return _BY_NAME[id(root)].get(name, [])


def resolve(where: griffe.Object, name: str, role: str = "obj") -> griffe.Object | None:
    """The object that ``name`` (a role's target) names in a docstring of ``where``.

    Parameters
    ----------
    where : griffe.Object
        The object whose docstring holds the role.
    name : str
        The target, without ``~`` or ``!``: ``flexjoint.x.Y``, ``Y.method``, ``.robot``.
    role : str
        The role (``class``, ``mod``, ...): of the objects the scopes give that name, the
        first of the role's kind (a module for ``mod``, anything else for the others)
        wins, as in Sphinx, where ``:func:`two_stage``` is not the module ``two_stage``.

    Returns
    -------
    griffe.Object or None
        The object (aliases followed), or None when nothing in the package has that name.

    Raises
    ------
    External
        When the name is, or starts with, a name imported from outside the package, a
        builtin or an importable module.
    """
    relative = name.startswith(".")
    parts = name.lstrip(".").split(".")
    root = _root(where)
    if parts[0] == root.name and not relative:
        return _walk(root, parts[1:])
    found: list[griffe.Object] = []
    for scope in _scopes(where):
        members = scope.all_members if scope.is_class else scope.members
        if parts[0] in members:
            obj = _walk(members[parts[0]], parts[1:])
            if obj is not None:
                found.append(obj)
    if relative:
        suffix = "." + ".".join(parts)
        found += [o for o in _named(root, parts[-1]) if o.path.endswith(suffix) and o not in found]
    for obj in found:
        if obj.is_module == (role == "mod"):
            return obj
    if found:
        return found[0]
    if hasattr(builtins, parts[0]) or importlib.util.find_spec(parts[0]) is not None:
        raise External(name)
    return None


def is_rendered(obj: griffe.Object) -> bool:
    """True when the API reference renders ``obj`` (and so has an anchor for it).

    The pages render every module whose path has no private part, and in them every
    object with a public name and a docstring (see ``pages.py``); a class's
    ``__init__`` is merged into the class.
    """
    if obj.is_module:
        # flexjoint.data is the folder urdf/ (robot files), not code of the package
        inside = obj.filepath.resolve().is_relative_to(_root(obj).filepath.parent.resolve())  # type: ignore[union-attr]
        return inside and not any(p.startswith("_") for p in obj.path.split(".")[1:])
    parent = obj.parent
    if parent is None or not is_rendered(parent):
        return False
    if obj.name == "__init__" or re.match(r"_[^_]", obj.name) or not obj.has_docstring:
        return False
    return obj.is_public or not parent.is_module


def anchor(obj: griffe.Object) -> str:
    """The path of ``obj``, or of the closest object around it that the reference renders."""
    for scope in _scopes(obj):
        if is_rendered(scope):
            return scope.path
    return _root(obj).path


def rewrite(where: griffe.Object, text: str) -> str:
    """``text`` (a docstring of ``where``) with its roles made links or code text."""

    def replace(match: re.Match[str]) -> str:
        role, body = match.groups()
        titled = re.fullmatch(r"(.*?)\s*<([^<>]+)>", body, flags=re.S)
        if titled:
            title, name = titled.group(1), titled.group(2)
        else:
            title, name = None, body
        link = not name.startswith("!")
        name = name.lstrip("!")
        short = name.startswith("~")
        name = name.lstrip("~")
        if title is None:
            title = name.split(".")[-1] if short else name.lstrip(".")
            if role in CALLABLE_ROLES:
                title += "()"
        try:
            obj = resolve(where, name, role)
        except External:
            return f"`{title}`"
        if obj is None:
            _logger.warning(
                f"{where.relative_filepath}:{where.lineno}: {match.group(0)} in the docstring "
                f"of {where.path} names nothing in {_root(where).name}"
            )
            return f"`{title}`"
        return f"[`{title}`][{anchor(obj)}]" if link else f"`{title}`"

    return ROLE.sub(replace, text)


def comment_docstring(attr: griffe.Object) -> str | None:
    """The ``#:`` comment lines right above the attribute ``attr``, as its docstring."""
    if attr.lineno is None:
        return None
    lines = attr.lines_collection[attr.filepath]  # type: ignore[index]
    found: list[str] = []
    for line in reversed(lines[: attr.lineno - 1]):
        stripped = line.strip()
        if not stripped.startswith("#:"):
            break
        found.append(stripped[2:].strip())
    return "\n".join(reversed(found)) or None


class SphinxRoles(griffe.Extension):
    """The griffe extension: ``#:`` comments and Sphinx roles, rewritten (module docstring)."""

    def on_package(self, *, pkg: griffe.Module, loader: griffe.GriffeLoader, **kwargs: Any) -> None:
        """Rewrite every docstring of the package ``pkg`` once all of it is loaded."""
        objects = list(_objects(pkg))
        for obj in objects:
            if obj.is_attribute and obj.docstring is None:
                text = comment_docstring(obj)
                if text is not None:
                    obj.docstring = griffe.Docstring(
                        text,
                        lineno=obj.lineno,
                        parent=obj,
                        parser=loader.docstring_parser,
                        parser_options=loader.docstring_options,
                    )
        for obj in objects:
            # the private modules are not rendered: their roles are left as they are
            if obj.docstring is not None and is_rendered(obj.module):
                obj.docstring.value = rewrite(obj, obj.docstring.value)
                obj.docstring.__dict__.pop("parsed", None)  # parsed again from the new text

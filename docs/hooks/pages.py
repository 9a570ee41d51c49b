"""MkDocs hooks of the flexjoint site (``mkdocs.yml``: ``hooks:``): the generated pages.

* ``index.md`` is README.md and ``changelog.md`` is CHANGELOG.md, so that neither is
  kept twice;
* every ``api/<dotted name>.md`` that the nav names is generated from the code: one
  ``:::`` block of mkdocstrings per module of that package (its subpackages included,
  unless they have a page of their own), each listing the module's own public,
  documented members, so that a re-exported name is rendered once, where it is
  defined; a package's page opens with a table of the names it re-exports, linked to
  where they live;
* in every page, a code span that names a page of the site (```docs/signals.md```,
  as README and the pages write them) becomes a link to it, and one that names a
  module or an object of flexjoint (```flexjoint.plant.plant.Plant```) a link to its
  entry in the API reference.

The pages name no module by hand: a new module appears in its package's page, and a
new package needs a nav entry (``mkdocs build --strict`` fails on a package that has
no page).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path
from typing import Any

import griffe
from mkdocs.structure.files import File, Files

sys.path.insert(0, str(Path(__file__).parent))
from roles import External, anchor, is_rendered, resolve  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = "flexjoint"
API = "api/"

_logger = griffe.get_logger("flexjoint.docs.pages")
_loaded: dict[str, griffe.Module] = {}


def package() -> griffe.Module:
    """The package as mkdocstrings' python handler loaded it (``on_files`` loads it)."""
    return _loaded[PACKAGE]


def _load(config: Any) -> None:
    """Load the package through mkdocstrings' python handler, extensions and all.

    The pages are then written from the very objects that mkdocstrings renders, and
    the package is read once per build.
    """
    handler = config.plugins["mkdocstrings"].get_handler("python")
    loaded = handler.collect(PACKAGE, handler.get_options({}))
    assert isinstance(loaded, griffe.Module)
    _loaded[PACKAGE] = loaded


def _nav_pages(nav: Any) -> list[str]:
    """Every page path in the nav (a tree of lists, dicts and strings)."""
    if isinstance(nav, str):
        return [nav]
    if isinstance(nav, dict):
        return [p for value in nav.values() for p in _nav_pages(value)]
    if isinstance(nav, list):
        return [p for item in nav for p in _nav_pages(item)]
    return []


def _members(module: griffe.Module) -> list[str]:
    """The members that ``module`` defines and the reference renders (not its imports)."""
    return [
        name
        for name, member in module.members.items()
        if not member.is_alias and not member.is_module and is_rendered(member)  # type: ignore[arg-type]
    ]


def _block(module: griffe.Module, level: int) -> str:
    members = _members(module)
    return (
        f"::: {module.path}\n"
        f"    options:\n"
        f"      heading_level: {level}\n"
        f"      members: {members if members else 'false'}\n"
    )


def _summary(obj: griffe.Object) -> str:
    """The first line of the docstring of ``obj``, its roles made links, for a table cell."""
    if obj.docstring is None:
        return ""
    first = obj.docstring.value.strip().split("\n\n")[0]
    return " ".join(first.split()).replace("|", "\\|")


def _exports(module: griffe.Module) -> str:
    """A table of the names ``module`` re-exports (its ``__all__``), linked to their home."""
    rows = []
    names = [e if isinstance(e, str) else e.name for e in module.exports or []]
    for name in sorted(names, key=str.lower):
        member = module.members.get(name)
        if member is None or not member.is_alias:
            continue
        try:
            target = member.final_target  # type: ignore[union-attr]
        except griffe.AliasResolutionError:
            continue
        rows.append(f"| [`{name}`][{anchor(target)}] | {_summary(target)} |")
    if not rows:
        return ""
    head = f"The names of `{module.path}` (its `__all__`) and where each is documented:\n\n"
    return head + "| name | what it is |\n| --- | --- |\n" + "\n".join(rows) + "\n\n"


def api_page(dotted: str, own_pages: set[str]) -> str:
    """The Markdown of the API page of ``dotted`` (a module or a package)."""
    root = package()
    obj = root if dotted == PACKAGE else root[dotted.removeprefix(PACKAGE + ".")]
    # the title's anchor is the package's path: links to the package land here
    parts = [f"# `{dotted}` {{ #{dotted} }}\n\n", _block(obj, 2)]
    parts.append("      show_root_heading: false\n      show_root_toc_entry: false\n\n")
    parts.append(_exports(obj))

    def submodules(module: griffe.Module) -> list[griffe.Module]:
        found = []
        for member in sorted(module.modules.values(), key=lambda m: m.name):
            if member.path in own_pages or not is_rendered(member):
                continue
            if _is_package(member) and module.path == PACKAGE:
                continue  # a package below the top needs a page of its own (on_files)
            found.append(member)
            if _is_package(member):
                found.extend(submodules(member))
        return found

    for module in submodules(obj) if _is_package(obj) else []:
        parts.append(_block(module, 2) + "\n")
    return "".join(parts)


def _code_links(markdown: str, page_uri: str, pages: set[str]) -> str:
    """Code spans that name a page or an object of the API, outside fenced blocks, as links.

    ```docs/x.md``` (or ```docs/x.md#part```) links the page; ```flexjoint.x.y``` the
    object's entry in the API reference, when the reference renders one.
    """
    prefix = "../" * page_uri.count("/")

    def page(match: re.Match[str]) -> str:
        name, part = match.group(1), match.group(2) or ""
        if name not in pages:
            return match.group(0)
        return f"[`docs/{name}{part}`]({prefix}{name}{part})"

    def api(match: re.Match[str]) -> str:
        name = match.group(1)
        try:
            obj = resolve(package(), name)
        except External:
            return match.group(0)
        return match.group(0) if obj is None else f"[`{name}`][{anchor(obj)}]"

    pieces = re.split(r"(^\s*```.*?^\s*```)", markdown, flags=re.M | re.S)
    for i in range(0, len(pieces), 2):
        text = re.sub(r"`docs/([\w-]+\.md)(#[\w-]+)?`", page, pieces[i])
        pieces[i] = re.sub(rf"(?<!\[)`({PACKAGE}(?:\.\w+)+)`", api, text)
    return "".join(pieces)


def on_files(files: Files, config: Any, **kwargs: Any) -> Files:
    """Add the generated pages: the home page, the changelog, the API reference."""
    _load(config)
    for uri, source in (("index.md", "README.md"), ("changelog.md", "CHANGELOG.md")):
        text = (ROOT / source).read_text(encoding="utf-8")
        files.append(File.generated(config, uri, content=text))
    api = [p for p in _nav_pages(config["nav"]) if p.startswith(API)]
    own = {p.removeprefix(API).removesuffix(".md") for p in api}
    for page in sorted(api):
        dotted = page.removeprefix(API).removesuffix(".md")
        files.append(File.generated(config, page, content=api_page(dotted, own)))
    homeless = sorted(
        m.path
        for m in _all_packages(package())
        if m.path not in own and not any(m.path.startswith(p + ".") for p in own if p != PACKAGE)
    )
    if homeless:
        _logger.warning(f"packages with no page under {API} in the nav: {homeless}")
    return files


def _is_package(module: griffe.Module) -> bool:
    """True for a package with an ``__init__.py`` (not a folder of data files)."""
    return module.is_init_module


def _all_packages(module: griffe.Module) -> list[griffe.Module]:
    found = []
    for member in module.modules.values():
        if _is_package(member) and is_rendered(member):
            found.append(member)
            found.extend(_all_packages(member))
    return found


def on_page_markdown(markdown: str, page: Any, config: Any, files: Files, **kwargs: Any) -> str:
    """Link the code spans that name a page of the site."""
    pages = {f.src_uri for f in files.documentation_pages() if "/" not in f.src_uri}
    return _code_links(markdown, page.file.src_uri, pages)

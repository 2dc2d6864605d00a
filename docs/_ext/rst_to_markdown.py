"""A griffe extension for the docs build: the reStructuredText bits of docstrings in Markdown.

The docstrings are Google style, but cross-reference with Sphinx roles (``:func:`load_config```,
``:data:`~bento_gym.signals.SIGNALS```) and table spaces as reStructuredText simple tables
(``====  ====`` borders), both of which Markdown would print literally. This rewrites

* each role into an optional mkdocs-autorefs reference: a link where the target is documented,
  plain code where it is not (so an outside target such as ``time.perf_counter_ns`` never fails
  the strict build); targets that do not start with one of our packages are read relative to
  the module of the docstring, as Sphinx reads them;
* each simple table (a border, a header row, a border, rows, a border; a row whose first cell
  is blank continues the row above) into a Markdown table.
"""

from __future__ import annotations

import re
from typing import Any

from griffe import Extension, Module, Object

__all__ = ["RstToMarkdown", "rewrite", "tables"]

_BORDER = re.compile(r"^\s*=+(?: +=+)+\s*$")
_ROLE = re.compile(r":(?:py:)?(?:func|class|meth|mod|data|attr|exc|obj|const):`(~?)([^`]+)`")
_PACKAGES = ("bento_gym", "representations", "agents")


def _identifier(target: str, module: str) -> str:
    """The full dotted path of a role's ``target`` written in ``module``."""
    if target.startswith("."):  # relative to the module's package, e.g. ``.workloads``
        return f"{module.rpartition('.')[0]}{target}"
    if target.split(".")[0] in _PACKAGES:
        return target
    return f"{module}.{target}"


def rewrite(text: str, module: str) -> str:
    """Replace every Sphinx role in ``text`` (a docstring of ``module``) by an autoref."""

    def replace(match: re.Match[str]) -> str:
        short, target = match.group(1) == "~", match.group(2).strip()
        title = target.rsplit(".", 1)[-1] if short else target.lstrip(".")
        identifier = _identifier(target, module)
        return f'<autoref identifier="{identifier}" optional><code>{title}</code></autoref>'

    return _ROLE.sub(replace, text)


def _cells(line: str, starts: list[int]) -> list[str]:
    ends = [*starts[1:], len(line)]
    return [line[a:b].strip().replace("|", "\\|") for a, b in zip(starts, ends, strict=True)]


def _markdown_table(lines: list[str]) -> list[str]:
    """A simple table's lines (three borders included) as Markdown table lines."""
    starts = [m.start() for m in re.finditer(r"=+", lines[0])]
    borders = [i for i, line in enumerate(lines) if _BORDER.match(line)]
    rows: list[list[str]] = []
    for i, line in enumerate(lines):
        if i in borders or not line.strip():
            continue
        cells = _cells(line, starts)
        if rows and i > borders[1] and not cells[0]:  # continues the row above
            rows[-1] = [f"{a} {b}".strip() for a, b in zip(rows[-1], cells, strict=True)]
        else:
            rows.append(cells)
    indent = lines[0][: starts[0]]
    out = [f"{indent}| {' | '.join(row)} |" for row in rows]
    out.insert(1, f"{indent}|{'---|' * len(starts)}")
    return ["", *out, ""]


def tables(text: str) -> str:
    """Replace every reStructuredText simple table in ``text`` by a Markdown table."""
    lines = text.split("\n")
    out: list[str] = []
    i = 0
    while i < len(lines):
        borders = [j for j in range(i, len(lines)) if _BORDER.match(lines[j])][:3]
        if len(borders) < 3 or borders[0] != i:
            out.append(lines[i])
            i += 1
            continue
        out.extend(_markdown_table(lines[i : borders[2] + 1]))
        i = borders[2] + 1
    return "\n".join(out)


class RstToMarkdown(Extension):
    """Rewrites the roles and simple tables of every loaded docstring (see the module docstring)."""

    def on_object(self, *, obj: Object, **kwargs: Any) -> None:
        """Rewrite ``obj``'s own docstring."""
        if obj.docstring is not None:
            obj.docstring.value = tables(rewrite(obj.docstring.value, obj.module.path))

    def on_package(self, *, pkg: Module, **kwargs: Any) -> None:
        """Rewrite the top-level package's docstring (griffe sends it no ``on_object``)."""
        self.on_object(obj=pkg)

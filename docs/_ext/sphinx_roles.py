"""A griffe extension for the docs build: Sphinx roles in docstrings become cross-references.

The docstrings are Google style but cross-reference with Sphinx roles (``:func:`load_config```,
``:data:`~bento_gym.signals.SIGNALS```), which Markdown would print literally. This rewrites
each role into an optional mkdocs-autorefs reference: a link where the target is documented,
plain code where it is not (so an outside target such as ``time.perf_counter_ns`` never fails
the strict build). Targets that do not start with one of our packages are read relative to the
module of the docstring, as Sphinx reads them.
"""

from __future__ import annotations

import re
from typing import Any

from griffe import Extension, Object

__all__ = ["SphinxRoles"]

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


class SphinxRoles(Extension):
    """Rewrites the Sphinx roles of every loaded docstring (see the module docstring)."""

    def on_object(self, *, obj: Object, **kwargs: Any) -> None:
        """Rewrite ``obj``'s own docstring."""
        if obj.docstring is not None:
            obj.docstring.value = rewrite(obj.docstring.value, obj.module.path)

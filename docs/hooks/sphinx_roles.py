"""Griffe extension (mkdocs.yml, mkdocstrings' ``extensions``): Sphinx roles in docstrings as links.

The docstrings name other objects with Sphinx roles (``:class:`~cloth_envs.goals.Goal```,
``:func:`run_episode```, ``:mod:`cloth_envs.observations```), which Markdown would show as
``:class:`` and a code span. Once a package is loaded, each role becomes a code span that links
to the object's entry in the API pages when it has one (an optional autorefs cross-reference,
the name resolved in the docstring's scope), and stays plain code otherwise. ``~`` shows the
last component only, as in Sphinx.
"""

from __future__ import annotations

import html
import re
from typing import Any

import griffe

ROLE = re.compile(r":(?:class|func|meth|mod|data|attr|obj|exc|const):`(~?)([^`<>]+)`")


def resolve(obj: griffe.Object, target: str) -> str:
    """``target``'s full path, resolved in ``obj``'s scope (its first component); as written if unknown."""
    first, _, rest = target.lstrip(".").partition(".")
    try:
        base = obj.resolve(first)
    except (griffe.NameResolutionError, AttributeError, KeyError):
        return target.lstrip(".")
    return f"{base}.{rest}" if rest else base


def convert(text: str, obj: griffe.Object) -> str:
    def replace(match: re.Match) -> str:
        short, target = match.group(1), match.group(2)
        title = target.rpartition(".")[2] if short else target
        identifier = html.escape(resolve(obj, target), quote=True)
        return f'<autoref identifier="{identifier}" optional><code>{html.escape(title)}</code></autoref>'

    return ROLE.sub(replace, text)


class SphinxRoles(griffe.Extension):
    def on_package(self, *, pkg: griffe.Module, **kwargs: Any) -> None:
        stack: list[griffe.Object] = [pkg]
        while stack:
            obj = stack.pop()
            if obj.docstring is not None:
                obj.docstring.value = convert(obj.docstring.value, obj)
            stack.extend(member for member in obj.members.values() if not member.is_alias)

"""A griffe extension for mkdocstrings: Sphinx roles in docstrings become Markdown code.

The docstrings write ``:class:`~morphdev.run.Run``` and ``:meth:`Body.setpoint```; Markdown
has no roles, so each becomes inline code with Sphinx's rule for the text (``~a.b.C`` shows
``C``, ``a.b.C`` all of it), as docs/gen_reference.py does for the committed pages.
"""
from __future__ import annotations

import re
from typing import Any

import griffe

ROLE = re.compile(r":\w+:`(~?)([^`]+)`")


def without_roles(text: str) -> str:
    """``text`` with every ``:role:`target``` replaced by inline code."""
    return ROLE.sub(lambda m: f"`{m.group(2).split('.')[-1] if m.group(1) else m.group(2)}`", text)


class Roles(griffe.Extension):
    """Rewrites each loaded object's docstring once, before mkdocstrings parses it."""

    def on_instance(self, *, obj: griffe.Object, **kwargs: Any) -> None:  # noqa: ARG002 (griffe's signature)
        if obj.docstring is not None:
            obj.docstring.value = without_roles(obj.docstring.value)

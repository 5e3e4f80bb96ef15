"""Griffe extension: Sphinx cross-reference roles in docstrings read as code in the site.

The package's docstrings name other objects as ``:func:`name```, ``:class:`~path.Name```
(the Sphinx spelling, which IDEs and ``help()`` show as is); mkdocstrings would print the
role itself, so the role is dropped and the name kept as inline code.
"""

from __future__ import annotations

import re

import griffe

ROLE = re.compile(r":(?:py:)?(?:func|class|mod|meth|attr|data|exc|obj|const):`~?\.?([^`]+)`")


class SphinxRoles(griffe.Extension):
    """Rewrite ``:role:`target``` as ```target``` in every docstring griffe loads."""

    def on_instance(self, *, obj: griffe.Object, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = ROLE.sub(r"`\1`", obj.docstring.value)

"""Public names of a package imported on first use (PEP 562).

A package's ``__init__`` lists its public names and the modules that define them; nothing is
imported until a name is used, so ``import regen_suspension`` (and the CLI's start) does not
load CasADi or python-control, and a package ``__init__`` never closes an import circle.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping


def lazy_exports(
    package: str, exports: Mapping[str, str]
) -> tuple[Callable[[str], object], Callable[[], list[str]], list[str]]:
    """Module ``__getattr__``, ``__dir__`` and ``__all__`` of a package with lazy exports.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    exports : mapping of str to str
        Public name -> defining module relative to the package (``"linear.modes"``), with
        ``":attribute"`` appended where the module's own name differs from the public one.

    Returns
    -------
    getattr_, dir_ : callable
        The module-level ``__getattr__`` and ``__dir__`` (PEP 562).
    all_ : list of str
        The sorted public names, for ``__all__``.

    Notes
    -----
    A package ``__init__`` uses it as
    ``__getattr__, __dir__, __all__ = lazy_exports(__name__, {"natural_modes": "modes"})``.
    """

    def getattr_(name: str) -> object:
        if name not in exports:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module, _, attribute = exports[name].partition(":")
        value = getattr(importlib.import_module(f"{package}.{module}"), attribute or name)
        vars(sys.modules[package])[name] = value  # later look-ups skip getattr_
        return value

    def dir_() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(exports))

    return getattr_, dir_, sorted(exports)

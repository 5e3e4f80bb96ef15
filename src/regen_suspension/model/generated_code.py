"""Loading the generated CasADi code of a topology (number of units).

No SymPy work happens here. The generated module of a topology is taken from the package
(``regen_suspension.generated``) or, for topologies the package does not ship, from the user
cache that ``regen-suspension derive`` writes to (``$REGEN_SUSPENSION_CACHE``, default
``~/.cache/regen-suspension/generated``).
"""

from __future__ import annotations

import importlib
import importlib.util
import os
from functools import cache
from pathlib import Path
from types import ModuleType

import casadi as ca

from ..derivation.provenance import inputs_hash
from ..errors import InputError

CACHE_ENV = "REGEN_SUSPENSION_CACHE"


class TopologyNotGenerated(InputError, LookupError):
    """No (current) generated module exists for a vehicle's number of units."""


def cache_dir() -> Path:
    """Folder for generated topologies the package does not ship.

    Returns
    -------
    pathlib.Path
        ``$REGEN_SUSPENSION_CACHE`` when set (``CACHE_ENV``), else
        ``~/.cache/regen-suspension/generated``.
    """
    env = os.environ.get(CACHE_ENV)
    return Path(env) if env else Path.home() / ".cache" / "regen-suspension" / "generated"


@cache
def load_topology(n: int) -> ModuleType:
    """The generated module for ``n`` units (shipped, or made by ``regen-suspension derive``).

    Parameters
    ----------
    n : int
        Number of units N.

    Returns
    -------
    module
        The generated CasADi code of that topology.

    Raises
    ------
    TopologyNotGenerated
        No generated code for ``n`` units; the message says how to make it (an ``InputError``).
    """
    name = f"vehicle_n{n}"
    try:
        module = importlib.import_module(f"regen_suspension.generated.{name}")
    except ModuleNotFoundError:
        path = cache_dir() / f"{name}.py"
        if not path.exists():
            raise TopologyNotGenerated(
                f"no generated model for {n} suspension units; generate it with "
                f"`regen-suspension derive --vehicle FILE` (writes to {cache_dir()})"
            ) from None
        spec = importlib.util.spec_from_file_location(f"regen_suspension_cache.{name}", path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    if module.INPUTS_HASH != inputs_hash(n):
        raise TopologyNotGenerated(
            f"generated model {module.__file__} is stale (made by another version of the "
            f"derivation); regenerate it with `regen-suspension derive --vehicle FILE`"
        )
    return module


@cache
def generated_function(n: int, name: str) -> ca.Function:
    """A generated CasADi function of the topology with ``n`` units.

    Parameters
    ----------
    n : int
        Number of units N.
    name : str
        The function: "matrices", "state_space", "dynamics", "energy", ...

    Returns
    -------
    casadi.Function
        The function.

    Raises
    ------
    TopologyNotGenerated
        No generated code for ``n`` units.
    """
    return getattr(load_topology(n), name)()

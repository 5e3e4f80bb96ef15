"""Hash of the derivation inputs that determine the generated code (no SymPy import).

The runtime uses it to refuse a generated module made by another version of the derivation.
"""

from __future__ import annotations

import hashlib
from importlib import resources

from regen_suspension.vehicle.fields import FIELDS

# The sources whose text determines the generated code.
INPUT_MODULES = (
    "symbols.py",
    "newton.py",
    "equations.py",
    "linear.py",
    "ramp.py",
    "casadi_source.py",
    "codegen.py",
    "provenance.py",
)


def inputs_hash(n: int) -> str:
    """First 16 hex digits of SHA-256 over the unit count, the derivation sources and the
    field table's parameter rows (what the derivation reads of ``vehicle.fields``)."""
    digest = hashlib.sha256(f"units={n}\n".encode())
    package = resources.files(__package__)
    for name in INPUT_MODULES:
        digest.update(name.encode() + b"\0" + package.joinpath(name).read_bytes())
    rows = [(f.table, f.parameter, f.meaning, f.unit) for f in FIELDS if f.parameter]
    digest.update(repr(rows).encode())
    return digest.hexdigest()[:16]

"""Hash of the derivation sources that determine the generated code (no SymPy import).

The runtime uses it to refuse a generated module made by another version of the derivation.
"""

from __future__ import annotations

import hashlib
from importlib import resources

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
    """First 16 hex digits of SHA-256 over the unit count and the derivation sources."""
    digest = hashlib.sha256(f"units={n}\n".encode())
    package = resources.files(__package__)
    for name in INPUT_MODULES:
        digest.update(name.encode() + b"\0" + package.joinpath(name).read_bytes())
    return digest.hexdigest()[:16]

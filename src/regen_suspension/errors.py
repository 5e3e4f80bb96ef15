"""Error types: what a user can fix (bad input) versus everything else (bugs)."""

from __future__ import annotations


class InputError(ValueError):
    """Bad user input (a vehicle file, an option, a request the model cannot answer)."""

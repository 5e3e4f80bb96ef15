"""Error types: what a user can fix (bad input) versus everything else (bugs)."""

from __future__ import annotations


class InputError(ValueError):
    """Bad user input (a vehicle file, an option, a request the model cannot answer)."""


class IllConditionedError(InputError):
    """A result failed its self-check: its residual exceeds the documented tolerance
    (docs/model.md, "Self-checks"), so the input is too ill-conditioned for a trustworthy
    number. The message names the computation, the residual and the tolerance."""

"""Error types: what the command line reports as bad input (exit status 2, no traceback)."""


class InputError(ValueError):
    """Bad input from the user (a file, key, option or value): the message says which and why.

    The command line turns it into exit status 2 with the message; any other exception is a
    bug. (A ValueError, so callers that catch ValueError keep working.)
    """


class IllConditionedError(InputError):
    """A result failed its self-check: its residual exceeds the documented tolerance
    (docs/model.md, "Self-checks"), so the input is too ill-conditioned for a trustworthy
    number. The message names the computation, the residual and the tolerance."""

"""Command-line interface: ``regen-suspension COMMAND ...``.

Each command lives in its own module here with a ``register(subparsers)`` function; the
commands and their one-line summaries are listed in ``commands.SUMMARIES`` (in help order).
Only the module of the command being run is imported.

Exit status: 0 success; 2 an error the user can fix (``errors.InputError``: bad vehicle or sweep
files, bad options, missing topologies, requests too large or too ill-conditioned to compute;
and files that cannot be read or written), printed on stderr without a traceback; 70
(``EX_SOFTWARE``) any other exception, which is a bug: one "internal error, please report" line,
and the traceback with ``--debug``; 130 interrupted. Numerical
warnings (overflow, invalid value) are errors: a command never prints numbers computed past one.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback
import warnings

from ..errors import InputError, ill_conditioned
from ..version import __version__
from .commands import SUMMARIES

EXIT_INPUT = 2
EXIT_INTERNAL = 70  # sysexits.h EX_SOFTWARE
EXIT_INTERRUPTED = 130
HELP = "print the full traceback of an internal error"

COMMANDS = tuple(SUMMARIES)


def _named_command(argv: list[str]) -> str | None:
    """The command an argument list runs: its first word that is not an option (the top-level
    options take no values), if that is a command."""
    word = next((arg for arg in argv if not arg.startswith("-")), None)
    return word if word in SUMMARIES else None


def build_parser(
    argv: list[str] | None = None, *, every_command: bool = False
) -> argparse.ArgumentParser:
    """The parser for ``argv`` (default ``sys.argv[1:]``): every command by its summary, and
    the full options of the command ``argv`` names, whose module (and with it the runtime it
    needs) is the only one imported, so that ``--version`` and ``--help`` start fast.
    ``every_command``: the full options of all commands (for documentation)."""
    named = _named_command(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(
        prog="regen-suspension",
        description="Full-vehicle model of electromagnetic energy-harvesting suspensions.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    parser.add_argument(
        "--debug",
        action="store_true",
        help=HELP,
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, summary in SUMMARIES.items():
        if every_command or name == named:
            importlib.import_module(f"{__name__}.{name.replace('-', '_')}").register(sub)
            command = sub.choices[name]  # --debug is also accepted after COMMAND
            command.add_argument(
                "--debug", action="store_true", default=argparse.SUPPRESS, help=HELP
            )
        else:
            sub.add_parser(name, help=summary)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; returns the exit status (also for --help and option errors, which
    argparse reports on stderr with status 2)."""
    try:
        parser = build_parser(argv)
    except KeyboardInterrupt:  # while importing the command's runtime
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    try:
        args = parser.parse_args(argv)
    except SystemExit as done:
        return done.code if isinstance(done.code, int) else EXIT_INPUT
    prefix = f"regen-suspension {args.command}"
    try:
        with warnings.catch_warnings():
            # NumPy/SciPy overflow and invalid-value warnings mean the numbers are not to be
            # trusted: stop there (reported as ill-conditioned input below).
            warnings.simplefilter("error", RuntimeWarning)
            return int(args.run(args) or 0)
    except BrokenPipeError:  # output piped into e.g. `head`
        return 0
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (InputError, OSError, MemoryError) as err:
        message = str(err) or type(err).__name__
        if isinstance(err, MemoryError):
            message = "out of memory; make the request smaller"
        print(f"{prefix}: error: {message}", file=sys.stderr)
        return EXIT_INPUT
    except (RuntimeWarning, FloatingPointError, OverflowError) as err:  # float range left
        print(f"{prefix}: error: {ill_conditioned('the computation', err)}", file=sys.stderr)
        if args.debug:
            traceback.print_exc()
        return EXIT_INPUT
    except Exception as err:  # everything else is a bug in this package
        first = next((line for line in str(err).splitlines() if line.strip()), "")
        print(
            f"{prefix}: internal error, please report: {type(err).__name__}: {first}",
            file=sys.stderr,
        )
        if args.debug:
            traceback.print_exc()
        else:
            print(
                f"run `regen-suspension --debug {args.command} ...` for the traceback",
                file=sys.stderr,
            )
        return EXIT_INTERNAL

"""Command-line interface: ``regen-suspension COMMAND ...``.

Each command lives in its own module here with a ``register(subparsers)`` function; the module
names are listed in ``COMMANDS`` (in help order).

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

EXIT_INPUT = 2
EXIT_INTERNAL = 70  # sysexits.h EX_SOFTWARE
EXIT_INTERRUPTED = 130
HELP = "print the full traceback of an internal error"

COMMANDS = (
    "derive",
    "matrices",
    "static",
    "modes",
    "harmonic",
    "random-road",
    "road-spectrum",
    "bode",
    "lqr",
    "semi-active",
    "simulate",
    "drive",
    "paper",
    "sweep",
    "optimize",
    "export-c",
    "export-fmu",
    "bench",
)


def build_parser() -> argparse.ArgumentParser:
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
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name.replace('-', '_')}").register(sub)
    for command in sub.choices.values():  # also accepted after COMMAND
        command.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=HELP)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; returns the exit status (also for --help and option errors, which
    argparse reports on stderr with status 2)."""
    parser = build_parser()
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

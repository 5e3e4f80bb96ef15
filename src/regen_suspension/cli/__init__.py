"""Command-line interface: ``regen-suspension COMMAND ...``.

Each command lives in its own module here with a ``register(subparsers)`` function; the module
names are listed in ``COMMANDS`` (in help order). Errors a user can fix (bad vehicle files, bad
options, missing topologies) are printed on stderr without a traceback and exit with status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .. import __version__
from ..model import TopologyNotGenerated
from ..vehicle import VehicleFileError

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
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name.replace('-', '_')}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except BrokenPipeError:  # output piped into e.g. `head`
        return 0
    except (VehicleFileError, TopologyNotGenerated, ValueError, OSError) as err:
        print(f"regen-suspension {args.command}: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130

"""``regen-suspension derive``: derive and generate the model code for a vehicle's topology."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..model import cache_dir
from .commands import SUMMARIES
from .common import add_vehicle_option, vehicle_from


def register(sub) -> None:
    p = sub.add_parser(
        "derive",
        help=SUMMARIES["derive"],
        description="Derive M, C, K, road matrices, energy terms and the RL-circuit model for "
        "the vehicle's number of units with SymPy, and write the generated CasADi module.",
    )
    add_vehicle_option(p)
    p.add_argument(
        "--out",
        metavar="DIR",
        type=Path,
        help=f"output folder (default: the user cache the runtime reads, {cache_dir()})",
    )
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    vehicle = vehicle_from(args)
    from ..derivation.codegen import write_topology

    path = write_topology(vehicle.n_units, args.out or cache_dir())
    print(f"wrote {path} ({vehicle.n_units} units, vehicle {vehicle.name!r})")
    return 0

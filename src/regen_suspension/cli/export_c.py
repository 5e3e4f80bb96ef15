"""``regen-suspension export-c``: C source and header of the generated model functions."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..export.c_code import export_c, file_names
from ..output_files import check_output_folder
from .commands import SUMMARIES
from .common import add_force_option, add_vehicle_option, vehicle_from


def register(sub) -> None:
    p = sub.add_parser(
        "export-c",
        help=SUMMARIES["export-c"],
        description="Write C99 source and header of every generated function of the vehicle's "
        "topology (matrices, state_space, dynamics, energy, circuit_state_space, "
        "circuit_energy), the vehicle's parameter vector as a C header, an example program "
        "and a README on calling them.",
    )
    add_vehicle_option(p)
    p.add_argument("--out", metavar="DIR", type=Path, required=True, help="output folder")
    add_force_option(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    vehicle = vehicle_from(args)
    check_output_folder(args.out, file_names(vehicle.n_units), force=args.force)
    for path in export_c(vehicle, args.out):
        print(f"wrote {path}")
    return 0

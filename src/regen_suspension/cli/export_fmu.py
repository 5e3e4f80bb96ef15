"""``regen-suspension export-fmu``: the vehicle as an FMI 3.0 Model Exchange FMU."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import InputError
from ..export.fmu import MODELS, FmuExportError, export_fmu
from ..output_files import check_output_file
from .commands import SUMMARIES
from .common import add_force_option, add_vehicle_option, vehicle_from


def register(sub) -> None:
    p = sub.add_parser(
        "export-fmu",
        help=SUMMARIES["export-fmu"],
        description="Write the vehicle as an FMI 3.0 Model Exchange FMU (CasADi DaeBuilder) with "
        "its C sources and a compiled Linux x86_64 binary: inputs h_l [m] and h_dot_l [m/s], "
        "states heave, roll, pitch, z_l and their rates (and coil currents for a vehicle with "
        "inductances), outputs heave_acc, travel_l, tire_load_l, harvested_power_l, and every "
        "vehicle parameter as a tunable parameter. Needs gcc.",
    )
    add_vehicle_option(p)
    p.add_argument(
        "--model",
        choices=MODELS,
        default="linear",
        help="dynamics the FMU integrates (default linear; nonlinear once the derivation has it)",
    )
    p.add_argument("--out", metavar="FILE.fmu", type=Path, required=True, help="FMU to write")
    add_force_option(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if args.out.suffix != ".fmu":
        raise InputError(f"--out must name a .fmu file, got {args.out}")
    check_output_file(args.out, force=args.force)
    vehicle = vehicle_from(args)
    try:
        path = export_fmu(vehicle, args.out, args.model)
    except FmuExportError as err:
        print(f"regen-suspension export-fmu: error: {err}", file=sys.stderr)
        return 2
    print(f"wrote {path}")
    return 0

"""``regen-suspension matrices``: the numeric M, C, K and road matrices of a vehicle."""

from __future__ import annotations

import argparse

import numpy as np

from ..model import VehicleModel
from .commands import SUMMARIES
from .common import add_vehicle_option, print_json, vehicle_from


def register(sub) -> None:
    p = sub.add_parser(
        "matrices",
        help=SUMMARIES["matrices"],
        description="M q'' + C q' + K q = K_road h + C_road h', q = [heave, roll, pitch, "
        "unsprung_1..N] in m and rad.",
    )
    add_vehicle_option(p)
    p.add_argument("--json", action="store_true", help="one JSON object (dofs, M, C, K, ...)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    model = VehicleModel(vehicle_from(args))
    m = model.matrices
    data = {"dofs": list(model.dofs), "M": m.M, "C": m.C, "K": m.K}
    data |= {"K_road": m.K_road, "C_road": m.C_road}
    if args.json:
        print_json(data)
        return 0
    with np.printoptions(precision=6, suppress=False, linewidth=160):
        print("dofs:", ", ".join(model.dofs))
        for name in ("M", "C", "K", "K_road", "C_road"):
            print(f"{name} =\n{data[name]}")
    return 0

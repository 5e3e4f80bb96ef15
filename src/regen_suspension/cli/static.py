"""``regen-suspension static``: the static equilibrium under gravity.

Contract (other tools read it): ``--json`` prints ``tire_load_n`` (static tire load per unit,
N), ``spring_compression_m`` (static compression of each suspension spring from its unloaded
length, at the wheel), ``q_static`` (per DOF, in the ``dofs`` order of ``matrices``), ``dofs``,
plus ``gravity_m_s2`` and ``total_weight_n``.
"""

from __future__ import annotations

import argparse

from ..full_vehicle.static import checked_static_state
from ..model import VehicleModel
from .commands import SUMMARIES
from .common import add_gravity_option, add_vehicle_option, print_json, vehicle_from


def register(sub) -> None:
    p = sub.add_parser(
        "static",
        help=SUMMARIES["static"],
        description="Solve K q_static = weight for the vehicle at rest on an even road (q from "
        "the unloaded state); refuses a vehicle whose tires or springs would be in tension.",
    )
    add_vehicle_option(p)
    add_gravity_option(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    vehicle = vehicle_from(args)
    model = VehicleModel(vehicle, args.gravity)
    state = checked_static_state(model)
    weight = (vehicle.body.mass + sum(u.unsprung_mass for u in vehicle.units)) * model.gravity
    if args.json:
        print_json(
            {
                "vehicle": vehicle.name,
                "gravity_m_s2": model.gravity,
                "dofs": list(model.dofs),
                "q_static": state.q,
                "tire_load_n": state.tire_load,
                "spring_compression_m": state.spring_compression,
                "total_weight_n": weight,
            }
        )
        return 0
    print(f"{vehicle.name}: static equilibrium under g = {model.gravity:g} m/s^2")
    print(f"{'unit':>4}  {'name':<16} {'tire load (N)':>14}  {'spring compression (m)':>22}")
    for i, u in enumerate(vehicle.units):
        load, comp = state.tire_load[i], state.spring_compression[i]
        print(f"{i + 1:>4}  {u.name[:16]:<16} {load:14.6g}  {comp:22.6g}")
    print(f"tire loads sum to {state.total_load:.6g} N (total weight {weight:.6g} N)")
    units = {"heave": "m", "roll": "rad", "pitch": "rad"}
    print(
        "q_static: "
        + ", ".join(
            f"{d} {v:.6g} {units.get(d, 'm')}" for d, v in zip(model.dofs, state.q, strict=True)
        )
    )
    return 0

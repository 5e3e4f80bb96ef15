"""``regen-suspension harmonic``: mean powers per unit in the steady state on a sinusoidal road."""

from __future__ import annotations

import argparse

from ..full_vehicle.static import static_state
from ..full_vehicle.validity import harmonic_min_tire_load, harmonic_warnings
from ..linear.harmonic import sinusoid, tire_load_amplitude
from ..model import VehicleModel
from .commands import SUMMARIES
from .common import (
    ROAD_AMPLITUDE,
    SPEED,
    SPEED_HELP,
    WAVENUMBER,
    add_damping_scale_option,
    add_vehicle_option,
    print_json,
    unit_list,
    vehicle_from,
)

# JSON key, table heading: the per-unit mean powers [W] of the contract, in table order.
COLUMNS = (
    ("input_power_w", "input"),
    ("tire_dissipation_w", "tire diss."),
    ("road_power_w", "road"),
    ("tire_loss_w", "tire loss"),
    ("harvester_dissipation_w", "harvester"),
    ("harvested_power_w", "harvested"),
    ("coil_loss_w", "coil loss"),
)


def register(sub) -> None:
    p = sub.add_parser(
        "harmonic",
        help=SUMMARIES["harmonic"],
        description="Steady state on the road h = H sin(beta x) at speed V (omega = beta V), "
        "met by the listed units, each delayed by its distance behind the front-most unit: "
        "h_l(t) = H sin(beta (V t - (x_front - x_l))). Mean powers per unit in W: input "
        "z_l' (k_l h_l + c_l h_l') and tire dissipation c_l z_l'^2 (paper split), road power "
        "h_l' x tire force and tire loss c_l (z_l' - h_l')^2 (physical split), harvester "
        "dissipation C_l (Z_l' - z_l')^2 and the part collected in the load. Vehicles whose "
        "harvesters all give an inductance use the RL-circuit model.",
    )
    add_vehicle_option(p)
    p.add_argument("--speed", type=SPEED, required=True, metavar="V", help=SPEED_HELP)
    p.add_argument(
        "--wavenumber",
        type=WAVENUMBER,
        default=1.0,
        metavar="BETA",
        help="road wavenumber beta [rad/m], 0 < beta <= 6283 (default 1, so omega = V numerically)",
    )
    p.add_argument(
        "--units",
        type=unit_list,
        metavar="LIST",
        help="1-based units that meet the road, e.g. 1,3 (default: all)",
    )
    p.add_argument(
        "--height",
        type=ROAD_AMPLITUDE,
        default=1.0,
        metavar="H",
        help="road amplitude H [m], 0 < H <= 100 (default 1)",
    )
    add_damping_scale_option(p)
    p.add_argument("--json", action="store_true", help="one JSON object, per-unit lists in SI")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    vehicle = vehicle_from(args).with_damping_scale(args.damping_scale)
    model = VehicleModel(vehicle)
    units = list(range(1, model.n_units + 1)) if args.units is None else args.units
    response = sinusoid(model, args.speed, args.wavenumber, units, args.height)
    powers = response.ledger
    result = {
        "vehicle": vehicle.name,
        "model": "rl-circuit" if response.current is not None else "damper",
        "speed_m_s": args.speed,
        "wavenumber_rad_m": args.wavenumber,
        "height_m": args.height,
        "damping_scale": args.damping_scale,
        "units": units,
        "unit_names": [u.name for u in vehicle.units],
        "omega_rad_s": float(powers.omega[0]),
        **{key: getattr(powers, key)[0] for key, _ in COLUMNS},
        "collection_ratio": float(powers.collection_ratio[0]),
        "residual_w": float(powers.residual_w[0]),
    }
    static = static_state(model)
    min_load = harmonic_min_tire_load(static, tire_load_amplitude(model, response)[0])
    result["static_tire_load_n"] = static.tire_load
    result["min_tire_load_n"] = min_load
    result["warnings"] = harmonic_warnings(model, min_load)
    if args.json:
        print_json(result)
        return 0
    _print_table(result)
    return 0


def _print_table(r: dict) -> None:
    print(
        f"{r['vehicle']}: h = {r['height_m']:g} m sin({r['wavenumber_rad_m']:g} rad/m x) at "
        f"V = {r['speed_m_s']:g} m/s, omega = {r['omega_rad_s']:.4g} rad/s, on units "
        f"{', '.join(map(str, r['units']))}; {r['model']} model, damping x {r['damping_scale']:g}"
    )
    width = max(len("total"), *(len(n) for n in r["unit_names"]))
    heads = "".join(f"  {head:>11}" for _, head in COLUMNS)
    print(f"{'unit':>4}  {'name':<{width}}{heads}   (mean powers, W)")
    rows = [(str(i), name) for i, name in enumerate(r["unit_names"], 1)]
    for i, (num, name) in enumerate(rows):
        cells = "".join(f"  {r[key][i]:11.4g}" for key, _ in COLUMNS)
        print(f"{num:>4}  {name:<{width}}{cells}")
    totals = "".join(f"  {sum(r[key]):11.4g}" for key, _ in COLUMNS)
    print(f"{'':>4}  {'total':<{width}}{totals}")
    print(
        f"collection ratio (harvested / input, paper split): {r['collection_ratio']:.4f}; "
        f"balance residual {r['residual_w']:.2g} W"
    )
    loads = ", ".join(f"{v:.4g}" for v in r["min_tire_load_n"])
    print(f"least tire load per unit (static - dynamic amplitude, N): {loads}")
    for warning in r["warnings"]:
        print(f"warning: {warning}")

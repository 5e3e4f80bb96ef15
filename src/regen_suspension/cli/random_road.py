"""``regen-suspension random-road``: stationary performance on an ISO 8608 random road."""

from __future__ import annotations

import argparse
import math

from ..full_vehicle.static import static_state
from ..full_vehicle.validity import NONLINEAR_ADVICE, model_warnings
from ..model import VehicleModel
from ..numerics.comfort import comfort_reaction
from ..random_road import random_road_response
from ..time_domain.storage import load_resistances, mean_store_power
from .commands import SUMMARIES
from .common import (
    add_damping_scale_option,
    add_road_options,
    add_vehicle_option,
    print_json,
    road_spec_from,
    vehicle_from,
)

# Lift-off probability above which the text report warns (the JSON always has it).
LIFT_OFF_NOTICE = 1e-3


def register(sub) -> None:
    p = sub.add_parser(
        "random-road",
        help=SUMMARIES["random-road"],
        description="Stationary random response from one Lyapunov solution: with waviness 2 "
        "the road velocity is white, one-sided PSD (2 pi n0)^2 G_d(n0) V. Mean harvested "
        "power and harvester dissipation per unit, mean road input power per wheel, RMS body "
        "accelerations, ISO 2631-1 Wk-weighted RMS heave acceleration, RMS suspension travel "
        "and dynamic tire load per unit (SI). Quantities with infinite variance on the ideal "
        "road are reported as unbounded (JSON null) with the reason. Any other waviness "
        "(--waviness) or a measured spectrum (--road-psd) enters through a fitted rational "
        "shaping filter whose PSD error is reported.",
    )
    add_vehicle_option(p)
    add_road_options(p)
    add_damping_scale_option(p)
    p.add_argument("--json", action="store_true", help="one JSON object, per-unit lists in SI")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    spec = road_spec_from(args)
    vehicle = vehicle_from(args).with_damping_scale(args.damping_scale)
    model = VehicleModel(vehicle)
    result = random_road_response(model, spec)
    data = {"vehicle": vehicle.name, "unit_names": [u.name for u in vehicle.units]}
    data |= {"damping_scale": args.damping_scale} | result.as_dict()
    data["comfort_reaction"] = comfort_reaction(result.ride["rms_weighted_acceleration_m_s2"])
    data["static_tire_load_n"] = static_state(model).tire_load
    data["warnings"] = model_warnings(model, linear=True, advice=NONLINEAR_ADVICE)
    if vehicle.electronics is not None:
        resistance = load_resistances(vehicle)
        data |= mean_store_power(vehicle.electronics, data["harvested_power_w"], resistance)
    if args.json:
        print_json(data)
        return 0
    _print_report(data)
    return 0


def _cell(value: float, scale: float = 1.0) -> str:
    return f"{value * scale:11.4g}" if math.isfinite(value) else f"{'unbounded':>11}"


def _quantity(value: float, unit: str) -> str:
    """'1.234 m/s^2', or 'unbounded' as in the table rows (never 'inf m/s^2')."""
    return f"{value:.4g} {unit}" if math.isfinite(value) else "unbounded"


def _print_report(d: dict) -> None:
    road = d["road"]
    if road["band_cycles_per_m"] is not None:
        band = "band {:g}..{:g} cycles/m".format(*road["band_cycles_per_m"])
    else:
        band = "white road velocity" if road["shaping_filter"] is None else "unbanded"
    delay = "with" if road["wheelbase_delay"] else "no"
    if road["road_psd"] is None:
        surface = f"ISO 8608 class {road['road_class']}, waviness {road['waviness']:g}"
    else:
        surface = f"measured spectrum {road['road_psd']['source']}"
    print(
        f"{d['vehicle']}: {surface} (G_d(n0) = {road['gd_n0_m3']:.4g} m^3) at "
        f"{road['speed_m_s']:g} m/s, {road['tracks']} tracks, {delay} wheelbase delay, {band}; "
        f"{d['harvester_model']} harvesters, damping x {d['damping_scale']:g}"
    )
    shaping = road["shaping_filter"]
    if shaping is not None:
        lo, hi = shaping["fit_band_cycles_per_m"]
        print(
            f"shaping filter: order {shaping['filter_order']}, fitted on {lo:.3g}-{hi:.3g} "
            f"cycles/m, largest PSD error {shaping['max_psd_error']:.2%}"
        )
        if shaping["warning"]:
            print(f"warning: {shaping['warning']}")
    columns = (
        ("harvested_power_w", "harvested W", 1.0),
        ("harvester_dissipation_w", "dissip. W", 1.0),
        ("input_power_w", "input W", 1.0),
        ("rms_suspension_travel_m", "travel mm", 1e3),
        ("rms_tire_load_n", "tire load N", 1.0),
    )
    width = max(len("total"), *(len(n) for n in d["unit_names"]))
    print(f"{'unit':>4}  {'name':<{width}}" + "".join(f"  {h:>11}" for _, h, _ in columns))
    for i, name in enumerate(d["unit_names"]):
        cells = "".join(f"  {_cell(d[k][i], s)}" for k, _, s in columns)
        print(f"{i + 1:>4}  {name:<{width}}{cells}")
    print(f"total harvested: {d['harvested_power_total_w']:.4g} W (mean, collected in the loads)")
    if "store_power_w" in d:
        print(
            f"into the store: {d['store_power_w']:.4g} W (mean; converter loss "
            f"{d['converter_loss_w']:.4g} W, electronics {d['electronics_power_w']:.4g} W)"
        )
    acc = d["rms_body_acceleration_m_s2"]
    print(
        f"RMS body acceleration: heave {_quantity(acc['heave'], 'm/s^2')}, roll "
        f"{_quantity(acc['roll'], 'rad/s^2')}, pitch {_quantity(acc['pitch'], 'rad/s^2')}"
    )
    print(
        "Wk-weighted RMS heave acceleration: "
        f"{_quantity(d['rms_weighted_acceleration_m_s2'], 'm/s^2')} "
        f"({d['comfort_reaction']}, ISO 2631-1 Annex C)"
    )
    rot = d["rms_weighted_rotational_acceleration_rad_s2"]
    print(
        "We-weighted RMS roll / pitch acceleration: "
        f"{_quantity(rot['roll'], 'rad/s^2')} / {_quantity(rot['pitch'], 'rad/s^2')}"
    )
    for key, why in d["unbounded"].items():
        print(f"unbounded {key}: {why}")
    for i, p in enumerate(d["lift_off_probability"]):
        if p is not None and p > LIFT_OFF_NOTICE:
            print(
                f"warning: unit {i + 1} ({d['unit_names'][i]}): the Gaussian dynamic tire load "
                f"exceeds the static load {p:.2%} of the time: the tire would leave the road "
                "then, outside the linear model's range"
            )
    for warning in d["warnings"]:
        print(f"warning: {warning}")

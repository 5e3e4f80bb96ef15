"""``regen-suspension random-road``: stationary performance on an ISO 8608 random road."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from .. import errors
from ..full_vehicle.static import static_state
from ..model import VehicleModel
from ..numerics.comfort import comfort_reaction
from ..random_road import TRACKS, RoadSpec, random_road_response
from ..roads.shaping import RoadSpectrum
from .commands import SUMMARIES
from .common import (
    SPEED,
    SPEED_HELP,
    WAVINESS,
    add_damping_scale_option,
    add_vehicle_option,
    print_json,
    vehicle_from,
)


def band_type(text: str) -> tuple[float, float]:
    """argparse type for 'LO,HI' (cycles/m), within errors.SPATIAL_FREQUENCY_RANGE."""
    try:
        band = tuple(float(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LO,HI in cycles/m, got {text!r}") from None
    try:
        return errors.spatial_band("", band)
    except errors.InputError as err:
        raise argparse.ArgumentTypeError(f"{err} (e.g. 0.011,2.83)") from None


def add_road_options(p: argparse.ArgumentParser) -> None:
    """--road-class or --road-psd, --waviness, --speed, --tracks, --wheelbase-delay, --band
    (shared with ``lqr``)."""
    spectrum = p.add_mutually_exclusive_group(required=True)
    spectrum.add_argument(
        "--road-class",
        metavar="C",
        help="ISO 8608 class A..H, any case (geometric-mean roughness G_d(n0), n0 = 0.1 cycles/m)",
    )
    spectrum.add_argument(
        "--road-psd",
        type=Path,
        metavar="FILE",
        help="a measured road spectrum instead of a class: CSV wavenumber_cycles_per_m,psd_m3 "
        "(as road-spectrum --out writes it) or road-spectrum's JSON; fitted by a shaping filter "
        "whose error the result reports",
    )
    p.add_argument(
        "--waviness",
        type=WAVINESS,
        default=2.0,
        metavar="W",
        help="ISO 8608 waviness w of the class's law G_d(n0) (n/n0)^-w, 1 < w <= 4 (default 2: "
        "white road velocity, exact; otherwise a fitted shaping filter, error reported; "
        "w >= 3 needs --band)",
    )
    p.add_argument("--speed", type=SPEED, required=True, metavar="V", help=SPEED_HELP)
    p.add_argument(
        "--tracks",
        choices=TRACKS,
        default="coherent",
        help="coherent: isotropic left/right coherence (default); identical: left = right; "
        "independent: each unit (or lateral line, with the delay) its own white road velocity "
        "(with --no-wheelbase-delay the body warps statically and travel and tire load are "
        "unbounded)",
    )
    p.add_argument(
        "--wheelbase-delay",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="rear units see the front road (x_front - x_l)/V later (Pade in state space; "
        "default); --no-wheelbase-delay: units at different x see independent draws",
    )
    p.add_argument(
        "--band",
        type=band_type,
        metavar="LO,HI",
        help="band-limit the road to LO..HI cycles/m, within {:g}..{:g} (2nd-order "
        "Butterworth high- and low-pass on the road velocity); default: the ideal white road "
        "velocity".format(*errors.SPATIAL_FREQUENCY_RANGE),
    )


def road_spec_from(args: argparse.Namespace) -> RoadSpec:
    """The RoadSpec of :func:`add_road_options`' options."""
    table = None
    if args.road_psd is not None:
        if args.waviness != 2.0:
            raise errors.InputError("--waviness applies to --road-class, not to --road-psd")
        table = RoadSpectrum.from_file(args.road_psd)
    return RoadSpec(
        args.road_class,
        args.speed,
        tracks=args.tracks,
        wheelbase_delay=args.wheelbase_delay,
        band=args.band,
        waviness=args.waviness,
        road_psd=table,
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
    if args.json:
        print_json(data)
        return 0
    _print_report(data)
    return 0


def _cell(value: float, scale: float = 1.0) -> str:
    return f"{value * scale:11.4g}" if math.isfinite(value) else f"{'unbounded':>11}"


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
    acc = d["rms_body_acceleration_m_s2"]
    print(
        f"RMS body acceleration: heave {acc['heave']:.4g} m/s^2, roll {acc['roll']:.4g} "
        f"rad/s^2, pitch {acc['pitch']:.4g} rad/s^2"
    )
    print(
        f"Wk-weighted RMS heave acceleration: {d['rms_weighted_acceleration_m_s2']:.4g} m/s^2 "
        f"({d['comfort_reaction']}, ISO 2631-1 Annex C)"
    )
    rot = d["rms_weighted_rotational_acceleration_rad_s2"]
    print(
        f"We-weighted RMS roll / pitch acceleration: {rot['roll']:.4g} / {rot['pitch']:.4g} rad/s^2"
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

"""``regen-suspension drive``: a car driven through a speed profile over a road in space.

Contract (other tools read it): with ``--json`` one object with ``distance_km``,
``duration_s``, ``harvested_energy_j`` (per unit), ``harvested_energy_total_j``,
``energy_per_km_wh``, ``mean_harvested_power_w``, ``rms_weighted_acceleration_m_s2`` (Wk,
heave at the mass centre), ``min_tire_load_n``, ``airborne_time_s`` (per unit) and
``warnings``, plus the settings, and the store's keys (``stored_energy_j``,
``curtailed_j``, ``soc`` or ``storage_voltage_v``, ``self_powered``, ...) for a vehicle with
``[electronics]``. With ``--out DIR``: ``time_history.csv`` (``time_s``,
``speed_m_s``, ``distance_m``, the road heights the tires see ``road_<i>_m``, the surface
under the wheel centres ``profile_<i>_m``, the harvested power per unit and the ledger
columns), ``summary.json`` and ``drive.png`` (speed and harvested power over time).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .. import errors
from ..model import VehicleModel
from ..output_files import check_output_folder
from ..time_domain import drive as drives
from ..time_domain.runs import MODELS
from ..vehicle import Vehicle
from .commands import SUMMARIES
from .common import (
    SEED,
    add_damping_scale_option,
    add_force_option,
    add_gravity_option,
    add_tire_options,
    add_tracks_option,
    add_vehicle_option,
    checked,
    jsonable,
    print_json,
    print_warnings_and_files,
    vehicle_from,
    with_tire_radius,
)


def _waviness(name: str, value: float) -> float:
    """ISO 8608 waviness W [1], 1 < W <= 4."""
    if not (1.0 < value <= 4.0):
        raise errors.InputError(f"waviness must be in 1 < W <= 4, got {value}")
    return value


WAVINESS = checked(_waviness)


def register(sub) -> None:
    p = sub.add_parser(
        "drive",
        help=SUMMARIES["drive"],
        description="Drive the vehicle through a speed profile over a road given along the "
        "distance: every wheel meets the same surface whatever the speed, the rear wheels the "
        "front's track one wheelbase later.",
    )
    add_vehicle_option(p)
    p.add_argument(
        "--cycle",
        required=True,
        metavar="NAME|FILE",
        help=f"a built-in US EPA cycle ({', '.join(drives.CYCLES)}) or a CSV time_s,speed_m_s",
    )
    p.add_argument(
        "--model",
        choices=MODELS,
        default="linear",
        help="linear (default) or nonlinear (the full vehicle; CVODES)",
    )
    p.add_argument("--road-class", default="C", metavar="C", help="ISO 8608 class A-H (default C)")
    p.add_argument(
        "--waviness",
        type=WAVINESS,
        default=2.0,
        metavar="W",
        help="ISO 8608 waviness, G_d(n) = G_d(n0) (n/n0)^-W, 1 < W <= 4 (default 2)",
    )
    add_tracks_option(
        p, "left/right tracks: coherent (isotropic, default), independent or identical"
    )
    p.add_argument("--seed", type=SEED, default=0, metavar="N", help="random seed (default 0)")
    surface = p.add_mutually_exclusive_group()
    surface.add_argument(
        "--crg",
        type=Path,
        metavar="FILE",
        help="drive on this OpenCRG surface instead of an ISO 8608 road",
    )
    surface.add_argument(
        "--segments",
        type=Path,
        metavar="FILE",
        help="a road of segments end to end: CSV length_m,road with an ISO 8608 class or an "
        "OpenCRG file per row (--waviness, --tracks, --seed apply to the class segments)",
    )
    p.add_argument(
        "--crg-offset",
        type=float,
        default=0.0,
        metavar="V0",
        help="lateral position v [m] of the mass centre on the CRG surface (default 0)",
    )
    add_tire_options(p)
    add_damping_scale_option(p)
    add_gravity_option(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--out", type=Path, metavar="DIR", help="write time_history.csv, figure")
    add_force_option(p)
    p.set_defaults(run=run)


def _drive(args: argparse.Namespace, vehicle: Vehicle, speed: drives.SpeedProfile):
    model = VehicleModel(vehicle.with_damping_scale(args.damping_scale), args.gravity)
    length = drives.road_length(vehicle, speed.total_distance)
    if args.segments is not None:
        return _drive_segments(args, model, speed, length)
    if args.crg is None:
        profiles = drives.iso8608_unit_profiles(
            vehicle,
            length,
            args.road_class,
            waviness=args.waviness,
            tracks=args.tracks,
            seed=args.seed,
        )
        return drives.drive(model, speed, profiles, kind=args.model, tire=args.tire)
    from ..roads.crg import CrgSurface

    with CrgSurface.open(args.crg) as surface:
        profiles = drives.crg_unit_profiles(vehicle, surface, length, offset=args.crg_offset)
        return drives.drive(model, speed, profiles, kind=args.model, tire=args.tire)


def _drive_segments(args, model: VehicleModel, speed: drives.SpeedProfile, length: float):
    """--segments: the CRG files stay open for the run."""
    from contextlib import ExitStack

    from ..roads.crg import CrgSurface

    segments = drives.read_segments(args.segments)
    with ExitStack() as stack:
        surfaces = {
            seg.crg_file: stack.enter_context(CrgSurface.open(seg.crg_file))
            for seg in segments
            if seg.crg_file is not None
        }
        profiles = drives.segmented_unit_profiles(
            model.vehicle,
            segments,
            surfaces,
            length,
            waviness=args.waviness,
            tracks=args.tracks,
            seed=args.seed,
        )
        return drives.drive(model, speed, profiles, kind=args.model, tire=args.tire)


def run(args: argparse.Namespace) -> int:
    if args.out is not None:  # before the run, not after minutes of it
        check_output_folder(args.out, _OUTPUT_FILES, force=args.force)
    vehicle = with_tire_radius(vehicle_from(args), args.tire_radius)
    speed = drives.cycle(args.cycle)
    result = _drive(args, vehicle, speed)
    data = {
        "vehicle": vehicle.name,
        "cycle": speed.name,
        "model": args.model,
        "tire": args.tire,
        "road": "segments" if args.segments else "crg" if args.crg else "iso8608",
    }
    if args.segments is not None:
        data |= {"segments_file": str(args.segments), "waviness": args.waviness}
        data |= {"tracks": args.tracks, "seed": args.seed}
    elif args.crg is None:
        data |= {
            "road_class": args.road_class,
            "waviness": args.waviness,
            "tracks": args.tracks,
            "seed": args.seed,
        }
    else:
        data |= {"crg_file": str(args.crg), "crg_offset_m": args.crg_offset}
    data |= result.summary()
    if args.out is not None:
        data["files"] = [str(p) for p in _write_outputs(args.out, result, data)]
    if args.json:
        print_json(data)
        return 0
    print(
        f"{vehicle.name}: {speed.name} ({data['distance_km']:.4g} km, {data['duration_s']:g} s), "
        f"{args.model} model, {args.tire} tire"
    )
    print(
        f"harvested {data['harvested_energy_total_j']:.6g} J = {data['energy_per_km_wh']:.4g} "
        f"Wh/km, mean {data['mean_harvested_power_w']:.4g} W; Wk r.m.s. "
        f"{data['rms_weighted_acceleration_m_s2']:.4g} m/s^2"
    )
    per_unit = zip(
        data["harvested_energy_j"], data["min_tire_load_n"], data["airborne_time_s"], strict=True
    )
    for i, (e, load, air) in enumerate(per_unit, 1):
        print(f"unit {i}: harvested {e:.6g} J, min tire load {load:.6g} N, airborne {air:.4g} s")
    if result.run.storage is not None:
        print(result.run.storage.text())
    print_warnings_and_files(data)
    return 0


_OUTPUT_FILES = ("time_history.csv", "drive.png", "summary.json")


def _soc(result: drives.DriveRun):
    """The battery's state of charge over the drive for the figure (None without a battery)."""
    storage = result.run.storage
    return storage.level if storage is not None and storage.kind == "battery" else None


def _write_outputs(out: Path, result: drives.DriveRun, data: dict) -> list[Path]:
    from ..figures.drive import plot_drive

    out.mkdir(parents=True, exist_ok=True)
    t = result.t
    title = f"{data['vehicle']}: {data['cycle']}, {data['model']} model"
    csv_name, figure, summary = _OUTPUT_FILES
    files = [
        result.to_csv(out / csv_name),
        plot_drive(
            t,
            result.speed.speed(t),
            result.run.harvested_power_w.sum(axis=1),
            out / figure,
            title,
            soc=_soc(result),
        ),
    ]
    path = out / summary
    path.write_text(json.dumps(jsonable(data), indent=2, allow_nan=False) + "\n", "utf-8")
    return [*files, path]

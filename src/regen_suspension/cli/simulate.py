"""``regen-suspension simulate``: one time history on a bump, a sinusoid, an ISO 8608 road or
an OpenCRG surface.

Contract (other tools read it): defaults as in the paper (Newmark, dt = 0.0005 s, 1.5 s,
beta = 1 rad/m, bump length pi/beta, all units, H = 0.2 m). With ``--json`` one object with
``harvested_energy_j`` (per unit, collected in the load over the run), ``input_energy_j`` (per
wheel, the paper's split), ``energy_residual_j`` (E_in - dT - dPi - D) and
``peak_body_acceleration_m_s2`` (heave at the mass centre), plus the run's settings, and the
validity of the result per unit: ``min_tire_load_n`` (static + dynamic), ``airborne_time_s``,
``max_suspension_compression_m``, ``max_suspension_extension_m`` and a ``warnings`` list; for a
vehicle with ``[electronics]`` also the store's ``stored_energy_j``, ``converter_loss_j``,
``storage_loss_j``, ``electronics_energy_j``, ``curtailed_j``, ``unmet_j``, the final ``soc``
(battery) or ``storage_voltage_v`` (supercapacitor), ``self_powered`` and
``store_empty_time_s`` (and the SOC or voltage column in the CSV). With
``--out DIR``: ``time_history.csv``, ``summary.json`` and the figures ``displacements.png`` and
``powers.png``. On an OpenCRG surface (``--road crg``) the settings are ``crg_file``,
``crg_start_m`` (U0), ``crg_offset_m`` (V0) and ``crg_keep_reference``, and the vehicle starts
in its static equilibrium on the surface (on the other roads at rest at q = 0).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from ..errors import InputError
from ..linear.simulation import METHODS, PAPER_DT
from ..model import VehicleModel
from ..output_files import check_output_folder
from ..roads.options import DEFAULTS
from ..roads.profiles import hit_units
from ..time_domain.runs import (
    MODELS,
    PAPER_DURATION,
    ROAD_KINDS,
    NonlinearRun,
    build_road,
    run_road,
)
from .commands import SUMMARIES
from .common import (
    POSITIVE_NUMBER,
    ROAD_HEIGHT,
    SEED,
    SPEED,
    SPEED_HELP,
    WAVENUMBER,
    add_damping_scale_option,
    add_force_option,
    add_gravity_option,
    add_tire_options,
    add_tracks_option,
    add_vehicle_option,
    add_waviness_option,
    jsonable,
    print_json,
    print_warnings_and_files,
    unit_list,
    vehicle_from,
    with_tire_radius,
)

DEFAULT_HEIGHT = 0.2  # m, the paper's time-domain road height
DEFAULT_CLASS = "C"
# Options that only mean something for one kind of road: option -> (dest, road kinds).
_ONLY_FOR = {
    "--height": ("height", ("ramp", "sine", "step")),
    "--wavenumber": ("wavenumber", ("ramp", "sine")),
    "--road-class": ("road_class", ("iso8608",)),
    "--seed": ("seed", ("iso8608",)),
    "--tracks": ("tracks", ("iso8608",)),
    "--waviness": ("waviness", ("iso8608",)),
    "--crg": ("crg", ("crg",)),
    "--crg-start": ("crg_start", ("crg",)),
    "--crg-offset": ("crg_offset", ("crg",)),
    "--crg-keep-reference": ("crg_keep_reference", ("crg",)),
}


def register(sub) -> None:
    p = sub.add_parser(
        "simulate",
        help=SUMMARIES["simulate"],
        description="Simulate the vehicle from rest on a road met at constant speed; a road "
        "feature at distance 0 reaches the front-most unit at t = 0 and unit l "
        "(x_front - x_l)/V later. Prints the energy ledger and peak body acceleration.",
    )
    add_vehicle_option(p)
    p.add_argument(
        "--road",
        required=True,
        choices=ROAD_KINDS,
        help="ramp: one half-sine bump H sin(beta s), 0 <= s <= pi/beta; sine: H sin(beta s) "
        "from s = 0; step: a kerb of height H 1 m ahead; iso8608: random profile of "
        "--road-class; crg: the OpenCRG surface --crg",
    )
    p.add_argument(
        "--height",
        type=ROAD_HEIGHT,
        metavar="H",
        help=f"road height H [m] for ramp/sine/step (default {DEFAULT_HEIGHT}; < 0: a dip)",
    )
    p.add_argument("--speed", type=SPEED, required=True, metavar="V", help=SPEED_HELP)
    p.add_argument(
        "--units",
        type=unit_list,
        metavar="LIST",
        help="1-based units that meet the road, e.g. 1,3 (default: all; others: even road)",
    )
    p.add_argument(
        "--duration",
        type=POSITIVE_NUMBER,
        default=PAPER_DURATION,
        metavar="T",
        help="[s] (default 1.5)",
    )
    p.add_argument(
        "--dt",
        type=POSITIVE_NUMBER,
        default=PAPER_DT,
        metavar="DT",
        help="time step [s] (default 0.0005)",
    )
    add_damping_scale_option(p)
    add_tire_options(p)
    p.add_argument(
        "--model",
        choices=MODELS,
        default="linear",
        help="linear (the paper's model about static equilibrium, default) or nonlinear (the "
        "full vehicle: weight, tire lift-off, bump stops, rectifier; CVODES)",
    )
    add_gravity_option(p)
    p.add_argument(
        "--method",
        choices=METHODS,
        help="newmark (average acceleration, the paper's) or exact (first-order-hold "
        "discretisation, the reference) (default newmark; exact for vehicles with harvester "
        "inductances, whose RL-circuit model Newmark does not integrate)",
    )
    p.add_argument(
        "--wavenumber",
        type=WAVENUMBER,
        metavar="BETA",
        help="beta [rad/m] for ramp/sine (default 1, as the paper)",
    )
    p.add_argument(
        "--road-class",
        metavar="C",
        help=f"ISO 8608 class A-H for iso8608 (default {DEFAULT_CLASS}, geometric mean)",
    )
    p.add_argument("--seed", type=SEED, metavar="N", help="random seed for iso8608 (default 0)")
    add_tracks_option(
        p,
        f"tracks of iso8608: coherent (isotropic surface, every pair of lateral lines at its "
        f"own separation; default {DEFAULTS.tracks}), independent or identical",
        default=None,  # only iso8608 takes it (see _run)
    )
    add_waviness_option(
        p,
        f"ISO 8608 waviness w of iso8608, 1 < w <= 4 (default {DEFAULTS.waviness:g})",
        default=None,  # only iso8608 takes it (see _run)
    )
    # OpenCRG road (needs the crg extra): unit l at (u, v) = (U0 + V (t - tau_l), V0 + y_l).
    p.add_argument("--crg", type=Path, metavar="FILE", help="OpenCRG file for --road crg")
    p.add_argument(
        "--crg-start",
        type=float,
        metavar="U0",
        help="u [m] of the front-most unit at t = 0 (default: the rear-most unit starts on the "
        "surface's first cross section)",
    )
    p.add_argument(
        "--crg-offset",
        type=float,
        metavar="V0",
        help="lateral position v [m] of the mass centre on the surface (default 0)",
    )
    p.add_argument(
        "--crg-keep-reference",
        action="store_const",
        const=True,
        help="keep the reference line's slope and banking in the road heights (default: "
        "removed, the ride input is the surface relative to the reference line)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument(
        "--out", metavar="DIR", type=Path, help="write time_history.csv, summary.json, figures"
    )
    add_force_option(p)
    p.set_defaults(run=run)


def _check(args: argparse.Namespace) -> None:
    for option, (dest, kinds) in _ONLY_FOR.items():
        if getattr(args, dest) is not None and args.road not in kinds:
            raise InputError(f"{option} applies to --road {' or '.join(kinds)} only")
    if args.road == "crg" and args.crg is None:
        raise InputError("--road crg needs --crg FILE")
    if args.out is not None:
        check_output_folder(args.out, _OUTPUT_FILES, force=args.force)


def _ledger_fields(run) -> dict:
    """Energy fields of a run: the paper's split for linear runs, the road's work (physical
    split) for nonlinear ones, whose weight and contact make the paper's split meaningless."""
    led = run.ledger
    if isinstance(run, NonlinearRun):
        return {
            "input_energy_split": "physical",
            "harvested_energy_j": led.harvested_energy_j,
            "input_energy_j": led.road_energy_j,
            "energy_residual_j": led.residual_j,
            "relative_energy_residual": led.relative_residual,
            "harvested_energy_total_j": led.total_harvested_j,
            "input_energy_total_j": led.total_road_j,
            "tire_dissipation_j": led.tire_loss_j,
            "battery_energy_j": led.battery_energy_j,
            "load_energy_j": led.load_energy_j,
            "diode_loss_j": led.diode_loss_j,
            "coil_loss_j": led.coil_loss_j,
            **run.rectifier_fields(),
        }
    return {
        "input_energy_split": "paper",
        "harvested_energy_j": led.harvested_energy_j,
        "input_energy_j": led.input_energy_j,
        "energy_residual_j": led.residual_j,
        "relative_energy_residual": led.relative_residual,
        "harvested_energy_total_j": led.total_harvested_j,
        "input_energy_total_j": led.total_input_j,
        "tire_dissipation_j": led.tire_dissipation_j,
    }


def summary(args: argparse.Namespace, run, units_hit: list[int]) -> dict:
    """The JSON object of a run (settings, ledger, peak body acceleration, validity)."""
    road_kind = args.road
    data = {
        "vehicle": run.model.vehicle.name,
        "road": road_kind,
        "speed_m_s": run.speed,
        "units_hit": units_hit,
        "duration_s": float(run.t[-1]),
        "dt_s": args.dt,
        "model": args.model,
        "method": args.method,
        "gravity_m_s2": run.model.gravity,
        "damping_scale": args.damping_scale,
        "tire": args.tire,
    }
    if road_kind == "iso8608":
        data |= {"road_class": args.road_class, "seed": args.seed, "tracks": args.tracks}
        data["waviness"] = args.waviness
    elif road_kind == "crg":
        data |= {
            "crg_file": str(args.crg),
            "crg_start_m": args.crg_start,
            "crg_offset_m": args.crg_offset,
            "crg_keep_reference": bool(args.crg_keep_reference),
        }
    else:
        data |= {"height_m": args.height, "wavenumber_rad_m": args.wavenumber}
        if road_kind == "step":
            del data["wavenumber_rad_m"]
        if road_kind == "ramp":
            data["bump_length_m"] = math.pi / args.wavenumber
    data |= _ledger_fields(run)
    if run.storage is not None:
        data |= run.storage.fields()
    data["peak_body_acceleration_m_s2"] = run.peak_body_acceleration
    data["static_tire_load_n"] = run.static.tire_load
    data |= run.validity.fields()
    data["warnings"] = run.warnings
    return data


_OUTPUT_FILES = ("time_history.csv", "displacements.png", "powers.png", "summary.json")


def _write_outputs(out: Path, run, data: dict) -> list[Path]:
    from ..figures.time_histories import plot_displacements, plot_unit_powers

    out.mkdir(parents=True, exist_ok=True)
    title = f"{data['vehicle']}: {data['road']} road, V = {run.speed:g} m/s"
    csv_name, displacements, powers, summary = _OUTPUT_FILES
    files = [
        run.to_csv(out / csv_name),
        plot_displacements([run], out / displacements, title, body=True),
        plot_unit_powers([run], out / powers, title),
    ]
    path = out / summary
    path.write_text(json.dumps(jsonable(data), indent=2, allow_nan=False) + "\n", "utf-8")
    return [*files, path]


def run(args: argparse.Namespace) -> int:
    _check(args)
    if args.road == "crg":
        return _run_crg(args)
    iso = args.road == "iso8608"
    if not iso:
        args.height = DEFAULT_HEIGHT if args.height is None else args.height
        args.wavenumber = 1.0 if args.wavenumber is None else args.wavenumber
    else:
        args.road_class = DEFAULT_CLASS if args.road_class is None else args.road_class
        args.seed = 0 if args.seed is None else args.seed
        args.tracks = DEFAULTS.tracks if args.tracks is None else args.tracks
        args.waviness = DEFAULTS.waviness if args.waviness is None else args.waviness
    road_options = (
        {
            "road_class": args.road_class,
            "seed": args.seed,
            "tracks": args.tracks,
            "waviness": args.waviness,
        }
        if iso
        else {"height": args.height, "wavenumber": args.wavenumber}
    )
    return _run_on(args, **road_options)


def _run_crg(args: argparse.Namespace) -> int:
    """--road crg: open the surface, resolve U0/V0 for the summary, run, release it."""
    from ..roads.crg import CrgSurface, default_start

    with CrgSurface.open(args.crg, keep_reference=bool(args.crg_keep_reference)) as surface:
        if args.crg_start is None:
            args.crg_start = default_start(surface, [u.x for u in vehicle_from(args).units])
        args.crg_offset = 0.0 if args.crg_offset is None else args.crg_offset
        return _run_on(args, surface=surface, crg_start=args.crg_start, crg_offset=args.crg_offset)


# Time steps a run needs across the shortest half wave of a sine or ramp road (the ramp's bump,
# half a sine period): with fewer the harvested energy depends on the step (13x at 2 steps).
MIN_STEPS_PER_HALF_WAVE = 10


def _check_resolved(args: argparse.Namespace) -> None:
    """Refuse a sine or ramp road the time step cannot resolve, with the step it needs."""
    half_wave = math.pi / (args.wavenumber * args.speed)  # [s]
    need = half_wave / MIN_STEPS_PER_HALF_WAVE
    if args.dt > need * (1.0 + 1e-9):
        raise InputError(
            f"the {args.road} road's half wave (pi / (wavenumber x speed) = {half_wave:.3g} s) "
            f"spans {half_wave / args.dt:.3g} steps of --dt {args.dt:g} s; a run needs at least "
            f"{MIN_STEPS_PER_HALF_WAVE} steps across it, else its numbers depend on the step: "
            f"give --dt {need:.3g} or less, or a lower --speed or --wavenumber"
        )


def _run_on(args: argparse.Namespace, **road_options) -> int:
    if args.road in ("sine", "ramp"):
        _check_resolved(args)
    vehicle = with_tire_radius(vehicle_from(args), args.tire_radius)
    units = "all" if args.units is None else args.units
    road = build_road(
        vehicle, args.road, args.speed, args.duration, **road_options, units=units, tire=args.tire
    )
    units_hit = list(hit_units([u.y for u in vehicle.units], units))
    model = VehicleModel(vehicle.with_damping_scale(args.damping_scale), args.gravity)
    if args.model == "nonlinear":
        if args.method is not None:
            raise InputError("--method applies to --model linear only (nonlinear: CVODES)")
        args.method = "cvodes"
    elif args.method is None:
        args.method = "exact" if model.has_circuit else "newmark"
    if args.method == "newmark" and model.has_circuit:
        raise InputError(
            "--method newmark integrates the mechanical model only, and this vehicle's "
            "harvesters give inductances (the RL-circuit model): use --method exact"
        )
    result = run_road(model, road, args.duration, dt=args.dt, method=args.method, kind=args.model)
    data = summary(args, result, units_hit)
    if args.out is not None:
        data["files"] = [str(p) for p in _write_outputs(args.out, result, data)]
    if args.json:
        print_json(data)
        return 0
    split = "road work" if args.model == "nonlinear" else "paper split"
    print(
        f"{vehicle.name}: {args.road} road at V = {args.speed:g} m/s, units {units_hit}, "
        f"{args.model} model ({args.method}), dt = {args.dt:g} s, {data['duration_s']:g} s"
    )
    print(
        f"{'unit':>4}  {'input (J)':>12}  {'harvested (J)':>14}  {'min tire load (N)':>18}  "
        f"{'airborne (s)':>12}  {'compr. (m)':>10}  {'ext. (m)':>9}"
    )
    rows = zip(
        data["input_energy_j"],
        data["harvested_energy_j"],
        data["min_tire_load_n"],
        data["airborne_time_s"],
        data["max_suspension_compression_m"],
        data["max_suspension_extension_m"],
        strict=True,
    )
    for i, (e_in, e_h, load, air, comp, ext) in enumerate(rows, 1):
        print(
            f"{i:>4}  {e_in:12.6g}  {e_h:14.6g}  {load:18.6g}  {air:12.4g}  {comp:10.4g}  "
            f"{ext:9.4g}"
        )
    print(
        f"total input ({split}) {data['input_energy_total_j']:.6g} J, harvested "
        f"{data['harvested_energy_total_j']:.6g} J, energy residual "
        f"{data['energy_residual_j']:.3g} J ({data['relative_energy_residual']:.2g} relative)"
    )
    print(f"peak body acceleration (heave) {result.peak_body_acceleration:.4g} m/s^2")
    if result.storage is not None:
        print(f"electronics: {result.storage.text()}")
    for i in model.vehicle.rectifier_units:
        print(
            f"unit {i} motion rectifier: engaged {data['engaged_fraction'][i - 1]:.4g} of the "
            f"run, flywheel energy at the end {data['flywheel_energy_end_j'][i - 1]:.4g} J"
        )
    print_warnings_and_files(data)
    return 0

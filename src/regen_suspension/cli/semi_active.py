"""``regen-suspension semi-active``: regenerative semi-active control against passive and active.

Contract (other tools read it): ``--json`` prints one object with ``cases``, a list with one
object per case (``name``: "passive", then the laws run ("skyhook", "clipped-lqr"), then
"active-lqr") holding ``rms_weighted_acceleration_m_s2``, ``rms_suspension_travel_m`` (per
unit), ``harvested_power_total_w`` and ``max_injected_power_w`` (the largest power over all
samples and units that the harvester or actuator put into the suspension motion; <= 0 for
passive and semi-active), among the other metrics of
:func:`regen_suspension.ride_control.semi_active.case_metrics`; and ``settings``. For a vehicle
with ``[electronics]`` every case also holds the store's fields over the whole run
(:func:`regen_suspension.ride_control.semi_active.case_storage`: ``stored_energy_j``, ...,
``soc`` or ``storage_voltage_v``, ``store_empty_time_s``), and ``self_powered`` says whether
the store never emptied (``settings.self_powered_from`` = "store"; else "overhead": harvested
power against the assumed ``--overhead``). ``--out DIR``
writes
``semi_active.json``, ``semi_active.csv`` (one row per case) and ``semi_active.png``.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from ..errors import InputError
from ..output_files import check_output_folder
from ..ride_control import semi_active as sa
from ..roads.options import DEFAULTS
from ..tables import write_csv
from .commands import SUMMARIES
from .common import (
    NON_NEGATIVE_NUMBER,
    POSITIVE_NUMBER,
    SEED,
    add_force_option,
    add_tire_options,
    add_tracks_option,
    add_vehicle_option,
    add_waviness_option,
    jsonable,
    print_json,
    vehicle_from,
    with_tire_radius,
)


def register(sub) -> None:
    p = sub.add_parser(
        "semi-active",
        help=SUMMARIES["semi-active"],
        description="Modulate each harvester's load so its damping follows a control law "
        "within [0, C_max] (it can only oppose the strut velocity, and still harvests), held "
        "per control step and integrated exactly on a seeded ISO 8608 road, beside the passive "
        "harvester and the LQR active suspension on the same road: Wk-weighted comfort, RMS "
        "travel and tire load per unit, harvested power, actuator power, the electronics "
        "overhead and whether the suspension is self-powered. Every run's energy ledger is "
        "checked first.",
    )
    add_vehicle_option(p)
    add_tire_options(p)
    p.add_argument(
        "--road-class", required=True, metavar="C", help="ISO 8608 class A..H (geometric mean)"
    )
    p.add_argument("--speed", type=float, required=True, metavar="V", help="speed V [m/s] > 0")
    p.add_argument(
        "--law",
        choices=sa.LAWS,
        help="semi-active law to run (default: both): skyhook on the body-point velocity, or "
        "the LQR force of the active comparison clipped to what the harvester can produce",
    )
    p.add_argument(
        "--duration",
        type=POSITIVE_NUMBER,
        default=sa.DEFAULT_DURATION,
        metavar="T",
        help=f"simulated time [s] (default {sa.DEFAULT_DURATION:g})",
    )
    p.add_argument(
        "--warmup",
        type=NON_NEGATIVE_NUMBER,
        default=sa.DEFAULT_WARMUP,
        metavar="S",
        help=f"left out of the statistics [s] (default {sa.DEFAULT_WARMUP:g})",
    )
    p.add_argument(
        "--dt",
        type=POSITIVE_NUMBER,
        default=sa.DEFAULT_DT,
        metavar="DT",
        help=f"time step and control period [s] (default {sa.DEFAULT_DT:g})",
    )
    p.add_argument("--seed", type=SEED, default=0, metavar="N", help="road seed (default 0)")
    add_tracks_option(
        p,
        f"tracks (default {DEFAULTS.tracks}: isotropic surface, every pair of lateral lines at "
        "its own separation)",
    )
    add_waviness_option(
        p, f"ISO 8608 waviness w of the road, 1 < w <= 4 (default {DEFAULTS.waviness:g})"
    )
    p.add_argument(
        "--max-damping-factor",
        type=float,
        default=sa.DEFAULT_MAX_DAMPING_FACTOR,
        metavar="F",
        help="largest damping C_max = F x nominal C (damper-form units; for electrical units "
        f"the load R_min that gives it) (default {sa.DEFAULT_MAX_DAMPING_FACTOR:g})",
    )
    p.add_argument(
        "--min-load-resistance",
        type=float,
        metavar="OHM",
        help="smallest load resistance R_min of electrical units: C_max = (B l)^2 / (R_min + r)",
    )
    p.add_argument(
        "--overhead",
        type=float,
        default=sa.DEFAULT_OVERHEAD_W,
        metavar="W",
        help="switching electronics power per unit [W] for the controlled cases "
        f"(default {sa.DEFAULT_OVERHEAD_W:g})",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--out", type=Path, metavar="DIR", help="write JSON, CSV and the figure here")
    add_force_option(p)
    p.set_defaults(run=run)


_OUTPUT_FILES = ("semi_active.json", "semi_active.csv", "semi_active.png")


def _check(args: argparse.Namespace) -> None:
    for option, value in (
        ("--speed", args.speed),
        ("--duration", args.duration),
        ("--dt", args.dt),
    ):
        if not (math.isfinite(value) and value > 0.0):
            raise InputError(f"{option} must be finite and > 0, got {value}")
    if not (math.isfinite(args.warmup) and 0.0 <= args.warmup < args.duration):
        raise InputError(f"--warmup must be >= 0 s and below --duration, got {args.warmup}")
    if not (math.isfinite(args.overhead) and args.overhead >= 0.0):
        raise InputError(f"--overhead must be finite and >= 0 W, got {args.overhead}")
    if args.out:
        check_output_folder(args.out, _OUTPUT_FILES, force=args.force)


def run(args: argparse.Namespace) -> int:
    _check(args)
    vehicle = with_tire_radius(vehicle_from(args), args.tire_radius)
    result = sa.compare_semi_active(
        vehicle,
        args.road_class,
        args.speed,
        laws=sa.LAWS if args.law is None else (args.law,),
        duration=args.duration,
        warmup=args.warmup,
        dt=args.dt,
        seed=args.seed,
        tracks=args.tracks,
        tire=args.tire,
        waviness=args.waviness,
        max_damping_factor=args.max_damping_factor,
        min_load_resistance=args.min_load_resistance,
        overhead_w=args.overhead,
    )
    if args.out:
        _write(args.out, result)
    if args.json:
        print_json(result)
        return 0
    _print_table(result)
    if args.out:
        print(f"wrote {', '.join(_OUTPUT_FILES[:-1])} and {_OUTPUT_FILES[-1]} in {args.out}")
    return 0


def _columns(cases: list[dict]) -> dict[str, list]:
    """One row per case; per-unit values as columns ``<key>_<unit>``."""
    columns: dict[str, list] = {}
    for case in cases:
        for key, value in case.items():
            if value is None:  # e.g. no time the store emptied
                value = math.nan
            if isinstance(value, str | bool | int | float):
                columns.setdefault(key, []).append(
                    value if isinstance(value, str) else float(value)
                )
            else:
                for i, v in enumerate(value, 1):
                    columns.setdefault(f"{key}_{i}", []).append(float(v))
    return columns


def _write(out: Path, result: dict) -> None:
    from ..figures.semi_active import plot_comparison

    out.mkdir(parents=True, exist_ok=True)
    json_name, csv_name, png_name = _OUTPUT_FILES
    (out / json_name).write_text(
        json.dumps(jsonable(result), indent=2, allow_nan=False) + "\n", encoding="utf-8"
    )
    write_csv(out / csv_name, _columns(result["cases"]))
    s = result["settings"]
    title = (
        f"{s['vehicle']}: class {s['road_class']}, {s['speed_m_s']:g} m/s, {s['tracks']} "
        f"tracks, seed {s['seed']}"
    )
    plot_comparison(result["cases"], out / png_name, title=title)


def _store_text(case: dict) -> str:
    """The store's line of a case (vehicles with [electronics])."""
    level = f"SOC {case['soc']:.4g}" if "soc" in case else f"{case['storage_voltage_v']:.4g} V"
    powered = (
        "self-powered from the store"
        if case["self_powered"]
        else f"NOT self-powered: the store emptied at t = {case['store_empty_time_s']:.4g} s"
    )
    return (
        f"stored {case['stored_energy_j']:.4g} J, converter loss {case['converter_loss_j']:.3g}"
        f" J, storage loss {case['storage_loss_j']:.3g} J, electronics "
        f"{case['electronics_energy_j']:.3g} J, curtailed {case['curtailed_j']:.3g} J, final "
        f"{level}; {powered}"
    )


def _print_table(result: dict) -> None:
    s = result["settings"]
    print(
        f"{s['vehicle']}: class {s['road_class']} at {s['speed_m_s']:g} m/s, {s['tracks']} "
        f"tracks, seed {s['seed']}; {s['duration_s']:g} s (statistics after {s['warmup_s']:g} "
        f"s), control period {s['dt_s'] * 1e3:g} ms; overhead {s['overhead_w_per_unit']:g} W "
        "per unit"
    )
    print(
        f"{'case':<12}{'Wk m/s^2':>10}{'travel mm':>10}{'tire N':>9}{'harvest W':>10}"
        f"{'supply W':>10}{'electr. W':>10}{'net W':>9}{'max inj. W':>11}  self-powered"
    )
    for c in result["cases"]:
        print(
            f"{c['name']:<12}{c['rms_weighted_acceleration_m_s2']:10.4f}"
            f"{max(c['rms_suspension_travel_m']) * 1e3:10.2f}{max(c['rms_tire_load_n']):9.0f}"
            f"{c['harvested_power_total_w']:10.1f}{c['actuator_supplied_power_total_w']:10.1f}"
            f"{c['electronics_power_w']:10.1f}{c['net_power_w']:9.1f}"
            f"{c['max_injected_power_w']:11.3g}  {'yes' if c['self_powered'] else 'no'}"
        )
    print("(travel, tire load: the largest unit; powers: means over the statistics window)")
    for c in result["cases"]:
        if "stored_energy_j" in c:
            print(f"{c['name']} electronics: {_store_text(c)}")

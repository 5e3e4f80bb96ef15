"""``regen-suspension lqr``: LQR active suspension against the harvesting one, random road."""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

from ..errors import InputError
from ..model import VehicleModel
from ..output_files import check_output_folder
from ..ride_control.active import DAMPING_CASES, LqrWeights, compare_lqr, design_lqr, tradeoff
from .commands import SUMMARIES
from .common import (
    add_force_option,
    add_road_options,
    add_vehicle_option,
    jsonable,
    print_json,
    road_spec_from,
    vehicle_from,
)


def _weight(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    if not sep or name not in LqrWeights.names():
        raise argparse.ArgumentTypeError(
            f"expected NAME=VALUE with NAME one of {', '.join(LqrWeights.names())}, got {text!r}"
        )
    try:
        number = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"weight {name}: not a number: {value!r}") from None
    try:
        LqrWeights(**{name: number})  # the weight's own range check
    except InputError as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    return name, number


def register(sub) -> None:
    defaults = LqrWeights()
    listing = ", ".join(f"{n}={getattr(defaults, n):.3g}" for n in LqrWeights.names())
    p = sub.add_parser(
        "lqr",
        help=SUMMARIES["lqr"],
        description="Replace the harvesters by force actuators (springs stay), design an LQR "
        "(control.lqr, actuator inputs only) on body heave/roll/pitch accelerations, travel, "
        "tire load and force, and compare it with the passive harvesting suspension at "
        "damping scales 0.25, 0.5, 0.75, 1 on the same random road: Wk-weighted comfort, RMS "
        "travel and tire load, actuator power (net mean E[f v] and supplied E[(f v)+]) vs "
        "harvested power. With --out: lqr.json, lqr.csv, tradeoff.csv and tradeoff.png "
        f"(sweeping the acceleration weights and the harvester damping). Weights (Bryson, "
        f"1/size^2, SI): {listing}.",
    )
    add_vehicle_option(p)
    add_road_options(p)
    p.add_argument(
        "--weight",
        type=_weight,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override an LQR weight (repeatable), e.g. --weight heave_acc=10",
    )
    p.add_argument("--json", action="store_true", help="print the comparison as JSON")
    p.add_argument("--out", type=Path, metavar="DIR", help="write JSON, CSV and the figure here")
    add_force_option(p)
    p.set_defaults(run=run)


_OUTPUT_FILES = ("lqr.json", "lqr.csv", "tradeoff.csv", "tradeoff.png")


def run(args: argparse.Namespace) -> int:
    spec = road_spec_from(args)
    if args.out:
        check_output_folder(args.out, _OUTPUT_FILES, force=args.force)
    vehicle = vehicle_from(args)
    model = VehicleModel(vehicle)
    weights = LqrWeights(**dict(args.weight))
    design = design_lqr(model, weights)
    result = {"vehicle": vehicle.name, "road": _road(spec)}
    result |= compare_lqr(model, spec, weights, DAMPING_CASES)
    result["closed_loop"] = {
        "stable": design.stable,
        "max_real_pole_rad_s": float(design.poles.real.max()),
        "states": list(design.closed_loop.state_labels),
        "gain": design.gain,
    }
    if args.out:
        _write(args.out, result, model, spec, weights)
    if args.json:
        print_json(result)
        return 0
    _print_table(result)
    if args.out:
        print(f"wrote {', '.join(_OUTPUT_FILES[:-1])} and {_OUTPUT_FILES[-1]} in {args.out}")
    return 0


def _road(spec) -> dict:
    return {
        "road_class": spec.road_class,
        "speed_m_s": spec.speed,
        "tracks": spec.tracks,
        "wheelbase_delay": spec.wheelbase_delay,
        "band_cycles_per_m": None if spec.band is None else list(spec.band),
    }


def _rows(result: dict) -> tuple[list[str], list[list]]:
    """Flat table of the comparison: one row per design, per-unit values as separate columns."""
    designs = result["designs"]
    n = len(designs[0]["rms_suspension_travel_m"])
    header = ["design", "rms_weighted_acceleration_m_s2", "rms_heave_acc_m_s2"]
    header += ["rms_roll_acc_rad_s2", "rms_pitch_acc_rad_s2"]
    header += [f"rms_suspension_travel_m_{i}" for i in range(1, n + 1)]
    header += [f"rms_tire_load_n_{i}" for i in range(1, n + 1)]
    header += ["harvested_power_total_w", "actuator_power_total_w"]
    header += ["actuator_supplied_power_total_w"]
    rows = []
    for d in designs:
        acc = d["rms_body_acceleration_m_s2"]
        row = [d["design"], d["rms_weighted_acceleration_m_s2"]]
        row += [acc["heave"], acc["roll"], acc["pitch"]]
        row += list(d["rms_suspension_travel_m"]) + list(d["rms_tire_load_n"])
        row += [d.get("harvested_power_total_w"), d.get("actuator_power_total_w")]
        row += [d.get("actuator_supplied_power_total_w")]
        rows.append(row)
    return header, rows


def _write(out: Path, result: dict, model, spec, weights) -> None:
    from ..figures.tradeoff import plot_tradeoff

    out.mkdir(parents=True, exist_ok=True)
    json_name, csv_name, tradeoff_csv, tradeoff_png = _OUTPUT_FILES
    (out / json_name).write_text(
        json.dumps(jsonable(result), indent=2, allow_nan=False) + "\n", encoding="utf-8"
    )
    header, rows = _rows(result)
    _csv(out / csv_name, header, rows)
    sweep = tradeoff(model, spec, weights)
    keys = list(sweep)
    n = max(len(v) for v in sweep.values())
    table = [[sweep[k][i] if i < len(sweep[k]) else None for k in keys] for i in range(n)]
    _csv(out / tradeoff_csv, keys, table)
    title = (
        f"{model.vehicle.name}: class {spec.road_class}, {spec.speed:g} m/s, {spec.tracks} tracks"
    )
    plot_tradeoff(sweep, result["designs"], out / tradeoff_png, title=title)


def _csv(path: Path, header: list[str], rows: list[list]) -> None:
    """CSV with empty cells for missing or unbounded values."""

    def cell(v):
        if v is None or (isinstance(v, float) and not math.isfinite(v)):
            return ""
        return f"{v:.10g}" if isinstance(v, float) else v

    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        writer.writerows([[cell(v) for v in row] for row in rows])


def _fmt(value, scale=1.0) -> str:
    if value is None:
        return f"{'-':>10}"
    return f"{value * scale:10.4g}" if math.isfinite(value) else f"{'unbounded':>10}"


def _print_table(result: dict) -> None:
    road = result["road"]
    print(
        f"{result['vehicle']}: class {road['road_class']} at {road['speed_m_s']:g} m/s, "
        f"{road['tracks']} tracks; LQR closed loop stable: {result['closed_loop']['stable']}"
    )
    print(
        f"{'design':<16}{'Wk m/s^2':>10}{'travel mm':>10}{'tire N':>10}"
        f"{'harvest W':>10}{'act. net W':>11}{'supplied W':>11}   (travel, tire load: max unit)"
    )
    for d in result["designs"]:
        travel, tire = max(d["rms_suspension_travel_m"]), max(d["rms_tire_load_n"])
        net, supplied = d.get("actuator_power_total_w"), d.get("actuator_supplied_power_total_w")
        print(
            f"{d['design']:<16}{_fmt(d['rms_weighted_acceleration_m_s2'])}{_fmt(travel, 1e3)}"
            f"{_fmt(tire)}{_fmt(d.get('harvested_power_total_w'))} {_fmt(net)} {_fmt(supplied)}"
        )
    for key, why in result["unbounded"].items():
        print(f"unbounded {key}: {why}")

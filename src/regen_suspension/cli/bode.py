"""``regen-suspension bode``: Bode plots of road-to-output responses, four damping cases."""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from .. import errors
from ..model import VehicleModel
from ..model.state_space import check_response_memory, pattern_response
from ..output_files import check_output_folder
from .commands import SUMMARIES
from .common import (
    COUNT,
    FREQUENCY,
    SPEED,
    SPEED_HELP,
    add_force_option,
    add_vehicle_option,
    print_json,
    unit_list,
    vehicle_from,
)

DEFAULT_OUTPUTS = "heave_acc,pitch_acc,travel_1,tire_load_1"


def _names(text: str) -> list[str]:
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names:
        raise argparse.ArgumentTypeError("empty output list")
    return names


def _scales(text: str) -> list[float]:
    try:
        scales = [float(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers, got {text!r}"
        ) from None
    if not scales:
        raise argparse.ArgumentTypeError("empty list of damping scales")
    try:
        return [errors.damping_scale("damping scale", s) for s in scales]
    except errors.InputError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def output_unit(name: str) -> str:
    """SI unit of an output of ``statespace.output_names`` (weighting suffixes allowed)."""
    base = name.removesuffix("_Wk").removesuffix("_Wd").removesuffix("_We")
    angular = base.startswith(("roll", "pitch"))
    if base.endswith("_acc") or base.startswith(("body_acc", "unsprung_acc")):
        return "rad/s^2" if angular and base.endswith("_acc") else "m/s^2"
    if base.endswith("_rate") or base.startswith("travel_rate"):
        return "rad/s" if angular else "m/s"
    if base.startswith("tire_load"):
        return "N"
    if base.startswith("current"):
        return "A"
    return "rad" if angular else "m"


def register(sub) -> None:
    p = sub.add_parser(
        "bode",
        help=SUMMARIES["bode"],
        description="Frequency response of chosen outputs to one road profile met by the "
        "chosen units, per metre of road height (or per m/s of road velocity) at the front "
        "unit; with --wheelbase-delay rear units lag by the exact e^(-j omega tau_l). Outputs: "
        "heave_acc, roll_acc, pitch_acc, body_acc_l, unsprung_acc_l, travel_l, travel_rate_l, "
        "tire_deflection_l, tire_load_l, tire_load_total_l, the coordinates and their _rate, "
        "current_l (RL circuit); append _Wk for the ISO 2631-1 weighting. Writes bode.png "
        "and bode.csv (magnitude, unwrapped phase in degrees) into --out.",
    )
    add_vehicle_option(p)
    p.add_argument(
        "--outputs",
        type=_names,
        default=_names(DEFAULT_OUTPUTS),
        metavar="LIST",
        help=f"comma-separated output names (default {DEFAULT_OUTPUTS})",
    )
    p.add_argument(
        "--units", type=unit_list, metavar="LIST", help="1-based units on the road (default all)"
    )
    p.add_argument(
        "--per",
        choices=("height", "velocity"),
        default="height",
        help="response per m of road height or per m/s of road velocity (default height)",
    )
    p.add_argument("--speed", type=SPEED, default=20.0, metavar="V", help=f"{SPEED_HELP} (20)")
    p.add_argument(
        "--wheelbase-delay",
        action="store_true",
        help="rear units lag tau_l = (x_front - x_l)/V (exact delay)",
    )
    p.add_argument("--fmin", type=FREQUENCY, default=0.1, metavar="HZ", help="lowest f (0.1 Hz)")
    p.add_argument(
        "--fmax",
        type=FREQUENCY,
        default=30.0,
        metavar="HZ",
        help=f"highest f, <= {errors.MAX_FREQUENCY_HZ:g} Hz (30 Hz)",
    )
    p.add_argument("--points", type=COUNT, default=600, metavar="N", help="frequencies (600)")
    p.add_argument(
        "--scales",
        type=_scales,
        default=[0.25, 0.5, 0.75, 1.0],
        metavar="LIST",
        help="harvester damping scales, one curve each (default 0.25,0.5,0.75,1)",
    )
    p.add_argument("--out", type=Path, default=Path("."), metavar="DIR", help="output folder")
    p.add_argument("--json", action="store_true", help="also print the responses as JSON")
    add_force_option(p)
    p.set_defaults(run=run)


_OUTPUT_FILES = ("bode.png", "bode.csv")


def run(args: argparse.Namespace) -> int:
    if not args.fmin < args.fmax:
        raise errors.InputError(f"--fmin must be < --fmax, got {args.fmin:g} >= {args.fmax:g} Hz")
    errors.count("--points", args.points, 2)
    vehicle = vehicle_from(args)
    models = {scale: VehicleModel(vehicle.with_damping_scale(scale)) for scale in args.scales}
    kind = "circuit" if models[args.scales[0]].has_circuit else "damper"
    size = args.points * len(args.scales)  # before allocating the frequencies
    check_response_memory(models[args.scales[0]], len(args.outputs), size, kind)
    f = np.geomspace(args.fmin, args.fmax, args.points)
    speed = args.speed if args.wheelbase_delay else None
    responses = {}
    for scale, model in models.items():
        responses[f"{scale:g} C"] = pattern_response(
            model, args.outputs, f, units=args.units, speed=speed, per=args.per, kind=kind
        )
    per = "m" if args.per == "height" else "m/s"
    from ..figures.bode import plot_bode

    check_output_folder(args.out, _OUTPUT_FILES, force=args.force)
    args.out.mkdir(parents=True, exist_ok=True)
    where = "all units" if args.units is None else "units " + ",".join(map(str, args.units))
    delay = f", wheelbase delay at {args.speed:g} m/s" if args.wheelbase_delay else ""
    units = {o: f"{output_unit(o)} per {per}" for o in args.outputs}
    png = plot_bode(
        f,
        responses,
        args.outputs,
        args.out / _OUTPUT_FILES[0],
        title=f"{vehicle.name}: response per {per} of road {args.per} ({where}{delay})",
        units=units,
    )
    table = _write_csv(args.out / _OUTPUT_FILES[1], f, responses, units)
    if args.json:
        print_json(
            {
                "frequency_hz": f,
                "per": args.per,
                "units": args.units,
                "wheelbase_delay": args.wheelbase_delay,
                "speed_m_s": args.speed,
                "outputs": args.outputs,
                "magnitude": {c: np.abs(r) for c, r in responses.items()},
                "phase_deg": {
                    c: np.degrees(np.unwrap(np.angle(r), axis=1)) for c, r in responses.items()
                },
            }
        )
    else:
        print(f"wrote {png} and {table}")
    return 0


def _write_csv(path: Path, f, responses, units: dict[str, str]) -> Path:
    """One row per frequency; a magnitude column per output and case names its unit."""
    header = ["frequency_hz"]
    columns = [f]
    for case, resp in responses.items():
        phase = np.degrees(np.unwrap(np.angle(resp), axis=1))
        for i, (name, unit) in enumerate(units.items()):
            header += [f"{name} {case} magnitude ({unit})", f"{name} {case} phase_deg"]
            columns += [np.abs(resp[i]), phase[i]]
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        writer.writerows(np.column_stack(columns).tolist())
    return path

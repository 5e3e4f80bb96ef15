"""``regen-suspension optimize``: best design on a random road (IPOPT through CasADi)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..errors import InputError
from ..output_files import check_output_folder
from .commands import SUMMARIES
from .common import add_force_option, jsonable, print_json


def register(sub) -> None:
    p = sub.add_parser(
        "optimize",
        help=SUMMARIES["optimize"],
        description="Maximise or minimise one random-road quantity over the design variables "
        "of an optimisation spec (TOML), subject to constraints on others, with IPOPT through "
        "CasADi and exact gradients through the Lyapunov solution, from a few starts. Names "
        "are random-road --json keys (per-unit entries key[i]); the reported values are "
        "random-road's on the optimal vehicle. See docs/optimize.md.",
    )
    p.add_argument("spec", metavar="SPEC", type=Path, help="optimisation spec (TOML)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.add_argument(
        "--out",
        metavar="DIR",
        type=Path,
        help="write optimal_vehicle.toml and result.json (and front.png with --front) here",
    )
    p.add_argument(
        "--front",
        metavar="N",
        type=int,
        help="also trace the objective against the first constraint's metric at N limits "
        "(epsilon-constraints)",
    )
    p.add_argument(
        "--sweep",
        metavar="RESULT",
        type=Path,
        help="a sweep results folder of the same box: its designs and Pareto points are drawn "
        "with the front (needs --front and --out)",
    )
    add_force_option(p)
    p.set_defaults(run=run)


def _sweep_points(folder: Path, spec):
    """(x, y, Pareto mask) of a sweep result in the front's two metrics."""
    import numpy as np

    from ..design.optimize.metrics import sweep_column
    from ..design.sweep.pareto import pareto_mask
    from ..design.sweep.store import read_results

    first = spec.constraints[0]
    names = [sweep_column(first.metric), sweep_column(spec.objective)]
    table = read_results(folder)
    missing = [
        m.name
        for m, c in zip((first.metric, spec.objective), names, strict=True)
        if c is None or c not in table.column_names
    ]
    if missing:
        raise InputError(f"{folder}: the sweep result has no column for {', '.join(missing)}")
    # Same box: the sweep's parameter columns are the spec's variables, within their bounds.
    for v in spec.variables:
        if v.name not in table.column_names:
            raise InputError(f"{folder}: not a sweep of the same box (no column {v.name!r})")
        values = np.asarray(table.column(v.name).to_numpy(), dtype=float)
        lo, hi = v.bounds
        if values.min() < lo - 1e-9 * abs(lo) or values.max() > hi + 1e-9 * abs(hi):
            raise InputError(
                f"{folder}: not a sweep of the same box ({v.name!r} outside [{lo:g}, {hi:g}])"
            )
    cols = {c: np.asarray(table.column(c).to_numpy(), dtype=float) for c in names}
    senses = ["min" if first.sense == "<=" else "max", "max" if spec.maximize else "min"]
    mask = pareto_mask(cols, list(zip(names, senses, strict=True)))
    return cols[names[0]], cols[names[1]], mask


def _check_is_a_vehicle_file(vehicle) -> None:
    """Refuse an optimum that no vehicle file may hold (outside the magnitude bounds): it
    would be reported as acceptable and written as a file every other command refuses."""
    import tomllib

    from ..vehicle import VehicleFileError, parse_vehicle, vehicle_to_toml

    try:
        parse_vehicle(tomllib.loads(vehicle_to_toml(vehicle)), "the optimal vehicle")
    except VehicleFileError as err:
        raise InputError(
            f"{err}\nthe optimum lies outside what a vehicle file accepts, so it is not reported "
            "or written: narrow the spec's variable ranges"
        ) from None


def run(args: argparse.Namespace) -> int:
    from ..design.optimize import load_spec, optimize, trace_front
    from ..vehicle import vehicle_to_toml

    if args.sweep is not None:
        from ..design.sweep.execute import MissingDependency, require

        missing = [o for o, v in (("--front N", args.front), ("--out DIR", args.out)) if v is None]
        if missing:
            raise InputError(
                "--sweep draws the sweep beside the front in front.png: give "
                + " and ".join(missing)
            )
        try:
            require("pyarrow", "regen-suspension optimize --sweep")
        except MissingDependency as err:
            raise InputError(str(err)) from None
    spec = load_spec(args.spec)
    # The sweep is checked against the box before the (long) optimisation, not after it.
    sweep = None if args.sweep is None else _sweep_points(args.sweep, spec)
    if args.out is not None:
        names = ["optimal_vehicle.toml", "result.json"] + ["front.png"] * (args.front is not None)
        check_output_folder(args.out, names, force=args.force)
    solution = optimize(spec)
    _check_is_a_vehicle_file(solution.vehicle)
    if args.front is not None:
        solution.front = trace_front(spec, args.front)
    result = solution.as_dict()
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "optimal_vehicle.toml").write_text(vehicle_to_toml(solution.vehicle))
        text = json.dumps(jsonable(result), indent=2, allow_nan=False)
        (args.out / "result.json").write_text(text + "\n")
        if solution.front:
            from ..figures.optimize_front import plot_front

            first = spec.constraints[0]
            plot_front(
                solution.front,
                (first.name, "min" if first.sense == "<=" else "max"),
                (spec.objective.name, "max" if spec.maximize else "min"),
                args.out / "front.png",
                sweep=sweep,
                optimum=(solution.values[first.name], solution.values[spec.objective.name]),
                title=f"{solution.vehicle.name}: class {spec.road.road_class} at "
                f"{spec.road.speed:g} m/s, {spec.road.tracks} tracks",
            )
    if args.json:
        print_json(result)
        return 0
    _print_report(result)
    return 0


def _print_report(r: dict) -> None:
    obj = r["objective"]
    print(f"{r['vehicle']}: {' '.join(r['road_args'])}")
    print(f"status: {r['status']}")
    print(f"{obj['sense']} {obj['name']} = {obj['value']:.6g}")
    for name, c in r["constraints"].items():
        print(f"  {name} = {c['value']:.6g}  ({c['sense']} {c['limit']:g})")
    if "least_violated" in r:
        v = r["least_violated"]
        print(
            f"infeasible: least violation has {v['constraint']} = {v['value']:.6g} "
            f"(limit {v['sense']} {v['limit']:g}, {100 * v['relative_excess']:.3g} % over)"
        )
    print("design:")
    for name, value in r["design"].items():
        print(f"  {name} = {value:.6g}")
    statuses = ", ".join(s["return_status"] for s in r["solver"]["starts"])
    print(f"IPOPT from {len(r['solver']['starts'])} starts: {statuses}")
    for p in r.get("front", []):
        print(
            "front: "
            + ", ".join(
                f"{k} = {v:.6g}" for k, v in p.items() if k != "design" and not isinstance(v, str)
            )
        )

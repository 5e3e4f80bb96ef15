"""``regen-suspension modes``: undamped natural frequencies and mode shapes (Table 1, Fig. 2)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..linear.modes import natural_modes
from ..model import VehicleModel
from ..output_files import check_output_file
from .commands import SUMMARIES
from .common import add_force_option, add_vehicle_option, print_json, vehicle_from


def register(sub) -> None:
    p = sub.add_parser(
        "modes",
        help=SUMMARIES["modes"],
        description="Undamped natural modes (K - Omega^2 M) phi = 0, mass-normalised.",
    )
    add_vehicle_option(p)
    p.add_argument("--json", action="store_true", help="frequencies_hz, symmetry, shapes")
    p.add_argument("--plot", metavar="FILE.png", type=Path, help="write a mode-shape figure")
    add_force_option(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if args.plot:
        check_output_file(args.plot, force=args.force, suffix=".png")
    model = VehicleModel(vehicle_from(args))
    modes = natural_modes(model)
    if args.plot:
        from ..figures.modes import plot_modes

        plot_modes(model, modes, args.plot)
    if args.json:
        print_json(
            {
                "dofs": list(model.dofs),
                "frequencies_hz": modes.frequencies_hz,
                "omega_rad_s": modes.omega,
                "symmetry": list(modes.symmetry),
                "motion": list(modes.motion),
                "shapes": modes.shapes.T,
            }
        )
        return 0
    print(f"{model.vehicle.name}: {model.n_units} units, {model.n_dofs} DOFs")
    print(f"{'mode':>4}  {'f (Hz)':>9}  {'omega (rad/s)':>13}  {'sym':>4}  motion")
    for i, (f, w, s, m) in enumerate(
        zip(modes.frequencies_hz, modes.omega, modes.symmetry, modes.motion, strict=True), 1
    ):
        print(f"{i:>4}  {f:9.4f}  {w:13.4f}  {s:>4}  {m}")
    if args.plot:
        print(f"wrote {args.plot}")
    return 0

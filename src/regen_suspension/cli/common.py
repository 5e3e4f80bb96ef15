"""Options and output helpers shared by the commands."""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from .. import errors
from ..model import STANDARD_GRAVITY
from ..random_road.spec import RoadSpec
from ..roads.envelope import TIRE_MODELS
from ..roads.options import DEFAULTS, TRACKS
from ..vehicle import Vehicle, resolve_vehicle


def checked(check, parse=float, kind: str = "a number"):
    """argparse type: ``parse`` the text, then apply an ``errors`` check (e.g. errors.speed),
    so that an option reads the same as the library's argument check ("argument --speed: must
    be finite and > 0 m/s, got -1.0") and exits with status 2 through argparse."""

    def convert(text: str):
        try:
            value = parse(text)
        except (ValueError, OverflowError):
            raise argparse.ArgumentTypeError(f"not {kind}: {text!r}") from None
        try:
            return check("", value)
        except errors.InputError as err:
            raise argparse.ArgumentTypeError(str(err)) from None

    return convert


def _integer(text: str) -> int:
    """int of '600' or of an integral float such as '1e8'."""
    try:
        return int(text)
    except ValueError:
        number = float(text)
        if not number.is_integer():
            raise
        return int(number)


SPEED = checked(errors.speed)
GRAVITY = checked(errors.gravity)
SPEED_HELP = f"speed V [m/s], 0 < V <= {errors.MAX_SPEED_M_S:g}"
WAVENUMBER = checked(errors.wavenumber)
ROAD_HEIGHT = checked(errors.road_height)
ROAD_AMPLITUDE = checked(errors.road_amplitude)
FREQUENCY = checked(errors.frequency)
POSITIVE_NUMBER = checked(errors.positive)
NON_NEGATIVE_NUMBER = checked(errors.non_negative)
COUNT = checked(errors.count, _integer, "an integer")


def _waviness(name: str, value: float) -> float:
    from ..roads.shaping import check_waviness  # scipy's optimisers only when the option is used

    return check_waviness(value, name)


WAVINESS = checked(_waviness)
SEED = checked(lambda name, v: errors.count(name, v, 0), _integer, "an integer")


def add_vehicle_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--vehicle",
        metavar="FILE",
        help="vehicle TOML file (default: the paper's built-in sedan)",
    )


def add_damping_scale_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--damping-scale",
        type=checked(errors.damping_scale),
        default=1.0,
        metavar="S",
        help="multiply every harvester damping by S, 0 <= S <= "
        f"{errors.MAX_DAMPING_SCALE:g} (the paper's 0.25/0.5/0.75/1 cases; default 1)",
    )


def add_gravity_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--gravity",
        type=GRAVITY,
        default=STANDARD_GRAVITY,
        metavar="G",
        help=f"gravitational acceleration g [m/s^2], 0 < g <= {errors.MAX_GRAVITY_M_S2:g} "
        f"(default {STANDARD_GRAVITY})",
    )


def add_tire_options(parser: argparse.ArgumentParser) -> None:
    """``--tire point|envelope`` and ``--tire-radius R`` (for every time-domain command)."""
    parser.add_argument(
        "--tire",
        choices=TIRE_MODELS,
        default="point",
        help="point: the surface under the wheel centre (the paper, default); envelope: the "
        "rigid-ring envelope of radius tire_radius (first-order enveloping)",
    )
    parser.add_argument(
        "--tire-radius",
        type=POSITIVE_NUMBER,
        metavar="R",
        help="tire radius [m] for the units whose vehicle file gives no tire_radius",
    )


def with_tire_radius(vehicle: Vehicle, radius: float | None) -> Vehicle:
    """``vehicle`` with ``radius`` [m] for the units that have no tire_radius."""
    if radius is None:
        return vehicle
    units = tuple(
        u if u.tire_radius is not None else replace(u, tire_radius=radius) for u in vehicle.units
    )
    return replace(vehicle, units=units)


def add_force_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--force",
        action="store_true",
        help="replace output files that already exist (without it the command refuses)",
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


def add_tracks_option(parser: argparse.ArgumentParser, help: str, default=DEFAULTS.tracks) -> None:
    """--tracks (``roads.options.TRACKS``), default the road options' (None: the caller's)."""
    parser.add_argument("--tracks", choices=TRACKS, default=default, help=help)


def add_waviness_option(
    parser: argparse.ArgumentParser, help: str, default=DEFAULTS.waviness
) -> None:
    """--waviness W (``roads.options.RoadOptions.waviness``), default the road options' (None:
    the caller's)."""
    parser.add_argument("--waviness", type=WAVINESS, default=default, metavar="W", help=help)


def add_road_options(p: argparse.ArgumentParser) -> None:
    """--road-class or --road-psd, --speed and the road options --tracks, --wheelbase-delay,
    --band, --waviness (``roads.options.RoadOptions``, its defaults); read back by
    :func:`road_spec_from`."""
    spectrum = p.add_mutually_exclusive_group(required=True)
    spectrum.add_argument(
        "--road-class",
        metavar="C",
        help="ISO 8608 class A..H, any case (geometric-mean roughness G_d(n0), n0 = 0.1 cycles/m)",
    )
    spectrum.add_argument(
        "--road-psd",
        type=Path,
        default=DEFAULTS.road_psd,
        metavar="FILE",
        help="a measured road spectrum instead of a class: CSV wavenumber_cycles_per_m,psd_m3 "
        "(as road-spectrum --out writes it) or road-spectrum's JSON; fitted by a shaping filter "
        "whose error the result reports",
    )
    add_waviness_option(
        p,
        "ISO 8608 waviness w of the class's law G_d(n0) (n/n0)^-w, 1 < w <= 4 (default "
        f"{DEFAULTS.waviness:g}: white road velocity, exact; otherwise a fitted shaping filter, "
        "error reported; w >= 3 needs --band)",
    )
    p.add_argument("--speed", type=SPEED, required=True, metavar="V", help=SPEED_HELP)
    add_tracks_option(
        p,
        f"coherent: isotropic coherence of every pair of lateral lines (default "
        f"{DEFAULTS.tracks}); identical: left = right; independent: each unit (or lateral line, "
        "with the delay) its own white road velocity (with --no-wheelbase-delay the body warps "
        "statically and travel and tire load are unbounded)",
    )
    p.add_argument(
        "--wheelbase-delay",
        action=argparse.BooleanOptionalAction,
        default=DEFAULTS.wheelbase_delay,
        help="rear units see the front road (x_front - x_l)/V later (Pade in state space; "
        "default); --no-wheelbase-delay: units at different x see independent draws",
    )
    p.add_argument(
        "--band",
        type=band_type,
        default=DEFAULTS.band,
        metavar="LO,HI",
        help="band-limit the road to LO..HI cycles/m, within {:g}..{:g} (2nd-order "
        "Butterworth high- and low-pass on the road velocity); default: the unbanded "
        "spectrum".format(*errors.SPATIAL_FREQUENCY_RANGE),
    )


def road_spec_from(args: argparse.Namespace) -> RoadSpec:
    """The RoadSpec of the options of :func:`add_road_options` (a --road-psd file is read)."""
    options = {name: getattr(args, name) for name in DEFAULTS.option_values()}
    return RoadSpec(args.road_class, args.speed, **options)


# Commands that analyse the linear model only (a motion rectifier is refused there).
LINEAR_COMMANDS = frozenset(
    {"modes", "harmonic", "random-road", "bode", "lqr", "matrices", "export-c", "semi-active"}
)


def vehicle_from(args: argparse.Namespace) -> Vehicle:
    """The vehicle of ``--vehicle`` (the paper's without it), refused by linear analyses if it
    has motion rectifiers (``Vehicle.require_linear``)."""
    vehicle = resolve_vehicle(args.vehicle)
    command = getattr(args, "command", None)
    linear = command in LINEAR_COMMANDS or getattr(args, "model", "nonlinear") == "linear"
    if command == "export-fmu" or (linear and command not in {"static", "derive"}):
        vehicle.require_linear(f"`{command}`" + (" --model linear" * (command == "simulate")))
    return vehicle


def jsonable(value):
    """NumPy arrays/scalars to lists/floats; non-finite floats to None (JSON has no inf/NaN)."""
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, np.generic):
        return jsonable(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def print_json(obj) -> None:
    json.dump(jsonable(obj), sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


def print_warnings_and_files(data: dict) -> None:
    """The text output's last lines: ``data["warnings"]``, then the files written."""
    for warning in data["warnings"]:
        print(f"warning: {warning}")
    for path in data.get("files", []):
        print(f"wrote {path}")


def unit_list(text: str) -> list[int]:
    """argparse type for '1,3' -> [1, 3] (1-based unit numbers, validated later)."""
    try:
        units = [int(part) for part in text.split(",") if part.strip()]
    except ValueError:
        msg = f"expected comma-separated unit numbers, got {text!r}"
        raise argparse.ArgumentTypeError(msg) from None
    if not units:
        raise argparse.ArgumentTypeError("empty unit list")
    return units

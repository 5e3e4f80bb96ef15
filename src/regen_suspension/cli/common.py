"""Options and output helpers shared by the commands."""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from .. import errors
from ..model import STANDARD_GRAVITY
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


def _waviness(_: str, value: float) -> float:
    from ..roads.shaping import check_waviness  # scipy's optimisers only when the option is used

    return check_waviness(value)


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


def vehicle_from(args: argparse.Namespace) -> Vehicle:
    return resolve_vehicle(args.vehicle)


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

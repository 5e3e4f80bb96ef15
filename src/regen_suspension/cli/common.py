"""Options and output helpers shared by the commands."""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from ..errors import InputError
from ..model import STANDARD_GRAVITY
from ..vehicle import Vehicle, resolve_vehicle


def add_vehicle_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--vehicle",
        metavar="FILE",
        help="vehicle TOML file (default: the paper's built-in sedan)",
    )


def add_damping_scale_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--damping-scale",
        type=float,
        default=1.0,
        metavar="S",
        help="multiply every harvester damping by S >= 0 (the paper's 0.25/0.5/0.75/1 cases; "
        "default 1)",
    )


def add_gravity_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--gravity",
        type=float,
        default=STANDARD_GRAVITY,
        metavar="G",
        help=f"gravitational acceleration g [m/s^2] > 0 (default {STANDARD_GRAVITY})",
    )


def gravity_from(args: argparse.Namespace) -> float:
    g = args.gravity
    if not (math.isfinite(g) and 0.0 < g <= 1e3):
        raise InputError(f"--gravity must be finite, > 0 and <= 1000 m/s^2, got {g}")
    return g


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

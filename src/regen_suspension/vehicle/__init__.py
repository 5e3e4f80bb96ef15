"""Geometry stage of the pipeline: the vehicle's types and its file format.

All quantities are SI; axes are ISO 8855 body axes through the sprung mass centre (x forward,
y to the left, z up); units are numbered 1..N in file order.
"""

from .file_format import (
    FIELD_RULES,
    VehicleFileError,
    load_vehicle,
    paper_vehicle,
    parse_vehicle,
    resolve_vehicle,
    vehicle_to_toml,
)
from .types import AntiRollBar, Body, Harvester, Unit, Vehicle

__all__ = [
    "AntiRollBar",
    "Body",
    "FIELD_RULES",
    "Harvester",
    "Unit",
    "Vehicle",
    "VehicleFileError",
    "load_vehicle",
    "paper_vehicle",
    "parse_vehicle",
    "resolve_vehicle",
    "vehicle_to_toml",
]

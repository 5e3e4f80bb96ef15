"""Fields shared by sweep and optimisation specs: what a parameter (a sweep's
``[[parameter]]``, an optimisation's ``[[variable]]``) may target and how it is read, the
``[road]`` table, the base vehicle, and the number checks behind them.

Both specs import from here (neither reaches into the other). Targets are vehicle-file fields
(SI units as in vehicle files, with their sign rules), the speed and the road class; the
harvester's inductance is not a target (it is optional and all-or-nothing across the units,
so a sweep cannot vary it unit by unit).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

from .. import errors
from ..errors import InputError
from ..roads.options import TOML_KEYS as ROAD_OPTION_KEYS
from ..roads.options import RoadOptions
from ..roads.profiles import road_class_key
from ..tomldata import POSITIVE, check_keys, describe, sign_ok
from ..tomldata import table as toml_table
from ..vehicle import FIELD_RULES, Vehicle, VehicleFileError, load_vehicle, paper_vehicle
from ..vehicle.harvester import KINDS as HARVESTER_KINDS

UNIT_TARGETS = FIELD_RULES["unit"]
"""Unit fields a parameter may set (SI units as in vehicle files) and their sign rules."""

# The inductance is not swept (the one place that says so): it is optional and
# all-or-nothing across the units.
HARVESTER_TARGETS = {k: r for k, r in FIELD_RULES["harvester"].items() if k != "inductance"}
"""Electrical harvester fields (B l in T m, r and R in ohm); the units need [unit.harvester]."""

BODY_TARGETS = FIELD_RULES["body"]
ROAD_TARGETS = {"speed": POSITIVE, "road_class": "class"}
TARGETS = {**UNIT_TARGETS, **HARVESTER_TARGETS, **BODY_TARGETS, **ROAD_TARGETS}

KINDS = ("range", "scale", "values", "scales")
"""How a parameter gives its levels: absolute or relative (x base value), interval or list."""

_PARAMETER_KEYS = frozenset({"name", "target", "units", "axle", "points", *KINDS})
_ROAD_KEYS = frozenset({"road_class", "speed"}) | ROAD_OPTION_KEYS


@dataclass(frozen=True)
class Parameter:
    """One swept quantity.

    ``target`` is a key of TARGETS; ``units`` the 0-based unit indices it sets (empty for body
    and road targets). ``kind``: "range"/"scale" give ``bounds`` (lo, hi), sampled uniformly
    (``points`` levels, ends included, on a grid); "values"/"scales" give ``levels``.
    "scale"/"scales" multiply each unit's base value; the others set it.
    """

    name: str
    target: str
    units: tuple[int, ...]
    kind: str
    bounds: tuple[float, float] | None = None
    levels: tuple[float | str, ...] | None = None
    points: int | None = None

    @property
    def continuous(self) -> bool:
        return self.kind in ("range", "scale")

    @property
    def relative(self) -> bool:
        return self.kind in ("scale", "scales")

    def canonical(self) -> dict:
        return {
            "name": self.name,
            "target": self.target,
            "units": list(self.units),
            "kind": self.kind,
            "bounds": None if self.bounds is None else list(self.bounds),
            "levels": None if self.levels is None else list(self.levels),
            "points": self.points,
        }


@dataclass(frozen=True)
class Road(RoadOptions):
    """The random road (``random_road.RoadSpec``): ISO 8608 class and speed [m/s] where the
    parameters do not sweep them (None where they do), and the keyword-only road options
    (``roads.options.RoadOptions``: tracks, wheelbase_delay, band, waviness, road_psd; the
    same defaults as the CLI).
    """

    road_class: str | None = None
    speed: float | None = None


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def finite_number(value: object, what: str, problems: list[str]) -> float | None:
    if not _is_number(value):
        problems.append(f"{what}: must be a number, got {describe(value)}")
        return None
    try:
        number = float(value)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        problems.append(f"{what}: must be finite, got {describe(value)}")
        return None
    return number


def integer_key(table: dict, key: str, where: str, minimum: int, problems: list[str]) -> int | None:
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        problems.append(
            f'{where}: key "{key}": must be an integer >= {minimum}, got {describe(value)}'
        )
        return None
    return value


def _unit_label(vehicle: Vehicle, i: int) -> str:
    return f'unit {i + 1} ("{vehicle.units[i].name}")'


def _axles(vehicle: Vehicle) -> list[tuple[int, ...]]:
    """Units grouped by equal x (to 1e-6 m), front (largest x) first."""
    xs = sorted({round(u.x, 6) for u in vehicle.units}, reverse=True)
    return [tuple(i for i, u in enumerate(vehicle.units) if round(u.x, 6) == x) for x in xs]


def _parse_units(table: dict, vehicle: Vehicle, where: str, problems: list[str]):
    """0-based unit indices from "units" (numbers or names) or "axle"; all units if neither."""
    n = vehicle.n_units
    if "units" in table and "axle" in table:
        problems.append(f'{where}: give "units" or "axle", not both')
        return None
    if "axle" in table:
        axles = _axles(vehicle)
        value = table["axle"]
        names = {"front": 0, "rear": len(axles) - 1}
        if isinstance(value, str) and value in names:
            return axles[names[value]]
        if isinstance(value, int) and not isinstance(value, bool) and 1 <= value <= len(axles):
            return axles[value - 1]
        problems.append(
            f'{where}: key "axle": must be "front", "rear" or an axle number 1..{len(axles)} '
            f"(front to rear), got {describe(value)}"
        )
        return None
    if "units" not in table:
        return tuple(range(n))
    value = table["units"]
    if not isinstance(value, list) or not value:
        problems.append(
            f'{where}: key "units": must be a non-empty array of unit numbers 1..{n} or unit '
            f"names, got {describe(value)}"
        )
        return None
    by_name = {u.name: i for i, u in enumerate(vehicle.units)}
    units = []
    for item in value:
        if isinstance(item, int) and not isinstance(item, bool) and 1 <= item <= n:
            units.append(item - 1)
        elif isinstance(item, str) and item in by_name:
            units.append(by_name[item])
        else:
            names = ", ".join(json.dumps(k) for k in by_name)
            problems.append(
                f'{where}: key "units": {describe(item)} is not a unit of '
                f'"{vehicle.name}" (numbers 1..{n} or names {names})'
            )
            return None
    if len(set(units)) < len(units):
        problems.append(f'{where}: key "units": lists a unit twice')
        return None
    return tuple(sorted(units))


def _missing_base(unit, target: str) -> str | None:
    """What a unit lacks for ``target`` to have a base value (None if nothing)."""
    if target in HARVESTER_TARGETS:
        if unit.harvester is None:
            return "the electrical form [unit.harvester]"
        if getattr(unit.harvester, target) is None:
            form = next(k.name for k in HARVESTER_KINDS.values() if target in k.keys)
            return f"a {form} harvester"
    elif getattr(unit, target) is None:
        return "bump and rebound stops"
    return None


def _base_values(target: str, units: tuple[int, ...], vehicle: Vehicle, road: Road) -> list:
    """The base value(s) a relative parameter multiplies."""
    if target in UNIT_TARGETS:
        return [getattr(vehicle.units[i], target) for i in units]
    if target in HARVESTER_TARGETS:
        return [getattr(vehicle.units[i].harvester, target) for i in units]
    if target in BODY_TARGETS:
        return [getattr(vehicle.body, target)]
    return [road.speed]


def _parse_levels(table: dict, kind: str, target: str, where: str, problems: list[str]):
    """(bounds, levels) of the parameter's one level key, or None (reported)."""
    value = table[kind]
    what = f'{where}: key "{kind}"'
    if target == "road_class":
        if kind != "values":
            problems.append(f'{where}: road_class takes "values" (a list of ISO 8608 classes)')
            return None
        classes = [_road_class(v) for v in value] if isinstance(value, list) else []
        if not classes or None in classes:
            problems.append(f'{what}: must be a non-empty array of classes "A".."H"')
            return None
        if len(set(classes)) < len(classes):
            problems.append(f"{what}: lists a class twice")
            return None
        return None, tuple(classes)
    if kind in ("range", "scale"):
        if not isinstance(value, list) or len(value) != 2:
            problems.append(f"{what}: must be [low, high], got {describe(value)}")
            return None
        lo, hi = (finite_number(v, what, problems) for v in value)
        if lo is None or hi is None:
            return None
        if not lo < hi:
            problems.append(f"{what}: low must be below high, got [{lo!r}, {hi!r}]")
            return None
        return (lo, hi), None
    if not isinstance(value, list) or not value:
        problems.append(f"{what}: must be a non-empty array of numbers, got {describe(value)}")
        return None
    levels = [finite_number(v, what, problems) for v in value]
    if any(v is None for v in levels):
        return None
    if len(set(levels)) < len(levels):
        problems.append(f"{what}: lists a value twice")
        return None
    return None, tuple(levels)


def _check_signs(p: Parameter, base: list, where: str, problems: list[str]) -> None:
    """Every value the parameter can produce must obey the target's sign rule."""
    rule = TARGETS[p.target]
    if rule == "class":
        return
    extremes = p.bounds if p.bounds is not None else p.levels
    factors = base if p.relative else [1.0]
    for f in factors:
        for e in extremes:
            value = f * e
            if not sign_ok(rule, value):
                how = f"{e!r} x base {f!r}" if p.relative else repr(e)
                problems.append(
                    f"{where}: {p.target} must be {rule}, but the levels reach {value!r} ({how})"
                )
                return
    if p.relative and any(f == 0.0 for f in factors):
        problems.append(f"{where}: a scale of a base value 0 changes nothing (use range/values)")


def parse_parameter(index, table, vehicle, road, method, problems) -> Parameter | None:
    where = f"parameter {index}"
    if not isinstance(table, dict):
        problems.append(f"{where}: must be a table ([[parameter]]), got {describe(table)}")
        return None
    n_before = len(problems)
    name = table.get("name")
    if not isinstance(name, str) or not name.strip():
        problems.append(f'{where}: key "name": must be a non-empty string (the result column)')
        return None
    where = f'{where} ("{name}")'
    check_keys(table, _PARAMETER_KEYS, where, problems)
    target = table.get("target")
    if target not in TARGETS:
        known = ", ".join(f'"{t}"' for t in TARGETS)
        problems.append(f'{where}: key "target": must be one of {known}, got {describe(target)}')
        return None
    units: tuple[int, ...] | None = ()
    if target in UNIT_TARGETS or target in HARVESTER_TARGETS:
        units = _parse_units(table, vehicle, where, problems)
        for i in units or ():
            missing = _missing_base(vehicle.units[i], target)
            if missing:
                problems.append(
                    f"{where}: {target} needs {missing}, but "
                    f"{_unit_label(vehicle, i)} of the base vehicle has none"
                )
    elif "units" in table or "axle" in table:
        problems.append(f'{where}: "{target}" is not a unit quantity; drop "units"/"axle"')
    kinds = [k for k in KINDS if k in table]
    if len(kinds) != 1:
        problems.append(
            f'{where}: give exactly one of "range", "scale" (intervals), "values", "scales" '
            f"(lists), got {'none' if not kinds else ', '.join(kinds)}"
        )
        return None
    kind = kinds[0]
    parsed = _parse_levels(table, kind, target, where, problems)
    if parsed is None or units is None or len(problems) > n_before:
        return None
    bounds, levels = parsed
    points = None
    if kind in ("range", "scale") and method == "grid":
        if "points" not in table:
            problems.append(f'{where}: a grid needs "points" (levels, ends included) for "{kind}"')
            return None
        points = integer_key(table, "points", where, 2, problems)
        if points is None:
            return None
    elif "points" in table:
        problems.append(
            f'{where}: "points" applies to "range"/"scale" on a grid only '
            f"(sampling method {method})"
        )
        return None
    p = Parameter(name, target, units, kind, bounds, levels, points)
    if p.relative and target == "speed" and road.speed is None:
        problems.append(f'{where}: a speed "{kind}" needs a base [road] speed')
        return None
    _check_signs(p, _base_values(target, units, vehicle, road), where, problems)
    return p


def check_overlaps(params: list[Parameter], vehicle: Vehicle, problems: list[str]) -> None:
    seen: dict[tuple[str, int], str] = {}
    names: set[str] = set()
    for p in params:
        if p.name in names:
            problems.append(f'parameter "{p.name}": the name is used twice')
        names.add(p.name)
        for i in p.units or (-1,):
            key = (p.target, i)
            if key in seen:
                on = "" if i < 0 else f" of {_unit_label(vehicle, i)}"
                problems.append(f'parameters "{seen[key]}" and "{p.name}" both set {p.target}{on}')
            seen[key] = p.name
    electrical = {(p.target, i) for p in params for i in p.units if p.target in HARVESTER_TARGETS}
    for p in params:
        if p.target == "harvester_damping":
            for i in p.units:
                if any((t, i) in electrical for t in HARVESTER_TARGETS):
                    problems.append(
                        f'parameter "{p.name}": harvester_damping of {_unit_label(vehicle, i)} '
                        "follows from its swept harvester fields; sweep one or the other"
                    )


def _road_class(value: object) -> str | None:
    """The ISO 8608 class letter of a file value (any case), or None if it is not one."""
    try:
        return road_class_key(value) if isinstance(value, str) else None
    except InputError:
        return None


def _checked(check, where: str, value, problems: list[str]):
    """``check(where, value)`` (an ``errors`` check), or None with its message reported."""
    try:
        return check(where, value)
    except InputError as err:
        problems.append(str(err))
        return None


def parse_road(data: dict, problems: list[str], source: str = "") -> Road | None:
    """The [road] table of a spec read from ``source`` (a relative ``road_psd`` file is taken
    relative to its folder), problems appended; None if any."""
    table = toml_table(data, "road", "top level", "[road]", problems)
    if table is None:
        return None
    check_keys(table, _ROAD_KEYS, "road", problems)
    n_before = len(problems)
    road_class = table.get("road_class")
    if road_class is not None:
        road_class = _road_class(road_class)
        if road_class is None:
            problems.append(
                f'road: key "road_class": must be "A".."H", got {describe(table["road_class"])}'
            )
    speed = None
    if "speed" in table:
        speed = finite_number(table["speed"], 'road: key "speed"', problems)
        if speed is not None:
            speed = _checked(errors.speed, 'road: key "speed"', speed, problems)
    options = RoadOptions.from_table(table, "road", problems, source)
    if road_class is not None and "road_psd" in table:
        problems.append('road: give "road_class" (and "waviness") or "road_psd", not both')
    if len(problems) > n_before:
        return None
    return Road(road_class, speed, **options.option_values())


def table_array(data: dict, key: str, missing: str | None, problems: list[str]) -> list:
    """The ``[[key]]`` tables of a spec, [] where absent or not an array (reported).

    Parameters
    ----------
    data : dict
        The parsed spec.
    key : str
        The array's key ("parameter", "variable", "constraint").
    missing : str or None
        The problem to report when the key is absent or empty; None: an absent array is none.
    problems : list of str
        Problems are appended here.

    Returns
    -------
    list
        The array's entries (each still to be checked as a table).
    """
    raw = data.get(key)
    if raw is None or raw == []:
        if missing is not None:
            problems.append(missing)
        return []
    if not isinstance(raw, list):
        problems.append(f'top level: key "{key}": must be [[{key}]] tables, got {raw!r}')
        return []
    return raw


def resolve_base(data: dict, source: str, problems: list[str]):
    """(vehicle, file) from "base_vehicle" (relative to the spec file), or the paper's."""
    if "base_vehicle" not in data:
        return paper_vehicle(), None
    value = data["base_vehicle"]
    if not isinstance(value, str) or not value:
        problems.append(f'top level: key "base_vehicle": must be a file path, got {value!r}')
        return None, None
    path = Path(source).parent / value
    try:
        vehicle = load_vehicle(path)
        vehicle.require_linear("a sweep or optimisation (linear model)")
        return vehicle, os.fspath(path)
    except VehicleFileError as err:
        problems += [f"base vehicle {p}" for p in (f"{err.path}: {q}" for q in err.problems)]
        return None, None

"""Vehicle files: the TOML schema, the loader and validator, and the writer.

A vehicle file is TOML and is only ever read as data (``tomllib``); nothing in it is evaluated.
``load_vehicle`` / ``parse_vehicle`` validate a file and report every problem at once
(``VehicleFileError``); ``paper_vehicle`` is the paper's case study (packaged
``data/paper_sedan.toml``); ``vehicle_to_toml`` writes a file that loads back equal.
"""

from __future__ import annotations

import functools
import itertools
import math
import os
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources
from pathlib import PurePath

import numpy as np

from ..errors import InputError
from ..tomldata import (
    DataFileError,
    check_keys,
    describe,
    read_toml,
    required_table,
    sign_ok,
    toml_string,
)
from ..tomldata import table as toml_table
from .fields import FLAG, Field, file_fields
from .harvester import KINDS as HARVESTER_KINDS
from .types import (
    AntiRollBar,
    Battery,
    Body,
    Electronics,
    Harvester,
    Supercapacitor,
    Unit,
    Vehicle,
)

# --- Vehicle files: schema, loader/validator, writer ------------------------------------------


# Unit layouts closer to one line than this fraction of the layout's size count as a line: the
# rotational stiffness about it scales with the squared offsets (<= 1e-12 of normal), which is
# numerically a free roll/pitch mode. The same tolerance decides "same point".
_LAYOUT_RTOL = 1e-6


_BODY_FIELDS = file_fields("body")
_UNIT_FIELDS = file_fields("unit")
_STOP_KEYS = ("jounce_travel", "rebound_travel", "stop_stiffness")
_HARVESTER_FIELDS = file_fields("harvester")
_BAR_FIELDS = file_fields("anti_roll_bar")
# Keys that select a harvester's kind, each once, in the order of the kinds.
_FORM_KEYS = tuple(dict.fromkeys(key for kind in HARVESTER_KINDS.values() for key in kind.keys))


def _form_text(kind) -> str:
    """'rotary ("torque_constant" k_tau, N m/A, ..., all three)' for the form message."""
    si = {f.key: f.si for f in _HARVESTER_FIELDS}
    keys = ", ".join(f'"{k}" {si[k]}' for k in kind.keys)
    count = {1: "", 2: ", both", 3: ", all three"}.get(len(kind.keys), f", all {len(kind.keys)}")
    return f"{kind.name} ({keys}{count})"


_FORMS = " or ".join(_form_text(kind) for kind in HARVESTER_KINDS.values())
# Sign rule of every numeric key, by table (sweep specs vary these fields within the same rules).
FIELD_RULES = {
    "body": {f.key: f.rule for f in _BODY_FIELDS},
    "unit": {f.key: f.rule for f in _UNIT_FIELDS},
    "harvester": {f.key: f.rule for f in _HARVESTER_FIELDS},
    "anti_roll_bar": {f.key: f.rule for f in _BAR_FIELDS},
}
_TOP_KEYS = frozenset({"name", "body", "unit", "anti_roll_bar", "electronics"})
_ELECTRONICS_FIELDS = file_fields("electronics")
_ELECTRONICS_KEYS = frozenset({f.key for f in _ELECTRONICS_FIELDS} | {"storage"})
# [electronics.storage] kinds: kind name -> (type, its fields).
_STORAGE = {cls.kind: (cls, file_fields(cls.kind)) for cls in (Battery, Supercapacitor)}
# Harvester keys that model a diode bridge into a fixed battery, which the converter replaces.
_NOT_WITH_ELECTRONICS = ("diode_drop", "battery_voltage")
_BAR_KEYS = frozenset({"units", "stiffness"})
_BODY_KEYS = frozenset(f.key for f in _BODY_FIELDS)
_UNIT_KEYS = frozenset({"name", "harvester"} | {f.key for f in _UNIT_FIELDS})
# The one boolean key of a harvester table (rotary form only).
_RECTIFIER_KEY = "motion_rectifier"
_NOT_WITH_RECTIFIER = ("inductance", "diode_drop", "battery_voltage")
_HARVESTER_KEYS = frozenset(f.key for f in _HARVESTER_FIELDS) | {_RECTIFIER_KEY}


class VehicleFileError(DataFileError):
    """A vehicle file (or parsed dict) with problems (an ``InputError``).

    Parameters
    ----------
    path : str
        The file (or source name) the problems were found in.
    problems : list of str
        Every problem found, each naming the unit and key.
    """


def _number(table: dict, field: Field, where: str, problems: list[str]) -> float | None:
    """The key's value as a finite float obeying the field's sign rule (a bool for a FLAG
    field), else None (reported)."""
    if field.key not in table:
        if field.required:
            problems.append(f'{where}: missing key "{field.key}"')
        return None
    value = table[field.key]
    prefix = f'{where}: key "{field.key}"'
    if field.rule == FLAG:
        if not isinstance(value, bool):
            problems.append(f"{prefix}: must be true or false, got {describe(value)}")
            return None
        return value
    # bool is a subclass of int in Python, but true/false are not numbers in a vehicle file.
    if isinstance(value, bool) or not isinstance(value, int | float):
        problems.append(f"{prefix}: must be a number, got {describe(value)}")
        return None
    try:
        number = float(value)
    except OverflowError:  # an integer beyond the float range
        number = math.inf
    if not math.isfinite(number):
        problems.append(f"{prefix}: must be finite, got {describe(value)}")
        return None
    if not sign_ok(field.rule, number):
        problems.append(f"{prefix}: must be {field.rule}, got {describe(value)}")
        return None
    return number


def _name(table: dict, where: str, default: str, problems: list[str]) -> str | None:
    if "name" not in table:
        return default
    value = table["name"]
    if not isinstance(value, str) or not value.strip():
        problems.append(f'{where}: key "name": must be a non-empty string, got {describe(value)}')
        return None
    return value


def _numbers(table: dict, fields: tuple[Field, ...], where: str, problems: list[str]):
    """{key: float or None} for the fields; None when absent (optional) or invalid (reported)."""
    return {f.key: _number(table, f, where, problems) for f in fields}


def _complete(values: dict, fields: tuple[Field, ...], table: dict) -> bool:
    """True if every field that is required or present in ``table`` parsed to a number."""
    return all(values[f.key] is not None for f in fields if f.required or f.key in table)


def _parse_body(data: dict, problems: list[str]) -> Body | None:
    table = required_table(data, "body", 'keys "mass", "roll_inertia", "pitch_inertia"', problems)
    if table is None:
        return None
    check_keys(table, _BODY_KEYS, "body", problems)
    values = _numbers(table, _BODY_FIELDS, "body", problems)
    return Body(**values) if _complete(values, _BODY_FIELDS, table) else None


@dataclass(frozen=True)
class _UnitRead:
    """What the per-unit pass learned, for the whole-vehicle checks."""

    label: str  # 'unit 2 ("front left")' for messages
    unit: Unit | None  # None if the unit had problems
    position: tuple[float, float] | None
    has_inductance: bool


def _parse_harvester(unit: dict, where: str, problems: list[str]) -> tuple[Harvester | None, bool]:
    """The unit's [unit.harvester] table (None if absent or bad) and whether it gives L."""
    if "harvester" not in unit:
        return None, False
    table = toml_table(unit, "harvester", where, "[unit.harvester]", problems)
    if table is None:
        return None, False
    sub_where = f"{where}, harvester"
    check_keys(table, _HARVESTER_KEYS, sub_where, problems)
    misplaced = sorted(set(table) & _UNIT_KEYS)
    if misplaced:  # a common TOML slip, worth its own explanation
        problems.append(
            f"{where}: unit keys {', '.join(misplaced)} are inside [unit.harvester]; every key "
            "after a table header belongs to that table, so write the unit's own keys before "
            "[unit.harvester]"
        )
    values = _numbers(table, _HARVESTER_FIELDS, sub_where, problems)
    # The form keys given must be exactly those of one kind (harvester.KINDS).
    given = [key for key in _FORM_KEYS if key in table]
    kind = next((k for k in HARVESTER_KINDS.values() if set(k.keys) == set(given)), None)
    if kind is None:
        got = ", ".join(f'"{k}"' for k in given) or "neither"
        problems.append(f"{sub_where}: give exactly one form: {_FORMS}; got {got}")
        return None, "inductance" in table
    for key in ("diode_drop", "battery_voltage"):
        if values[key] is None:
            values[key] = 0.0
    rectifier = table.get(_RECTIFIER_KEY, False)
    if not isinstance(rectifier, bool):
        problems.append(
            f'{sub_where}: "{_RECTIFIER_KEY}" must be true or false, got {describe(rectifier)}'
        )
    elif rectifier and kind.name != "rotary":
        problems.append(
            f'{sub_where}: "{_RECTIFIER_KEY}" needs the rotary form (a flywheel to rectify '
            "onto: torque_constant, transmission_ratio, rotor_inertia)"
        )
    elif rectifier and any(k in table for k in _NOT_WITH_RECTIFIER):
        problems.append(
            f'{sub_where}: a "{_RECTIFIER_KEY}" unit generates straight into its load '
            f"(inductance neglected, no diode bridge): drop {', '.join(_NOT_WITH_RECTIFIER)}"
        )
    else:
        values[_RECTIFIER_KEY] = rectifier
    harvester = Harvester(**values) if _complete(values, _HARVESTER_FIELDS, table) else None
    return harvester, "inductance" in table


def _parse_unit(index: int, table: object, problems: list[str]) -> _UnitRead:
    where = f"unit {index}"
    if not isinstance(table, dict):
        problems.append(f"{where}: must be a table ([[unit]]), got {describe(table)}")
        return _UnitRead(where, None, None, False)
    n_before = len(problems)
    name = _name(table, where, f"unit {index}", problems)
    if name is not None and "name" in table:
        where = f"{where} ({toml_string(name)})"
    check_keys(table, _UNIT_KEYS, where, problems)
    values = _numbers(table, _UNIT_FIELDS, where, problems)

    harvester, has_inductance = _parse_harvester(table, where, problems)
    forms = ("harvester_damping" in table) + ("harvester" in table)
    if forms != 1:
        got = "both" if forms == 2 else "neither"
        problems.append(
            f'{where}: give exactly one of "harvester_damping" (N s/m) or a [unit.harvester] '
            f"table (electrical form), got {got}"
        )
    stops = [k for k in _STOP_KEYS if k in table]
    if stops and len(stops) < len(_STOP_KEYS):
        missing = ", ".join(f'"{k}"' for k in _STOP_KEYS if k not in table)
        problems.append(
            f"{where}: bump and rebound stops need all three of "
            f"{', '.join(repr(k) for k in _STOP_KEYS)}; missing {missing}"
        )
    if values["motion_ratio"] is None and "motion_ratio" not in table:
        values["motion_ratio"] = 1.0
    position = None
    if values["x"] is not None and values["y"] is not None:
        position = (values["x"], values["y"])
    if len(problems) > n_before:
        return _UnitRead(where, None, position, has_inductance)
    if harvester is not None:
        try:
            values["harvester_damping"] = harvester.damping
        except OverflowError:  # (B l)^2 beyond the float range
            problems.append(f"{where}: harvester damping (B l)^2 / (R + r) overflows")
            return _UnitRead(where, None, position, has_inductance)
    return _UnitRead(
        where, Unit(name=name, harvester=harvester, **values), position, has_inductance
    )


def _check_inductance(reads: list[_UnitRead], problems: list[str]) -> None:
    """The RL-circuit model adds a current state to every unit or to none."""
    with_l = [r for r in reads if r.has_inductance]
    if not with_l:
        return
    for r in reads:
        if not r.has_inductance:
            problems.append(
                f"{r.label}: no harvester inductance, but {with_l[0].label} gives one; the "
                "RL-circuit model is all-or-nothing: every unit must use the electrical form "
                '[unit.harvester] with an "inductance", or no unit may give one'
            )


def _check_layout(reads: list[_UnitRead], problems: list[str]) -> None:
    """Units must not share a point, and at least 3 must be off a common line."""
    placed = [r for r in reads if r.position is not None]
    if len(placed) < 2:
        return
    points = np.array([r.position for r in placed])
    # In units of the largest coordinate, so distances cannot overflow (positions of 1e300 m
    # are reported by the magnitude bounds, not as false "same point" pairs).
    points = points / (float(np.abs(points).max()) or 1.0)
    size = float(np.max(np.linalg.norm(points[:, None, :] - points[None, :, :], axis=-1)))
    tol = _LAYOUT_RTOL * size
    for i, j in itertools.combinations(range(len(placed)), 2):
        if np.linalg.norm(points[i] - points[j]) <= tol:
            x, y = placed[i].position
            problems.append(
                f"{placed[i].label} and {placed[j].label} are at the same point "
                f"(x = {x!r} m, y = {y!r} m)"
            )
    # Only a complete layout can be judged for collinearity (a bad unit might break the line).
    if len(placed) < len(reads) or len(reads) < 3:
        return
    centred = points - points.mean(axis=0)
    normal = np.linalg.svd(centred)[2][-1]  # direction of least spread
    if float(np.max(np.abs(centred @ normal))) <= tol:
        problems.append(
            f"all {len(reads)} unit positions lie on one straight line in the x-y plane; the "
            "body would be free to roll or pitch about that line (no stiffness against it): "
            "place at least 3 units off a common line"
        )


def _parse_bars(data: dict, n_units: int, problems: list[str]) -> tuple[AntiRollBar, ...]:
    """The [[anti_roll_bar]] tables: units = [i, j] (1-based, distinct), stiffness > 0."""
    if "anti_roll_bar" not in data:
        return ()
    tables = data["anti_roll_bar"]
    if not isinstance(tables, list):
        problems.append(
            'top level: key "anti_roll_bar": must be an array of tables ([[anti_roll_bar]]), '
            f"got {describe(tables)}"
        )
        return ()
    bars = []
    for index, table in enumerate(tables, start=1):
        where = f"anti_roll_bar {index}"
        if not isinstance(table, dict):
            problems.append(f"{where}: must be a table ([[anti_roll_bar]]), got {describe(table)}")
            continue
        n_before = len(problems)
        check_keys(table, _BAR_KEYS, where, problems)
        values = _numbers(table, _BAR_FIELDS, where, problems)
        units = table.get("units")
        ok = (
            isinstance(units, list)
            and len(units) == 2
            and all(isinstance(i, int) and not isinstance(i, bool) for i in units)
        )
        if not ok:
            problems.append(
                f'{where}: key "units": must be two unit numbers [i, j], got {describe(units)}'
            )
        elif units[0] == units[1] or not all(1 <= i <= n_units for i in units):
            problems.append(
                f'{where}: key "units": must name two different units of 1..{n_units}, got {units}'
            )
        if len(problems) == n_before:
            bars.append(AntiRollBar(units=(units[0], units[1]), stiffness=values["stiffness"]))
    return tuple(bars)


def _parse_storage(table: dict, problems: list[str]) -> Battery | Supercapacitor | None:
    """The [electronics.storage] table: kind "battery" or "supercapacitor" and its keys."""
    where = "electronics, storage"
    kind = table.get("kind")
    if kind not in _STORAGE:
        kinds = " or ".join(f'"{k}"' for k in _STORAGE)
        problems.append(f'{where}: key "kind": must be {kinds}, got {describe(kind)}')
        return None
    cls, fields = _STORAGE[kind]
    n_before = len(problems)
    check_keys(table, frozenset({"kind"} | {f.key for f in fields}), f"{where} ({kind})", problems)
    values = _numbers(table, fields, where, problems)
    if len(problems) > n_before:
        return None
    if kind == "supercapacitor" and values["initial_voltage"] > values["max_voltage"]:
        problems.append(
            f'{where}: "initial_voltage" {values["initial_voltage"]!r} V exceeds "max_voltage" '
            f"{values['max_voltage']!r} V"
        )
        return None
    return cls(**values)


def _parse_electronics(
    data: dict, reads: list[_UnitRead], problems: list[str]
) -> Electronics | None:
    """The optional [electronics] table; every unit must then be a coil with a plain load."""
    if "electronics" not in data:
        return None
    table = toml_table(data, "electronics", "top level", "[electronics]", problems)
    if table is None:
        return None
    n_before = len(problems)
    check_keys(table, _ELECTRONICS_KEYS, "electronics", problems)
    values = _numbers(table, _ELECTRONICS_FIELDS, "electronics", problems)
    storage = None
    if "storage" not in table:
        problems.append('electronics: missing table [electronics.storage] (kind = "battery" ...)')
    else:
        sub = toml_table(table, "storage", "electronics", "[electronics.storage]", problems)
        storage = None if sub is None else _parse_storage(sub, problems)
    # The converter emulates R for a coil: it needs the coil's current, so the electrical form.
    for r in reads:
        if r.unit is None:
            continue
        h = r.unit.harvester
        if h is None:
            problems.append(
                f"{r.label}: [electronics] converts a coil's power, but this unit gives only "
                '"harvester_damping": give it a [unit.harvester] table (electrical form)'
            )
        elif h.diode_drop or h.battery_voltage:
            problems.append(
                f"{r.label}, harvester: with [electronics] the converter replaces the diode "
                f"bridge and battery: drop {', '.join(_NOT_WITH_ELECTRONICS)}"
            )
    if len(problems) > n_before or storage is None:
        return None
    return Electronics(storage=storage, **values)


# --- Magnitude bounds: what no vehicle has -----------------------------------------------------
# Each bound is a range for value / reference, the reference made of other keys of the file
# (the body mass, the unit's own masses and stiffnesses), so it scales with the vehicle: a toy
# model and a mining truck both pass, a tire 10^9 times stiffer than its wheel needs does not.
# The ranges are far outside any real vehicle and well inside what double precision resolves;
# docs/model.md ("Magnitude bounds") lists them. New keys get a row here.


@dataclass(frozen=True)
class _Bound:
    """low <= value / reference <= high for key ``key`` of ``table`` (body/unit/harvester/bar).

    reference(body, unit) is in the key's SI unit divided by ``ratio_si``; ``meaning`` says
    what the ratio is. low = 0 admits a zero value (dampings, coil resistance)."""

    table: str
    key: str
    low: float
    high: float
    ratio_si: str
    meaning: str
    reference: Callable[[Body, Unit], float] | None = None  # None: an absolute bound


_MAGNITUDE_BOUNDS = (
    _Bound("body", "mass", 1e-2, 1e7, "kg", "body mass"),
    _Bound("body", "roll_inertia", 1e-6, 1e4, "m^2", "J_X / M", lambda b, u: b.mass),
    _Bound("body", "pitch_inertia", 1e-6, 1e4, "m^2", "J_Y / M", lambda b, u: b.mass),
    _Bound("unit", "x", -1e4, 1e4, "m", "position"),
    _Bound("unit", "y", -1e4, 1e4, "m", "position"),
    _Bound("unit", "unsprung_mass", 1e-6, 1e2, "", "m / M", lambda b, u: b.mass),
    _Bound("unit", "spring_stiffness", 1e-3, 1e9, "s^-2", "K / M", lambda b, u: b.mass),
    _Bound("unit", "tire_stiffness", 1e-3, 1e11, "s^-2", "k / m", lambda b, u: u.unsprung_mass),
    _Bound(
        "unit",
        "harvester_damping",
        0.0,
        1e4,
        "",
        "C / sqrt(K m)",
        lambda b, u: math.sqrt(u.spring_stiffness) * math.sqrt(u.unsprung_mass),
    ),
    _Bound(
        "unit",
        "tire_damping",
        0.0,
        1e4,
        "",
        "c / sqrt(k m)",
        lambda b, u: math.sqrt(u.tire_stiffness) * math.sqrt(u.unsprung_mass),
    ),
    _Bound("unit", "motion_ratio", 1e-2, 1e2, "", "motion ratio"),
    _Bound("unit", "jounce_travel", 1e-6, 1e2, "m", "stop clearance"),
    _Bound("unit", "rebound_travel", 1e-6, 1e2, "m", "stop clearance"),
    # Stops of 1e-6 m at k_s / m = 1e12 s^-2 took 395 s to simulate a bump (1e10: 48 s, 1e9:
    # 13 s); real bump stops are below 1e5 s^-2.
    _Bound("unit", "stop_stiffness", 1e-3, 1e9, "s^-2", "k_s / m", lambda b, u: u.unsprung_mass),
    _Bound("unit", "tire_radius", 1e-3, 1e1, "m", "tire radius"),
    # A bar couples two wheels: against the lighter one's mass, as the tire (1e15 N/m ran for
    # more than 10 minutes, 1e300 N/m made the static stiffness singular).
    _Bound(
        "anti_roll_bar", "stiffness", 0.0, 1e11, "s^-2", "k_bar / m", lambda b, u: u.unsprung_mass
    ),
    _Bound("harvester", "flux_length", 1e-6, 1e6, "T m", "B l"),
    _Bound("harvester", "torque_constant", 1e-6, 1e6, "N m/A", "k_tau"),
    _Bound("harvester", "transmission_ratio", 1e-3, 1e7, "rad/m", "n"),
    _Bound(
        "harvester",
        "rotor_inertia",
        0.0,
        1e3,
        "",
        "inertance J n^2 / m",
        lambda b, u: (
            u.unsprung_mass / u.harvester.transmission_ratio / u.harvester.transmission_ratio
        ),
    ),
    _Bound("harvester", "diode_drop", 0.0, 1e3, "V", "V_d"),
    _Bound("harvester", "battery_voltage", 0.0, 1e5, "V", "V_b"),
    _Bound("harvester", "coil_resistance", 0.0, 1e9, "ohm", "r"),
    _Bound("harvester", "load_resistance", 1e-9, 1e9, "ohm", "R"),
    _Bound(
        "harvester",
        "inductance",
        1e-9,
        1e3,
        "s",
        "coil time constant L / (R + r)",
        lambda b, u: u.harvester.load_resistance + u.harvester.coil_resistance,
    ),
    # Electronics: absolute bounds (a converter and store of one vehicle, in W, ohm, V, F).
    _Bound("electronics", "converter_quiescent_power", 0.0, 1e5, "W", "quiescent power"),
    _Bound("electronics", "converter_series_resistance", 0.0, 1e6, "ohm", "r_s"),
    _Bound("electronics", "controller_power", 0.0, 1e5, "W", "controller power"),
    _Bound("battery", "voltage", 1e-3, 1e5, "V", "battery voltage"),
    _Bound("battery", "internal_resistance", 0.0, 1e6, "ohm", "internal resistance"),
    _Bound("battery", "capacity_wh", 1e-6, 1e9, "W h", "capacity"),
    _Bound("battery", "initial_soc", 0.0, 1.0, "", "state of charge"),
    _Bound("supercapacitor", "capacitance", 1e-9, 1e7, "F", "capacitance"),
    _Bound("supercapacitor", "esr", 0.0, 1e6, "ohm", "ESR"),
    _Bound("supercapacitor", "initial_voltage", 1e-6, 1e5, "V", "initial voltage"),
    _Bound("supercapacitor", "max_voltage", 1e-3, 1e5, "V", "rated voltage"),
)


def _check_magnitudes(
    body: Body | None,
    reads: list[_UnitRead],
    bars: tuple[AntiRollBar, ...],
    electronics: Electronics | None,
    problems: list[str],
) -> None:
    """Report every parsed value outside its ``_MAGNITUDE_BOUNDS`` range, with the ratio."""
    units = [(r.label, r.unit) for r in reads if r.unit is not None]
    read = [r.unit for r in reads]
    owners = {
        "body": [] if body is None else [("body", body, None)],
        "unit": [(label, u, u) for label, u in units],
        "harvester": [(f"{label}, harvester", u.harvester, u) for label, u in units if u.harvester],
        "anti_roll_bar": [
            (f"anti_roll_bar {i}", bar, min(pair, key=lambda u: u.unsprung_mass))
            for i, bar in enumerate(bars, start=1)
            if None not in (pair := [read[j - 1] for j in bar.units])
        ],
        "electronics": [] if electronics is None else [("electronics", electronics, None)],
    }
    for kind in _STORAGE:
        owners[kind] = []
        if electronics is not None and electronics.storage.kind == kind:
            owners[kind] = [("electronics, storage", electronics.storage, None)]
    for bound in _MAGNITUDE_BOUNDS:
        for where, owner, unit in owners[bound.table]:
            value = getattr(owner, bound.key)
            if value is None:  # an optional key the file does not give
                continue
            try:
                reference = 1.0 if bound.reference is None else bound.reference(body, unit)
            except AttributeError:  # the body it refers to had problems of its own
                continue
            with np.errstate(all="ignore"):  # huge or tiny magnitudes: inf and 0 are fine here
                ratio = np.float64(value) / np.float64(reference)
            if bound.low <= ratio <= bound.high:
                continue
            derived = (
                " (from [unit.harvester], (B l)^2 / (R + r))"
                if bound.key == "harvester_damping" and unit.harvester is not None
                else ""
            )
            problems.append(
                f'{where}: key "{bound.key}"{derived}: {value!r} is beyond what any vehicle has: '
                f"{bound.meaning} = {f'{ratio:.3g} {bound.ratio_si}'.strip()}, allowed "
                f"{bound.low:g} .. {bound.high:g} (docs/model.md, magnitude bounds)"
            )


def parse_vehicle(data: dict, source: str) -> Vehicle:
    """Validate an already-parsed vehicle file (a dict as from ``tomllib``) into a Vehicle.

    Parameters
    ----------
    data : dict
        The file's tables and keys.
    source : str
        Names the file for messages and ``Vehicle.source``; its stem is the default name.

    Returns
    -------
    Vehicle
        The validated vehicle.

    Raises
    ------
    VehicleFileError
        Listing every problem found.
    """
    problems: list[str] = []
    check_keys(data, _TOP_KEYS, "top level", problems)
    name = _name(data, "top level", PurePath(source).stem, problems)
    body = _parse_body(data, problems)

    reads: list[_UnitRead] = []
    if "unit" not in data:
        problems.append("no units: give at least 3 [[unit]] tables")
    elif not isinstance(data["unit"], list):
        problems.append(
            f'top level: key "unit": must be an array of tables ([[unit]], one per unit), '
            f"got {describe(data['unit'])}"
        )
    else:
        reads = [_parse_unit(i, t, problems) for i, t in enumerate(data["unit"], start=1)]
        if len(reads) < 3:
            problems.append(
                f"need at least 3 units (a body on fewer cannot be held in heave, roll and "
                f"pitch), got {len(reads)}"
            )
        _check_inductance(reads, problems)
        _check_layout(reads, problems)
    bars = _parse_bars(data, len(reads), problems)
    electronics = _parse_electronics(data, reads, problems)
    _check_magnitudes(body, reads, bars, electronics, problems)

    if problems:
        raise VehicleFileError(source, problems)
    return Vehicle(
        name=name,
        body=body,
        units=tuple(r.unit for r in reads),
        source=source,
        anti_roll_bars=bars,
        electronics=electronics,
    )


def load_vehicle(path: str | os.PathLike) -> Vehicle:
    """Read and validate a TOML vehicle file (docs/vehicle-file.md).

    Parameters
    ----------
    path : str or os.PathLike
        The vehicle file (SI units, ISO 8855 body axes).

    Returns
    -------
    Vehicle
        The validated vehicle; ``source`` is ``path``.

    Raises
    ------
    VehicleFileError
        The file cannot be read, is not TOML, or has problems (all of them listed).

    Examples
    --------
    >>> import regen_suspension as rs
    >>> rs.load_vehicle("examples/truck_6.toml").n_units  # doctest: +SKIP
    6
    """
    source, data = read_toml(path, VehicleFileError)
    return parse_vehicle(data, source)


@functools.cache
def paper_vehicle() -> Vehicle:
    """The paper's case study, from the packaged ``data/paper_sedan.toml``.

    Returns
    -------
    Vehicle
        The four-unit sedan of the seed paper (1440 kg body).
    """
    text = (
        resources.files("regen_suspension")
        .joinpath("data", "paper_sedan.toml")
        .read_text(encoding="utf-8")
    )
    return parse_vehicle(tomllib.loads(text), source="<built-in>")


def resolve_vehicle(path: str | os.PathLike | None) -> Vehicle:
    """The vehicle a command should use: the paper's case study for None, else the file.

    Parameters
    ----------
    path : str or os.PathLike or None
        The vehicle file, or None.

    Returns
    -------
    Vehicle
        The vehicle.

    Raises
    ------
    VehicleFileError
        The file cannot be read or has problems.
    """
    return paper_vehicle() if path is None else load_vehicle(path)


def _toml_lines(obj: object, fields: tuple[Field, ...], skip: frozenset[str] = frozenset()):
    for f in fields:
        value = getattr(obj, f.key)
        if value is not None and f.key not in skip:
            # repr of a float is the shortest string that reads back to the same float.
            text = ("true" if value else "false") if f.rule == FLAG else repr(float(value))
            yield f"{f.key} = {text}  # {f.si}"


def vehicle_to_toml(vehicle: Vehicle) -> str:
    """The vehicle as a vehicle file; :func:`load_vehicle` of it gives the same vehicle back.

    Units with a Harvester are written in the electrical form (their damping follows from it).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle to write.

    Returns
    -------
    str
        TOML text in SI units.
    """
    lines = [
        f"# Vehicle file written by regen-suspension from {vehicle.source}.",
        "# SI units; ISO 8855 body axes through the sprung mass centre (x forward, y left).",
        f"name = {toml_string(vehicle.name)}",
        "",
        "[body]",
        *_toml_lines(vehicle.body, _BODY_FIELDS),
    ]
    for i, u in enumerate(vehicle.units, start=1):
        lines += ["", f"[[unit]]  # unit {i}", f"name = {toml_string(u.name)}"]
        if u.harvester is None:
            lines += _toml_lines(u, _UNIT_FIELDS)
            continue
        if not math.isclose(u.harvester_damping, u.harvester.damping, rel_tol=1e-12):
            raise InputError(
                f"unit {i} ({u.name!r}): harvester_damping {u.harvester_damping} N s/m "
                f"disagrees with its harvester's (B l)^2/(R + r) = {u.harvester.damping} N s/m"
            )
        lines += _toml_lines(u, _UNIT_FIELDS, skip=frozenset({"harvester_damping"}))
        lines += ["[unit.harvester]", *_toml_lines(u.harvester, _HARVESTER_FIELDS)]
        if u.harvester.motion_rectifier:
            lines.append(f"{_RECTIFIER_KEY} = true")
    for i, bar in enumerate(vehicle.anti_roll_bars, start=1):
        lines += ["", f"[[anti_roll_bar]]  # bar {i}", f"units = [{bar.units[0]}, {bar.units[1]}]"]
        lines += _toml_lines(bar, _BAR_FIELDS)
    if vehicle.electronics is not None:
        storage = vehicle.electronics.storage
        lines += ["", "[electronics]", *_toml_lines(vehicle.electronics, _ELECTRONICS_FIELDS)]
        lines += ["", "[electronics.storage]", f"kind = {toml_string(storage.kind)}"]
        lines += _toml_lines(storage, _STORAGE[storage.kind][1])
    return "\n".join(lines) + "\n"

"""Vehicle description: a rigid body on N suspension units (geometry stage of the pipeline).

All quantities are SI. Axes are ISO 8855 body axes through the sprung mass centre: x forward,
y to the left, z up. Units are numbered 1..N in file order.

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
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import PurePath

import numpy as np

from . import errors
from .errors import InputError
from .tomldata import (
    NON_NEGATIVE,
    POSITIVE,
    DataFileError,
    check_keys,
    describe,
    read_toml,
    sign_ok,
    toml_string,
)
from .tomldata import table as toml_table


@dataclass(frozen=True)
class Body:
    """Sprung body. mass [kg], roll_inertia J_X [kg m^2], pitch_inertia J_Y [kg m^2]."""

    mass: float
    roll_inertia: float
    pitch_inertia: float


@dataclass(frozen=True)
class Harvester:
    """Electrical description of an electromagnetic harvester (paper Eqs. 13-18).

    flux_length B*l [T m = N/A], coil_resistance r [ohm], load_resistance R [ohm],
    inductance L [H] (None: neglected, the harvester is then the damper of Eq. 17).
    """

    flux_length: float
    coil_resistance: float
    load_resistance: float
    inductance: float | None = None

    @property
    def damping(self) -> float:
        """Equivalent damping C = (B l)^2 / (R + r) [N s/m] (Eq. 17)."""
        return self.flux_length**2 / (self.load_resistance + self.coil_resistance)

    @property
    def load_share(self) -> float:
        """Share of the harvester's dissipation collected in the load, R / (R + r) (Eq. 18)."""
        return self.load_resistance / (self.load_resistance + self.coil_resistance)


@dataclass(frozen=True)
class Unit:
    """One suspension unit: spring K and harvester C between body and unsprung mass m,
    tire k, c between unsprung mass and road.

    x, y [m] body-axis position; spring_stiffness K [N/m]; harvester_damping C [N s/m];
    unsprung_mass m [kg]; tire_stiffness k [N/m]; tire_damping c [N s/m].
    ``harvester`` is set when the file gave the electrical form; ``harvester_damping`` is then
    derived from it. Without it, the paper's limit r -> 0 applies (all dissipation collected).
    """

    name: str
    x: float
    y: float
    spring_stiffness: float
    harvester_damping: float
    unsprung_mass: float
    tire_stiffness: float
    tire_damping: float
    harvester: Harvester | None = None

    @property
    def load_share(self) -> float:
        """Share of harvester dissipation collected in the load (1 for the damper form)."""
        return 1.0 if self.harvester is None else self.harvester.load_share


@dataclass(frozen=True)
class Vehicle:
    """A named body on N >= 3 units; ``source`` names the file it came from (for messages)."""

    name: str
    body: Body
    units: tuple[Unit, ...]
    source: str = field(default="<built-in>", compare=False)

    @property
    def n_units(self) -> int:
        return len(self.units)

    def with_damping_scale(self, scale: float) -> Vehicle:
        """The same vehicle with every harvester damping multiplied by ``scale`` (>= 0).

        Electrical harvesters keep their load share; only the equivalent damping scales
        (as if B l were scaled by sqrt(scale)).
        """
        scale = errors.damping_scale("damping scale", scale)
        units = tuple(
            replace(
                u,
                harvester_damping=u.harvester_damping * scale,
                harvester=None
                if u.harvester is None
                else replace(u.harvester, flux_length=u.harvester.flux_length * scale**0.5),
            )
            for u in self.units
        )
        return replace(self, units=units)


# --- Vehicle files: schema, loader/validator, writer ------------------------------------------


# Unit layouts closer to one line than this fraction of the layout's size count as a line: the
# rotational stiffness about it scales with the squared offsets (<= 1e-12 of normal), which is
# numerically a free roll/pitch mode. The same tolerance decides "same point".
_LAYOUT_RTOL = 1e-6


@dataclass(frozen=True)
class _Field:
    """One numeric key of the schema: TOML key (= dataclass attribute), sign rule, SI unit."""

    key: str
    rule: str | None  # POSITIVE, NON_NEGATIVE or None (any finite number)
    si: str
    required: bool = True


_BODY_FIELDS = (
    _Field("mass", POSITIVE, "kg"),
    _Field("roll_inertia", POSITIVE, "kg m^2"),
    _Field("pitch_inertia", POSITIVE, "kg m^2"),
)
# harvester_damping is "required" through the either-or rule with [unit.harvester].
_UNIT_FIELDS = (
    _Field("x", None, "m, forward of the mass centre"),
    _Field("y", None, "m, to the left"),
    _Field("spring_stiffness", POSITIVE, "N/m"),
    _Field("harvester_damping", NON_NEGATIVE, "N s/m", required=False),
    _Field("unsprung_mass", POSITIVE, "kg"),
    _Field("tire_stiffness", POSITIVE, "N/m"),
    _Field("tire_damping", NON_NEGATIVE, "N s/m"),
)
_HARVESTER_FIELDS = (
    _Field("flux_length", POSITIVE, "B*l, T m = N/A"),
    _Field("coil_resistance", NON_NEGATIVE, "r, ohm"),
    _Field("load_resistance", POSITIVE, "R, ohm"),
    _Field("inductance", POSITIVE, "L, H", required=False),
)
# Sign rule of every numeric key, by table (sweep specs vary these fields within the same rules).
FIELD_RULES = {
    "body": {f.key: f.rule for f in _BODY_FIELDS},
    "unit": {f.key: f.rule for f in _UNIT_FIELDS},
    "harvester": {f.key: f.rule for f in _HARVESTER_FIELDS},
}
_TOP_KEYS = frozenset({"name", "body", "unit"})
_BODY_KEYS = frozenset(f.key for f in _BODY_FIELDS)
_UNIT_KEYS = frozenset({"name", "harvester"} | {f.key for f in _UNIT_FIELDS})
_HARVESTER_KEYS = frozenset(f.key for f in _HARVESTER_FIELDS)


class VehicleFileError(DataFileError):
    """A vehicle file (or parsed dict) with problems; ``problems`` lists all of them."""


def _number(table: dict, field: _Field, where: str, problems: list[str]) -> float | None:
    """The key's value as a finite float obeying the field's sign rule, else None (reported)."""
    if field.key not in table:
        if field.required:
            problems.append(f'{where}: missing key "{field.key}"')
        return None
    value = table[field.key]
    prefix = f'{where}: key "{field.key}"'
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


def _numbers(table: dict, fields: tuple[_Field, ...], where: str, problems: list[str]):
    """{key: float or None} for the fields; None when absent (optional) or invalid (reported)."""
    return {f.key: _number(table, f, where, problems) for f in fields}


def _complete(values: dict, fields: tuple[_Field, ...], table: dict) -> bool:
    """True if every field that is required or present in ``table`` parsed to a number."""
    return all(values[f.key] is not None for f in fields if f.required or f.key in table)


def _parse_body(data: dict, problems: list[str]) -> Body | None:
    if "body" not in data:
        problems.append('missing table [body] (keys "mass", "roll_inertia", "pitch_inertia")')
        return None
    table = toml_table(data, "body", "top level", "[body]", problems)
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


def parse_vehicle(data: dict, source: str) -> Vehicle:
    """Validate an already-parsed vehicle file (a dict as from ``tomllib``) into a Vehicle.

    ``source`` names the file for messages and ``Vehicle.source``; its stem is the default name.
    Raises VehicleFileError listing every problem found.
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

    if problems:
        raise VehicleFileError(source, problems)
    return Vehicle(name=name, body=body, units=tuple(r.unit for r in reads), source=source)


def load_vehicle(path: str | os.PathLike) -> Vehicle:
    """Read and validate a TOML vehicle file. Raises VehicleFileError (also if unreadable)."""
    source, data = read_toml(path, VehicleFileError)
    return parse_vehicle(data, source)


@functools.cache
def paper_vehicle() -> Vehicle:
    """The paper's case study (MODEL.md), from the packaged ``data/paper_sedan.toml``."""
    text = (
        resources.files("regen_suspension")
        .joinpath("data", "paper_sedan.toml")
        .read_text(encoding="utf-8")
    )
    return parse_vehicle(tomllib.loads(text), source="<built-in>")


def resolve_vehicle(path: str | os.PathLike | None) -> Vehicle:
    """The vehicle a command should use: the paper's case study for None, else the file."""
    return paper_vehicle() if path is None else load_vehicle(path)


def _toml_lines(obj: object, fields: tuple[_Field, ...], skip: frozenset[str] = frozenset()):
    for f in fields:
        value = getattr(obj, f.key)
        if value is not None and f.key not in skip:
            # repr of a float is the shortest string that reads back to the same float.
            yield f"{f.key} = {float(value)!r}  # {f.si}"


def vehicle_to_toml(vehicle: Vehicle) -> str:
    """The vehicle as a vehicle file; ``load_vehicle`` of it gives the same vehicle back.

    Units with a Harvester are written in the electrical form (their damping follows from it).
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
    return "\n".join(lines) + "\n"

"""Sweep files: a validating TOML parser that reports every problem at once.

A sweep file names a base vehicle, the parameters to vary (per unit, per axle or grouped; body
properties; speed; road class), how to sample them, the road, and the outputs wanted. The
format is documented in docs/sweeps.md. ``load_spec`` / ``parse_spec`` return a frozen
:class:`SweepSpec` or raise :class:`SweepSpecError` listing every problem, in the style of
vehicle files. ``SweepSpec.hash`` fingerprints everything that decides the results.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import asdict, dataclass
from pathlib import Path

from ... import errors
from ...errors import InputError
from ...random_road import TRACKS
from ...ride_control.active import LqrWeights
from ...roads.profiles import road_class_key
from ...roads.shaping import RoadSpectrum, check_waviness
from ...tomldata import (
    POSITIVE,
    DataFileError,
    check_keys,
    describe,
    read_toml,
    required_table,
    sign_ok,
)
from ...tomldata import table as toml_table
from ...vehicle import (
    FIELD_RULES,
    Vehicle,
    VehicleFileError,
    load_vehicle,
    paper_vehicle,
    vehicle_to_toml,
)
from ...version import __version__
from .metrics import OUTPUTS

FORMAT_VERSION = 1
"""Bumped when the meaning of a spec or the result layout changes (it is part of the hash)."""

METHODS = ("grid", "lhs", "sobol")
MAX_DESIGNS = 10**9
DEFAULT_CHUNK_SIZE = 256

UNIT_TARGETS = FIELD_RULES["unit"]
"""Unit fields a parameter may set (SI units as in vehicle files) and their sign rules."""

# The inductance is not swept: it is optional and all-or-nothing across the units.
HARVESTER_TARGETS = {k: r for k, r in FIELD_RULES["harvester"].items() if k != "inductance"}
"""Electrical harvester fields (B l in T m, r and R in ohm); the units need [unit.harvester]."""

BODY_TARGETS = FIELD_RULES["body"]
ROAD_TARGETS = {"speed": POSITIVE, "road_class": "class"}
TARGETS = {**UNIT_TARGETS, **HARVESTER_TARGETS, **BODY_TARGETS, **ROAD_TARGETS}

KINDS = ("range", "scale", "values", "scales")
"""How a parameter gives its levels: absolute or relative (x base value), interval or list."""

_TOP_KEYS = frozenset({"base_vehicle", "sampling", "parameter", "road", "outputs", "lqr", "pareto"})
_SAMPLING_KEYS = frozenset({"method", "samples", "seed"})
_PARAMETER_KEYS = frozenset({"name", "target", "units", "axle", "points", *KINDS})
_ROAD_KEYS = frozenset(
    {"road_class", "speed", "tracks", "wheelbase_delay", "band", "waviness", "road_psd"}
)
_OUTPUT_KEYS = frozenset({"metrics", "chunk_size"})
RESERVED_COLUMNS = frozenset({"design_id"})


class SweepSpecError(DataFileError):
    """A sweep file (or parsed dict) with problems; ``problems`` lists all of them."""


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
class Sampling:
    """``method`` grid | lhs | sobol; ``samples`` and ``seed`` for lhs and sobol only."""

    method: str
    samples: int | None = None
    seed: int | None = None


@dataclass(frozen=True)
class Road:
    """The random road (``random_road.RoadSpec``): ISO 8608 class and speed [m/s] where the
    parameters do not sweep them; ``tracks`` independent | identical | coherent;
    ``wheelbase_delay``; ``band`` (n1, n2) [cycles/m] band-limits the road velocity, None is
    the unbanded spectrum; ``waviness`` w of the class's law (1 < w <= 4, default 2: white
    road velocity); ``road_psd`` a measured spectrum (``roads.shaping.RoadSpectrum``, read from
    the file the key names, relative to the spec) instead of a class.
    """

    road_class: str | None
    speed: float | None
    tracks: str = "independent"
    wheelbase_delay: bool = False
    band: tuple[float, float] | None = None
    waviness: float = 2.0
    road_psd: RoadSpectrum | None = None

    def canonical(self) -> dict:
        """The road's part of a spec's canonical form (the spectrum keys only when set, so
        that the hashes of w = 2 class roads stay as they were)."""
        out = {
            "road_class": self.road_class,
            "speed": self.speed,
            "tracks": self.tracks,
            "wheelbase_delay": self.wheelbase_delay,
            "band": None if self.band is None else list(self.band),
        }
        if self.waviness != 2.0:
            out["waviness"] = self.waviness
        if self.road_psd is not None:
            out["road_psd"] = [list(self.road_psd.table_n), list(self.road_psd.table_psd)]
        return out


@dataclass(frozen=True)
class Pareto:
    """Objectives for the front: output column -> "min" or "max" (not part of the hash)."""

    objectives: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep. ``source`` names the file; ``base_vehicle_file`` the vehicle file."""

    source: str
    base_vehicle: Vehicle
    base_vehicle_file: str | None
    sampling: Sampling
    parameters: tuple[Parameter, ...]
    road: Road
    metrics: tuple[str, ...]
    chunk_size: int
    pareto: Pareto | None = None
    lqr_weights: LqrWeights = LqrWeights()

    @property
    def n_designs(self) -> int:
        if self.sampling.method == "grid":
            return math.prod(_grid_size(p) for p in self.parameters)
        return self.sampling.samples

    @property
    def n_chunks(self) -> int:
        return -(-self.n_designs // self.chunk_size)

    def chunk_range(self, chunk: int) -> range:
        """Design ids of chunk ``chunk`` (0-based): a contiguous block of ``chunk_size``."""
        if not 0 <= chunk < self.n_chunks:
            raise InputError(f"chunk {chunk} out of range 0..{self.n_chunks - 1}")
        start = chunk * self.chunk_size
        return range(start, min(start + self.chunk_size, self.n_designs))

    @property
    def output_columns(self) -> tuple[str, ...]:
        n = self.base_vehicle.n_units
        return tuple(c for m in self.metrics for c in OUTPUTS[m].columns(n))

    def canonical(self) -> dict:
        """Everything that decides the results, as plain JSON data (pareto is left out)."""
        return {
            "format": FORMAT_VERSION,
            "version": __version__,
            "base_vehicle": vehicle_to_toml(self.base_vehicle).split("\n", 1)[1],
            "sampling": {
                "method": self.sampling.method,
                "samples": self.sampling.samples,
                "seed": self.sampling.seed,
            },
            "parameters": [p.canonical() for p in self.parameters],
            "road": self.road.canonical(),
            "metrics": list(self.metrics),
            "chunk_size": self.chunk_size,
            "lqr_weights": asdict(self.lqr_weights),
        }

    @property
    def hash(self) -> str:
        """SHA-256 (hex) of the canonical JSON: same spec and base vehicle, same hash."""
        text = json.dumps(self.canonical(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


def _grid_size(p: Parameter) -> int:
    return p.points if p.continuous else len(p.levels)


# --- parsing ---------------------------------------------------------------------------------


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


def _parse_sampling(data: dict, problems: list[str]) -> Sampling | None:
    table = required_table(data, "sampling", 'key "method": "grid", "lhs" or "sobol"', problems)
    if table is None:
        return None
    check_keys(table, _SAMPLING_KEYS, "sampling", problems)
    method = table.get("method")
    if method not in METHODS:
        problems.append(
            f'sampling: key "method": must be one of "grid", "lhs", "sobol", got '
            f"{'nothing' if method is None else describe(method)}"
        )
        return None
    if method == "grid":
        extra = sorted(set(table) & {"samples", "seed"})
        if extra:
            problems.append(
                f"sampling: {', '.join(extra)} apply to lhs and sobol only; a grid has every "
                'combination of the parameters\' levels (set "points" per range parameter)'
            )
            return None
        return Sampling("grid")
    n_before = len(problems)
    for key in ("samples", "seed"):
        if key not in table:
            problems.append(f'sampling: method "{method}" needs an integer "{key}"')
    if len(problems) > n_before:
        return None
    samples = integer_key(table, "samples", "sampling", 1, problems)
    seed = integer_key(table, "seed", "sampling", 0, problems)
    if samples is not None and samples > MAX_DESIGNS:
        problems.append(f'sampling: key "samples": at most {MAX_DESIGNS}, got {samples}')
    if method == "sobol" and samples is not None and samples & (samples - 1):
        lower = 1 << (samples.bit_length() - 1)
        problems.append(
            f'sampling: key "samples": Sobol points keep their balance only in powers of 2, '
            f'got {samples} (use {lower} or {2 * lower}, or method = "lhs")'
        )
    if len(problems) > n_before:
        return None
    return Sampling(method, samples, seed)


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
            form = "linear" if target == "flux_length" else "rotary"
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
    """The [road] table; a relative ``road_psd`` file is taken relative to ``source``."""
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
    tracks = table.get("tracks", "independent")
    if tracks not in TRACKS:
        problems.append(
            f'road: key "tracks": must be one of {", ".join(TRACKS)}, got {describe(tracks)}'
        )
    delay = table.get("wheelbase_delay", False)
    if not isinstance(delay, bool):
        problems.append(
            f'road: key "wheelbase_delay": must be true or false, got {describe(delay)}'
        )
    band = table.get("band")
    if band is not None:
        ok = isinstance(band, list) and len(band) == 2
        values = [finite_number(b, 'road: key "band"', problems) for b in band] if ok else []
        if not ok:
            problems.append(f'road: key "band": must be [n1, n2] in cycles/m, got {describe(band)}')
        elif None not in values:
            band = _checked(errors.spatial_band, 'road: key "band"', values, problems)
    waviness, road_psd = _parse_spectrum(table, road_class, source, problems)
    if len(problems) > n_before:
        return None
    return Road(road_class, speed, tracks, delay, band, waviness, road_psd)


def _parse_spectrum(table: dict, road_class, source: str, problems: list[str]):
    """(waviness, road_psd) of the [road] table, problems appended."""
    waviness = 2.0
    if "waviness" in table:
        value = finite_number(table["waviness"], 'road: key "waviness"', problems)
        if value is not None:
            waviness = _checked(
                lambda _, w: check_waviness(w), 'road: key "waviness"', value, problems
            )
    road_psd = None
    if "road_psd" in table:
        value = table["road_psd"]
        if not isinstance(value, str):
            problems.append(f'road: key "road_psd": must be a file name, got {describe(value)}')
        elif road_class is not None or "waviness" in table:
            problems.append('road: give "road_class" (and "waviness") or "road_psd", not both')
        else:
            try:
                road_psd = RoadSpectrum.from_file(Path(source).parent / value)
            except InputError as err:
                problems.append(f'road: key "road_psd": {err}')
    return waviness, road_psd


def _check_road_complete(road: Road, params: list[Parameter], problems: list[str]) -> None:
    swept = {p.target for p in params}
    if road.road_psd is not None and "road_class" in swept:
        problems.append('road: a "road_psd" road has no class to sweep')
    if road.road_class is None and road.road_psd is None and "road_class" not in swept:
        problems.append(
            'road: give "road_class" ("A".."H"), "road_psd" (a PSD table) or sweep target '
            '"road_class"'
        )
    if road.speed is None and "speed" not in swept:
        problems.append('road: give "speed" (m/s) or sweep target "speed"')


def _parse_outputs(data: dict, problems: list[str]) -> tuple[tuple[str, ...], int] | None:
    table = required_table(data, "outputs", 'key "metrics": a list of output names', problems)
    if table is None:
        return None
    check_keys(table, _OUTPUT_KEYS, "outputs", problems)
    metrics = table.get("metrics")
    known = ", ".join(OUTPUTS)
    if not isinstance(metrics, list) or not metrics:
        problems.append(f'outputs: key "metrics": must be a non-empty array of: {known}')
        return None
    bad = [m for m in metrics if m not in OUTPUTS]
    if bad:
        problems.append(f"outputs: unknown metrics {', '.join(map(describe, bad))} ({known})")
        return None
    if len(set(metrics)) < len(metrics):
        problems.append('outputs: key "metrics": lists a metric twice')
        return None
    chunk_size = DEFAULT_CHUNK_SIZE
    if "chunk_size" in table:
        chunk_size = integer_key(table, "chunk_size", "outputs", 1, problems)
        if chunk_size is None:
            return None
    # Fixed output order whatever the file's order, so columns do not depend on it.
    return tuple(m for m in OUTPUTS if m in metrics), chunk_size


def _parse_pareto(data: dict, columns: set[str], problems: list[str]) -> Pareto | None:
    if "pareto" not in data:
        return None
    table = toml_table(data, "pareto", "top level", "[pareto]", problems)
    if table is None:
        return None
    if set(table) != {"objectives"} or not isinstance(table["objectives"], dict):
        problems.append('pareto: expected one key "objectives", a table of column = "min" or "max"')
        return None
    objectives = table["objectives"]
    for column, sense in objectives.items():
        if column not in columns:
            problems.append(f'pareto: objective "{column}" is not a result column')
        if sense not in ("min", "max"):
            problems.append(f'pareto: objective "{column}": must be "min" or "max"')
    if len(objectives) < 2:
        problems.append("pareto: a front needs at least 2 objectives")
    return Pareto(tuple(objectives.items()))


def _parse_lqr(data: dict, metrics: tuple[str, ...], problems: list[str]) -> LqrWeights:
    """LQR weights from [lqr] (``active.LqrWeights`` fields; defaults for the rest)."""
    if "lqr" not in data:
        return LqrWeights()
    table = toml_table(data, "lqr", "top level", "[lqr]", problems)
    if table is None:
        return LqrWeights()
    if "lqr_comparison" not in metrics:
        problems.append('lqr: weights apply to the "lqr_comparison" metric, which is not listed')
    check_keys(table, frozenset(LqrWeights.names()), "lqr", problems)
    values = {}
    for key in set(table) & set(LqrWeights.names()):
        number = finite_number(table[key], f'lqr: key "{key}"', problems)
        if number is not None:
            values[key] = number
    try:
        return LqrWeights(**values)
    except ValueError as err:
        problems.append(f"lqr: {err}")
        return LqrWeights()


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
        return load_vehicle(path), os.fspath(path)
    except VehicleFileError as err:
        problems += [f"base vehicle {p}" for p in (f"{err.path}: {q}" for q in err.problems)]
        return None, None


def parse_spec(data: dict, source: str) -> SweepSpec:
    """Validate an already-parsed sweep file (a dict as from ``tomllib``) into a SweepSpec.

    ``source`` names the file for messages; a relative ``base_vehicle`` is taken relative to
    its folder. Raises SweepSpecError listing every problem found.
    """
    problems: list[str] = []
    check_keys(data, _TOP_KEYS, "top level", problems)
    vehicle, vehicle_file = resolve_base(data, source, problems)
    sampling = _parse_sampling(data, problems)
    road = parse_road(data, problems, source)
    raw = data.get("parameter")
    if raw is None:
        problems.append("no parameters: give at least one [[parameter]] table")
        raw = []
    elif not isinstance(raw, list):
        problems.append(f'top level: key "parameter": must be [[parameter]] tables, got {raw!r}')
        raw = []
    params: list[Parameter] = []
    if vehicle is not None and sampling is not None and road is not None:
        for i, table in enumerate(raw, start=1):
            p = parse_parameter(i, table, vehicle, road, sampling.method, problems)
            if p is not None:
                params.append(p)
        if len(params) == len(raw):
            check_overlaps(params, vehicle, problems)
            _check_road_complete(road, params, problems)
    outputs = _parse_outputs(data, problems)
    if problems or outputs is None:
        raise SweepSpecError(source, problems)
    spec = SweepSpec(
        source, vehicle, vehicle_file, sampling, tuple(params), road, *outputs, pareto=None
    )
    reserved = RESERVED_COLUMNS | set(spec.output_columns)
    for p in params:
        if p.name in reserved:
            problems.append(f'parameter "{p.name}": the name is a reserved result column')
    if spec.n_designs > MAX_DESIGNS:
        problems.append(f"the grid has {spec.n_designs} designs, more than {MAX_DESIGNS}")
    pareto = _parse_pareto(data, reserved | {p.name for p in params}, problems)
    weights = _parse_lqr(data, outputs[0], problems)
    if problems:
        raise SweepSpecError(source, problems)
    return SweepSpec(
        source,
        vehicle,
        vehicle_file,
        sampling,
        tuple(params),
        road,
        *outputs,
        pareto=pareto,
        lqr_weights=weights,
    )


def load_spec(path: str | os.PathLike) -> SweepSpec:
    """Read and validate a TOML sweep file (docs/sweeps.md).

    Parameters
    ----------
    path : str or os.PathLike
        The sweep file.

    Returns
    -------
    SweepSpec
        The validated spec.

    Raises
    ------
    SweepSpecError
        The file cannot be read or has problems (an ``InputError``).
    """
    source, data = read_toml(path, SweepSpecError)
    return parse_spec(data, source)

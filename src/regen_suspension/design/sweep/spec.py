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

from ...errors import InputError
from ...ride_control.active import LqrWeights
from ...tomldata import (
    DataFileError,
    check_keys,
    describe,
    read_toml,
    required_table,
)
from ...tomldata import table as toml_table
from ...vehicle import (
    Vehicle,
    vehicle_to_toml,
)
from ...version import __version__
from ..spec_fields import (
    Parameter,
    Road,
    check_overlaps,
    finite_number,
    integer_key,
    parse_parameter,
    parse_road,
    resolve_base,
    table_array,
)
from .metrics import OUTPUTS

__all__ = [
    "FORMAT_VERSION",
    "METHODS",
    "Pareto",
    "Parameter",
    "Road",
    "Sampling",
    "SweepSpec",
    "SweepSpecError",
    "load_spec",
    "parse_spec",
]

FORMAT_VERSION = 1
"""Bumped when the meaning of a spec or the result layout changes (it is part of the hash)."""

METHODS = ("grid", "lhs", "sobol")
MAX_DESIGNS = 10**9
DEFAULT_CHUNK_SIZE = 256

_TOP_KEYS = frozenset({"base_vehicle", "sampling", "parameter", "road", "outputs", "lqr", "pareto"})
_SAMPLING_KEYS = frozenset({"method", "samples", "seed"})
_OUTPUT_KEYS = frozenset({"metrics", "chunk_size"})
RESERVED_COLUMNS = frozenset({"design_id"})


class SweepSpecError(DataFileError):
    """A sweep file (or parsed dict) with problems (an ``InputError``).

    ``problems`` lists all of them.

    Parameters
    ----------
    path : str
        The file (or source name) the problems were found in.
    problems : list of str
        Every problem found.
    """


@dataclass(frozen=True)
class Sampling:
    """``method`` grid | lhs | sobol; ``samples`` and ``seed`` for lhs and sobol only."""

    method: str
    samples: int | None = None
    seed: int | None = None


@dataclass(frozen=True)
class Pareto:
    """Objectives for the front: output column -> "min" or "max" (not part of the hash)."""

    objectives: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep (docs/sweeps.md).

    Attributes
    ----------
    source : str
        The sweep file.
    base_vehicle : Vehicle
        The vehicle the parameters change.
    base_vehicle_file : str or None
        Its file (None: the built-in sedan).
    sampling : Sampling
        How the designs are drawn (grid, Latin hypercube, Sobol).
    parameters : tuple of Parameter
        The swept parameters and their ranges (SI).
    road : Road
        The random road.
    metrics : tuple of str
        The result columns.
    chunk_size : int
        Designs per chunk.
    pareto : Pareto or None
        Pareto objectives, if any.
    lqr_weights : LqrWeights
        Weights of the LQR metrics.
    """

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
            "road": {
                "road_class": self.road.road_class,
                "speed": self.road.speed,
                **self.road.as_dict(),
            },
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


def parse_spec(data: dict, source: str) -> SweepSpec:
    """Validate an already-parsed sweep file (a dict as from ``tomllib``) into a SweepSpec.

    Parameters
    ----------
    data : dict
        The file's tables and keys.
    source : str
        Names the file for messages; a relative ``base_vehicle`` is taken relative to its
        folder.

    Returns
    -------
    SweepSpec
        The validated sweep.

    Raises
    ------
    SweepSpecError
        Listing every problem found.
    """
    problems: list[str] = []
    check_keys(data, _TOP_KEYS, "top level", problems)
    vehicle, vehicle_file = resolve_base(data, source, problems)
    sampling = _parse_sampling(data, problems)
    road = parse_road(data, problems, source)
    missing = "no parameters: give at least one [[parameter]] table"
    raw = table_array(data, "parameter", missing, problems)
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

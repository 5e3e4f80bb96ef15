"""Optimisation specs: a validating TOML parser in the style of sweep specs (docs/optimize.md).

A spec names a base vehicle (``base_vehicle``, default the paper's sedan), the design
variables (``[[variable]]`` tables with the keys of a sweep ``[[parameter]]``, continuous
``range`` or ``scale`` only), the road (``[road]`` as in a sweep, with the road options'
defaults: coherent tracks with the wheelbase delay, so that suspension travel and tire load
are bounded), one ``[objective]`` (``maximize = KEY`` or ``minimize = KEY``) and any number of
``[[constraint]]`` tables (``metric = KEY`` with ``max`` or ``min``, one per metric). KEYs are
``random-road --json`` keys (:mod:`.metrics`). ``[solver]`` sets ``starts``, ``tolerance`` and
``max_iterations``. Every problem is reported at once (:class:`OptimizeSpecError`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from ...random_road import RoadSpec
from ...tomldata import DataFileError, check_keys, describe, read_toml, required_table
from ...tomldata import table as toml_table
from ...vehicle import Vehicle
from .. import spec_fields as fields
from ..spec_fields import BODY_TARGETS, HARVESTER_TARGETS, UNIT_TARGETS, Parameter, Road
from ..sweep.spec import Sampling, SweepSpec
from .metrics import Metric, parse_metric

# Positions would change the road model (delays, track lines); the road is not a design choice.
# Of the electrical fields, those of the harvester's damping Bl^2 / (R + r) and inertance.
ELECTRICAL_TARGETS = (
    "flux_length",
    "torque_constant",
    "transmission_ratio",
    "rotor_inertia",
    "coil_resistance",
    "load_resistance",
)
# The stops act only in the nonlinear model, not on the random-road metrics optimised here.
_NOT_DESIGN = ("x", "y", "jounce_travel", "rebound_travel", "stop_stiffness")
DESIGN_TARGETS = (
    *(t for t in UNIT_TARGETS if t not in _NOT_DESIGN),
    *(t for t in ELECTRICAL_TARGETS if t in HARVESTER_TARGETS),
    *BODY_TARGETS,
)
SENSES = ("<=", ">=")
DEFAULT_STARTS = 3
DEFAULT_TOLERANCE = 1e-8
DEFAULT_MAX_ITERATIONS = 200

_TOP_KEYS = frozenset({"base_vehicle", "variable", "road", "objective", "constraint", "solver"})
_OBJECTIVE_KEYS = frozenset({"maximize", "minimize"})
_CONSTRAINT_KEYS = frozenset({"metric", "max", "min"})
_SOLVER_KEYS = frozenset({"starts", "tolerance", "max_iterations"})


class OptimizeSpecError(DataFileError):
    """An optimisation spec with problems (an ``InputError``); ``problems`` lists all of them.

    Parameters
    ----------
    path : str
        The file (or source name) the problems were found in.
    problems : list of str
        Every problem found.
    """


@dataclass(frozen=True)
class Constraint:
    """metric <= limit (sense "<=") or metric >= limit (">="), SI as the metric's name says."""

    metric: Metric
    sense: str
    limit: float

    @property
    def name(self) -> str:
        return self.metric.name


@dataclass(frozen=True)
class OptimizeSpec:
    """A validated optimisation problem (docs/optimize.md).

    Attributes
    ----------
    source : str
        The spec file.
    base_vehicle : Vehicle
        The vehicle the variables change.
    base_vehicle_file : str or None
        Its file (None: the built-in sedan).
    variables : tuple of Parameter
        The design variables and their boxes (SI).
    road : Road
        The random road.
    objective : Metric
        The random-road quantity to optimise.
    maximize : bool
        Maximise (else minimise) the objective.
    constraints : tuple of Constraint
        Limits on other quantities.
    starts : int
        Number of IPOPT starts.
    tolerance : float
        IPOPT's tolerance.
    max_iterations : int
        IPOPT's iteration limit.
    """

    source: str
    base_vehicle: Vehicle
    base_vehicle_file: str | None
    variables: tuple[Parameter, ...]
    road: Road
    objective: Metric
    maximize: bool
    constraints: tuple[Constraint, ...]
    starts: int = DEFAULT_STARTS
    tolerance: float = DEFAULT_TOLERANCE
    max_iterations: int = DEFAULT_MAX_ITERATIONS

    @property
    def road_spec(self) -> RoadSpec:
        return RoadSpec.on(self.road, self.road.road_class, self.road.speed)

    @property
    def road_args(self) -> list[str]:
        """The ``random-road`` options that give this road."""
        return self.road_spec.cli_args()

    def sweep_spec(self, points: int, metrics: tuple[str, ...]) -> SweepSpec:
        """A grid sweep of the same box (``points`` levels per variable) and road."""
        params = tuple(
            Parameter(v.name, v.target, v.units, v.kind, v.bounds, None, points)
            for v in self.variables
        )
        return SweepSpec(
            f"{self.source} (box sweep)",
            self.base_vehicle,
            self.base_vehicle_file,
            Sampling("grid"),
            params,
            self.road,
            metrics,
            chunk_size=max(1, points ** len(params)),
        )


def _parse_variables(data, vehicle, road, problems) -> list[Parameter]:
    missing = "no design variables: give at least one [[variable]] table"
    raw = fields.table_array(data, "variable", missing, problems)
    variables = []
    for i, table in enumerate(raw, start=1):
        where = f"variable {i}"
        if isinstance(table, dict) and "points" in table:
            problems.append(f'{where}: "points" is for sweeps; a design variable is continuous')
            continue
        p = fields.parse_parameter(i, table, vehicle, road, "lhs", problems)
        if p is None:
            continue
        where = f'variable {i} ("{p.name}")'
        if p.target not in DESIGN_TARGETS:
            known = ", ".join(f'"{t}"' for t in DESIGN_TARGETS)
            problems.append(f'{where}: target "{p.target}" cannot be a design variable ({known})')
        elif not p.continuous:
            problems.append(f'{where}: give a continuous "range" or "scale", not "{p.kind}"')
        else:
            variables.append(p)
    if len(variables) == len(raw):
        fields.check_overlaps(variables, vehicle, problems)
    return variables


def _parse_objective(data, n_units, problems) -> tuple[Metric, bool] | None:
    table = required_table(data, "objective", 'key "maximize" or "minimize"', problems)
    if table is None:
        return None
    check_keys(table, _OBJECTIVE_KEYS, "objective", problems)
    given = [k for k in ("maximize", "minimize") if k in table]
    if len(given) != 1:
        problems.append('objective: give exactly one of "maximize", "minimize" (a random-road key)')
        return None
    try:
        return parse_metric(table[given[0]], n_units), given[0] == "maximize"
    except ValueError as err:
        problems.append(f'objective: key "{given[0]}": {err}')
        return None


def _parse_constraints(data, n_units, problems) -> list[Constraint]:
    raw = fields.table_array(data, "constraint", None, problems)
    out = []
    for i, table in enumerate(raw, start=1):
        where = f"constraint {i}"
        if not isinstance(table, dict):
            problems.append(f"{where}: must be a table ([[constraint]]), got {describe(table)}")
            continue
        check_keys(table, _CONSTRAINT_KEYS, where, problems)
        try:
            metric = parse_metric(table.get("metric"), n_units)
        except ValueError as err:
            problems.append(f'{where}: key "metric": {err}')
            continue
        bounds = [k for k in ("max", "min") if k in table]
        if len(bounds) != 1:
            problems.append(f'{where} ("{metric.name}"): give one of "max", "min" (SI)')
            continue
        limit = fields.finite_number(table[bounds[0]], f'{where}: key "{bounds[0]}"', problems)
        if limit is not None:
            out.append(Constraint(metric, "<=" if bounds[0] == "max" else ">=", limit))
    names = [c.name for c in out]
    if len(set(names)) < len(names):
        problems.append("constraints: a metric is constrained twice (one constraint per metric)")
    return out


def _parse_solver(data, problems) -> dict:
    table = toml_table(data, "solver", "top level", "[solver]", problems)
    if table is None:
        return {}
    check_keys(table, _SOLVER_KEYS, "solver", problems)
    out = {}
    for key in ("starts", "max_iterations"):
        if key in table:
            value = fields.integer_key(table, key, "solver", 1, problems)
            if value is not None:
                out[key] = value
    if "tolerance" in table:
        tol = fields.finite_number(table["tolerance"], 'solver: key "tolerance"', problems)
        if tol is not None and not 0.0 < tol < 1.0:
            problems.append(f'solver: key "tolerance": must be in (0, 1), got {tol!r}')
        elif tol is not None:
            out["tolerance"] = tol
    return out


def parse_spec(data: dict, source: str) -> OptimizeSpec:
    """Validate a parsed optimisation spec (a dict as from ``tomllib``).

    Parameters
    ----------
    data : dict
        The spec's tables and keys.
    source : str
        Names the spec for messages; a relative ``base_vehicle`` is taken relative to it.

    Returns
    -------
    OptimizeSpec
        The validated spec.

    Raises
    ------
    OptimizeSpecError
        Listing every problem found.
    """
    problems: list[str] = []
    check_keys(data, _TOP_KEYS, "top level", problems)
    vehicle, vehicle_file = fields.resolve_base(data, source, problems)
    road_table = data.get("road")
    if road_table is None:
        problems.append('missing table [road] (keys "road_class" and "speed")')
    road = fields.parse_road(data, problems, source) if road_table is not None else None
    if road is not None:
        for key, value in (("road_class", road.road_class), ("speed", road.speed)):
            if value is None and not (key == "road_class" and road.road_psd is not None):
                problems.append(f'road: missing key "{key}" (the road is fixed while optimising)')
    variables = []
    if vehicle is not None and road is not None:
        variables = _parse_variables(data, vehicle, road, problems)
        if any(u.harvester is not None and u.harvester.inductance for u in vehicle.units):
            problems.append(
                "base vehicle: optimize uses the damper model of the harvesters; give no "
                "inductance (random-road would use the RL-circuit model instead)"
            )
    n_units = vehicle.n_units if vehicle is not None else 0
    objective = _parse_objective(data, n_units, problems) if vehicle is not None else None
    constraints = _parse_constraints(data, n_units, problems) if vehicle is not None else []
    solver = _parse_solver(data, problems)
    if problems or objective is None:
        raise OptimizeSpecError(source, problems)
    return OptimizeSpec(
        source,
        vehicle,
        vehicle_file,
        tuple(variables),
        road,
        objective[0],
        objective[1],
        tuple(constraints),
        **solver,
    )


def load_spec(path: str | os.PathLike) -> OptimizeSpec:
    """Read and validate a TOML optimisation spec (docs/optimize.md).

    Parameters
    ----------
    path : str or os.PathLike
        The spec file.

    Returns
    -------
    OptimizeSpec
        The validated spec.

    Raises
    ------
    OptimizeSpecError
        The file cannot be read or has problems (an ``InputError``).
    """
    source, data = read_toml(path, OptimizeSpecError)
    return parse_spec(data, source)

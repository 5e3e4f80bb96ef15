"""Gradient-based design optimisation on a random road: IPOPT through CasADi.

The design variables d (as a sweep's parameter columns: absolute values or scale factors)
map to the generated parameter vector p(d) and load shares exactly as a sweep's designs do
(``sweep.designs.design_batch``; checked on the first start). The objective and constraints
are random-road quantities (:mod:`.metrics`) of the symbolic covariance (:mod:`.covariance`),
so IPOPT gets exact gradients through the Lyapunov solution (its Hessian is IPOPT's
limited-memory quasi-Newton one). Internally
the variables are scaled to [0, 1] and each function by its size at the box centre.

A solve runs IPOPT from ``spec.starts`` points (the box centre, then a Latin hypercube with a
fixed seed) and keeps the best feasible local optimum. The reported values are those of
``random_road.random_road_response`` on the optimal vehicle (so ``random-road`` reproduces
them) and must agree with the optimiser's own to ``CHECK_RTOL``. The road model depends on the
vehicle's highest natural frequency through the Pade order of the wheelbase delay; when the
optimum's road model differs from the one optimised on, the solve is repeated on it.
When no start is feasible, the least infeasible design (smallest largest relative violation)
is reported with status "infeasible", never as an optimum.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ...errors import InputError
from ...model import BODY_FIELD_PARAMETER, UNIT_FIELD_PARAMETER, VehicleModel, parameter_vector
from ...random_road import random_road_response, road_system
from ...vehicle import Vehicle
from ...vehicle.harvester import strut_elements
from ..spec_fields import BODY_TARGETS
from ..sweep.designs import design_batch
from .covariance import SymbolicCovariance, parameter_index
from .metrics import Metric, weightings_for
from .spec import Constraint, OptimizeSpec

CHECK_RTOL = 1e-6
"""Largest relative difference allowed between optimiser and random-road values."""
FEASIBILITY_RTOL = 1e-6
"""Relative constraint violation still counted as feasible (IPOPT's tolerance scale)."""

_STATUS = {"Solve_Succeeded": "optimal", "Solved_To_Acceptable_Level": "acceptable"}


def design_parameters(spec: OptimizeSpec, model: VehicleModel, d) -> tuple[ca.MX, list]:
    """(p, load shares) of the design d (same rules as ``sweep.designs.design_batch``)."""
    base = spec.base_vehicle
    entries = [ca.MX(v) for v in parameter_vector(base)]
    share = [u.load_share for u in base.units]
    electrical: dict[int, dict] = {}  # unit -> {field: value} of its swept harvester fields
    for k, v in enumerate(spec.variables):
        value = d[k]
        if v.target in BODY_TARGETS:
            i = parameter_index(model, BODY_FIELD_PARAMETER[v.target])
            entries[i] = value * entries[i] if v.relative else value
            continue
        for j in v.units:
            if v.target in UNIT_FIELD_PARAMETER:
                i = parameter_index(model, f"{UNIT_FIELD_PARAMETER[v.target]}_{j + 1}")
                entries[i] = value * entries[i] if v.relative else value
            else:
                old = getattr(base.units[j].harvester, v.target)
                electrical.setdefault(j, {})[v.target] = value * old if v.relative else value
    for j, swept in electrical.items():
        h = base.units[j].harvester
        strut = strut_elements(h.kind, {**h.fields, **swept})
        entries[parameter_index(model, f"C_{j + 1}")] = strut.damping
        entries[parameter_index(model, f"b_{j + 1}")] = strut.inertance
        share[j] = strut.load_share
    return ca.vertcat(*entries), share


def design_vehicle(spec: OptimizeSpec, design: dict[str, float]) -> Vehicle:
    """The vehicle of a design, built as a sweep builds it.

    Parameters
    ----------
    spec : OptimizeSpec
        The problem (base vehicle and variables).
    design : dict of str to float
        Variable name -> value (SI).

    Returns
    -------
    Vehicle
        The base vehicle with the design's values.
    """
    columns = {name: np.array([float(value)]) for name, value in design.items()}
    return design_batch(spec.sweep_spec(2, ()), columns).vehicle(0)


@dataclass
class Start:
    """One IPOPT run: start point, IPOPT's return status, iterations, final KKT residuals
    (primal and dual infeasibility of the scaled NLP), result (scaled u)."""

    start: dict[str, float]
    return_status: str
    iterations: int
    kkt: dict[str, float]
    u: np.ndarray
    objective: float
    violation: float

    def as_dict(self) -> dict:
        return {
            "start": self.start,
            "return_status": self.return_status,
            "iterations": self.iterations,
            "kkt": self.kkt,
            "objective": self.objective,
            "max_relative_violation": self.violation,
        }


@dataclass
class Solution:
    """Result of :func:`optimize` (``as_dict`` gives the ``--json`` contract).

    Attributes
    ----------
    spec : OptimizeSpec
        The problem.
    status : str
        "optimal", "acceptable" or why not.
    design : dict of str to float
        Variable name -> value (SI).
    vehicle : Vehicle
        The vehicle of that design.
    values : dict of str to float
        Metric name -> its random-road value at the design (SI).
    starts : list of Start
        Every IPOPT start and where it ended.
    check : float
        Relative difference between IPOPT's values and an independent ``random_road`` run.
    time_s : float
        Time taken [s].
    violated : dict or None
        Constraints the best point violates, if any.
    front : list of dict
        Trade-off points (:func:`trace_front`).
    """

    spec: OptimizeSpec
    status: str
    design: dict[str, float]
    vehicle: Vehicle
    values: dict[str, float]  # metric name -> random-road value
    starts: list[Start]
    check: float
    time_s: float
    violated: dict | None = None
    front: list[dict] = field(default_factory=list)

    def as_dict(self) -> dict:
        spec = self.spec
        out = {
            "status": self.status,
            "objective": {
                "name": spec.objective.name,
                "value": self.values[spec.objective.name],
                "sense": "max" if spec.maximize else "min",
            },
            "constraints": {
                c.name: {"value": self.values[c.name], "limit": c.limit, "sense": c.sense}
                for c in spec.constraints
            },
            "design": self.design,
            "road_args": spec.road_args,
            "vehicle": self.vehicle.name,
            "solver": {
                "name": "ipopt",
                "starts": [s.as_dict() for s in self.starts],
                "time_s": self.time_s,
            },
            "check_max_relative_difference": self.check,
        }
        if self.violated is not None:
            out["least_violated"] = self.violated
        if self.front:
            out["front"] = self.front
        return out


class Problem:
    """The NLP of a spec on one road model (scaled variables u in [0, 1])."""

    def __init__(self, spec: OptimizeSpec, road=None) -> None:
        self.spec = spec
        model = VehicleModel(spec.base_vehicle)
        self.road = road or road_system(model, spec.road_spec)
        nv = len(spec.variables)
        self.lo = np.array([v.bounds[0] for v in spec.variables])
        self.hi = np.array([v.bounds[1] for v in spec.variables])
        d = ca.MX.sym("d", nv)
        p, share = design_parameters(spec, model, d)
        self.metrics: list[Metric] = [spec.objective] + [c.metric for c in spec.constraints]
        cov = SymbolicCovariance(model, self.road, p, weightings_for(self.metrics))
        values = ca.vertcat(*(m.expression(cov, model, p, share) for m in self.metrics))
        self.evaluate = ca.Function("metrics", [d], [values])
        self.parameters = ca.Function("p", [d], [p, ca.vertcat(*share)], ["d"], ["p", "share"])
        u = ca.MX.sym("u", nv)
        self._u = u
        self._values_u = self.evaluate(self.to_design(u))
        centre = np.asarray(self.evaluate(self.to_design(np.full(nv, 0.5)))).ravel()
        self.scale = np.where(centre != 0.0, np.abs(centre), 1.0)
        self._solvers: dict = {}

    def to_design(self, u):
        """Design values of scaled u (numbers, or CasADi for symbolic u)."""
        if isinstance(u, ca.MX):
            return ca.DM(self.lo) + ca.DM(self.hi - self.lo) * u
        return self.lo + (self.hi - self.lo) * np.asarray(u, dtype=float)

    def design_dict(self, u) -> dict[str, float]:
        d = self.to_design(np.asarray(u, dtype=float))
        return {v.name: float(x) for v, x in zip(self.spec.variables, d, strict=True)}

    def constraint_scale(self, k: int, c: Constraint) -> float:
        """Size constraint k is measured in: |limit|, or its metric's size if larger."""
        return max(abs(c.limit), self.scale[k])

    def excess(self, values, k: int, c: Constraint):
        """Relative violation of constraint k (> 0 violated) for metric values (or MX)."""
        excess = values[k] - c.limit if c.sense == "<=" else c.limit - values[k]
        return excess / self.constraint_scale(k, c)

    def relative_violation(self, values, constraints) -> np.ndarray:
        return np.array([float(self.excess(values, k, c)) for k, c in constraints])

    def nlp(self, constraints: list[tuple[int, Constraint]], *, objective=0, maximize=None):
        """IPOPT solver of: optimise metric ``objective`` subject to ``constraints``."""
        spec = self.spec
        maximize = spec.maximize if maximize is None else maximize
        f = self._values_u[objective] / self.scale[objective]
        g = [self._values_u[k] / self.constraint_scale(k, c) for k, c in constraints]
        nlp = {"x": self._u, "f": -f if maximize else f, "g": ca.vertcat(*g)}
        solver = ca.nlpsol("optimize", "ipopt", nlp, _ipopt_options(spec))
        lbg, ubg = [], []
        for k, c in constraints:
            bound = c.limit / self.constraint_scale(k, c)
            lbg.append(-ca.inf if c.sense == "<=" else bound)
            ubg.append(bound if c.sense == "<=" else ca.inf)
        return solver, lbg, ubg

    def run(self, u0, constraints, **kwargs) -> Start:
        key = (tuple(constraints), tuple(sorted(kwargs.items())))
        if key not in self._solvers:  # one solver per problem: starts differ only in x0
            self._solvers[key] = self.nlp(constraints, **kwargs)
        solver, lbg, ubg = self._solvers[key]
        out = solver(x0=u0, lbx=0.0, ubx=1.0, lbg=lbg, ubg=ubg)
        u = np.clip(np.asarray(out["x"]).ravel(), 0.0, 1.0)
        values = np.asarray(self.evaluate(self.to_design(u))).ravel()
        violation = self.relative_violation(values, constraints)
        stats = solver.stats()
        k = kwargs.get("objective", 0)
        history = stats.get("iterations", {})
        kkt = {
            name: float(history[key][-1]) if history.get(key) else math.nan
            for name, key in (("primal_infeasibility", "inf_pr"), ("dual_infeasibility", "inf_du"))
        }
        return Start(
            self.design_dict(u0),
            stats["return_status"],
            int(stats["iter_count"]),
            kkt,
            u,
            float(values[k]),
            float(violation.max(initial=-math.inf)),
        )

    def least_infeasible(self, u0) -> np.ndarray:
        """u minimising the largest relative violation of the spec's constraints."""
        nv = len(self.spec.variables)
        z = ca.MX.sym("z", nv + 1)
        values = self.evaluate(self.to_design(z[:nv]))
        g = [self.excess(values, k, c) - z[nv] for k, c in enumerate(self.spec.constraints, 1)]
        nlp = {"x": z, "f": z[nv], "g": ca.vertcat(*g)}
        solver = ca.nlpsol("least_infeasible", "ipopt", nlp, _ipopt_options(self.spec))
        lb = [0.0] * nv + [-ca.inf]
        ub = [1.0] * nv + [ca.inf]
        out = solver(x0=[*u0, 1.0], lbx=lb, ubx=ub, ubg=0.0)
        return np.clip(np.asarray(out["x"]).ravel()[:nv], 0.0, 1.0)


def _ipopt_options(spec: OptimizeSpec) -> dict:
    return {
        "print_time": False,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "ipopt.tol": spec.tolerance,
        "ipopt.max_iter": spec.max_iterations,
        # Exact gradients; second derivatives through the Lyapunov solves cost more than the
        # iterations they save, so IPOPT's limited-memory quasi-Newton Hessian.
        "ipopt.hessian_approximation": "limited-memory",
    }


def start_points(n_variables: int, starts: int) -> np.ndarray:
    """The box centre, then ``starts - 1`` Latin-hypercube points (seed 0), in [0, 1]."""
    from scipy.stats import qmc

    points = [np.full(n_variables, 0.5)]
    if starts > 1:
        points += list(qmc.LatinHypercube(d=n_variables, seed=0).random(starts - 1))
    return np.array(points)


def _best(runs: list[Start], maximize: bool) -> Start | None:
    feasible = [r for r in runs if r.return_status in _STATUS and r.violation <= FEASIBILITY_RTOL]
    if not feasible:
        return None
    return max(feasible, key=lambda r: r.objective if maximize else -r.objective)


def _reference_values(spec: OptimizeSpec, vehicle: Vehicle, metrics) -> dict[str, float]:
    result = random_road_response(VehicleModel(vehicle), spec.road_spec).as_dict()
    return {m.name: m.value(result) for m in metrics}


def _checked(problem: Problem, u, vehicle: Vehicle) -> tuple[dict[str, float], float]:
    """random-road values at u, and their largest relative difference from the optimiser's."""
    ref = _reference_values(problem.spec, vehicle, problem.metrics)
    got = np.asarray(problem.evaluate(problem.to_design(u))).ravel()
    want = np.array([ref[m.name] for m in problem.metrics])
    bad = [m.name for m, w in zip(problem.metrics, want, strict=True) if not math.isfinite(w)]
    if bad:
        raise InputError(
            f"{', '.join(bad)}: unbounded on this road (random-road reports them as unbounded); "
            "optimise bounded quantities or band-limit the road"
        )
    diff = np.abs(got - want) / np.maximum(np.abs(want), problem.scale * 1e-9)
    return ref, float(diff.max())


def _check_start(problem: Problem, u) -> None:
    """Before optimising, at u: p(d) must be the sweep's design for the same variables, and
    every metric bounded and equal to random-road's (else a clear error, not an optimum)."""
    vehicle = design_vehicle(problem.spec, problem.design_dict(u))
    got = problem.parameters(d=problem.to_design(u))
    share = [x.load_share for x in vehicle.units]
    same = np.allclose(np.ravel(got["p"].full()), parameter_vector(vehicle), rtol=1e-12, atol=0)
    if not (same and np.allclose(np.ravel(got["share"].full()), share, rtol=1e-12, atol=0)):
        raise RuntimeError("optimize: design mapping differs from the sweep's (internal error)")
    check = _checked(problem, u, vehicle)[1]
    if check > CHECK_RTOL:
        raise RuntimeError(
            f"optimize: optimiser and random-road differ by {check:.3g} at the start"
        )


def optimize(spec: OptimizeSpec, *, max_rounds: int = 3) -> Solution:
    """Solve the optimisation ``spec`` with IPOPT from several starts (see the module docstring).

    Parameters
    ----------
    spec : OptimizeSpec
        The spec (:func:`~regen_suspension.design.optimize.spec.load_spec`).
    max_rounds : int
        Rounds of restarts when the best start does not pass its check.

    Returns
    -------
    Solution
        Status, the design, the random-road values at it and the self-check.

    Raises
    ------
    RuntimeError
        The optimum's self-check against ``random_road`` fails.
    """
    t0 = time.perf_counter()
    problem = Problem(spec)
    constraints = list(enumerate(spec.constraints, start=1))
    points = start_points(len(spec.variables), spec.starts)
    _check_start(problem, points[0])
    current = [problem.run(u0, constraints) for u0 in points]
    runs = list(current)
    for _ in range(max_rounds):
        best = _best(current, spec.maximize)
        if best is not None:
            u = best.u
        elif spec.constraints:
            u = problem.least_infeasible(points[0])
        else:  # IPOPT failed without constraints: report the best point it reached
            u = max(current, key=lambda r: r.objective if spec.maximize else -r.objective).u
        vehicle = design_vehicle(spec, problem.design_dict(u))
        road = road_system(VehicleModel(vehicle), spec.road_spec)
        if road.pade_orders == problem.road.pade_orders:
            break
        problem = Problem(spec, road)  # re-solve on the optimum's own road model
        current = [problem.run(u, constraints)]
        runs += current
    else:
        raise RuntimeError("optimize: the Pade order of the wheelbase delay does not settle")
    values, check = _checked(problem, u, vehicle)
    if check > CHECK_RTOL:
        raise RuntimeError(
            f"optimize: optimiser and random-road values differ by {check:.3g} (relative), "
            f"more than {CHECK_RTOL:g}; the result is not reported"
        )
    violated = None
    if best is None and not spec.constraints:
        status = "failed"
    elif best is None:
        status = (
            "infeasible"
            if any(r.return_status == "Infeasible_Problem_Detected" for r in runs)
            or all(r.return_status in _STATUS for r in runs)
            else "failed"
        )
        excess = problem.relative_violation(
            np.array([values[m.name] for m in problem.metrics]), constraints
        )
        worst = int(np.argmax(excess))
        c = spec.constraints[worst]
        violated = {
            "constraint": c.name,
            "value": values[c.name],
            "limit": c.limit,
            "sense": c.sense,
            "relative_excess": float(excess[worst]),
        }
        if status == "failed":
            violated["return_statuses"] = sorted({r.return_status for r in runs})
    else:
        status = _STATUS[best.return_status]
    return Solution(
        spec,
        status,
        problem.design_dict(u),
        vehicle,
        values,
        runs,
        check,
        time.perf_counter() - t0,
        violated,
    )


def trace_front(spec: OptimizeSpec, n_points: int) -> list[dict]:
    """The trade-off of the objective against the first constraint's metric (epsilon-constraints).

    ``n_points`` limits evenly from the metric's best value in the box (under the other
    constraints) to its value at the optimum without it.

    Parameters
    ----------
    spec : OptimizeSpec
        The problem; needs at least one constraint.
    n_points : int
        Number of points.

    Returns
    -------
    list of dict
        Per point: ``limit``, the random-road values of both metrics, ``design`` and IPOPT's
        status.
    """
    if not spec.constraints:
        raise InputError("--front needs a constraint: its metric is traded against the objective")
    if n_points < 2:
        raise InputError(f"--front needs at least 2 points, got {n_points}")
    problem = Problem(spec)
    first = spec.constraints[0]
    others = list(enumerate(spec.constraints, start=1))[1:]
    points = start_points(len(spec.variables), spec.starts)
    _check_start(problem, points[0])

    def best_of(runs, maximize):
        best = _best(runs, maximize)
        if best is None:
            raise InputError(
                f"no feasible design for the front of {first.name}: the other constraints "
                "cannot be met in the box"
            )
        return best

    extreme = best_of(
        [problem.run(u, others, objective=1, maximize=first.sense == ">=") for u in points],
        first.sense == ">=",
    )
    free = best_of([problem.run(u, others) for u in points], spec.maximize)
    ends = [float(problem.evaluate(problem.to_design(r.u))[1]) for r in (extreme, free)]
    front = []
    u_prev = free.u
    for eps in np.linspace(ends[1], ends[0], n_points):
        bounded = [(1, Constraint(first.metric, first.sense, float(eps)))] + others
        best = _best([problem.run(u_prev, bounded)], spec.maximize)  # warm start
        if best is None:
            continue
        u_prev = best.u
        vehicle = design_vehicle(spec, problem.design_dict(best.u))
        values, check = _checked(problem, best.u, vehicle)
        if check > CHECK_RTOL:
            raise RuntimeError(f"optimize: front point differs from random-road by {check:.3g}")
        front.append(
            {
                "limit": float(eps),
                spec.objective.name: values[spec.objective.name],
                first.name: values[first.name],
                "design": problem.design_dict(best.u),
                "return_status": best.return_status,
            }
        )
    return front[::-1]

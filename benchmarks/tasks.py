"""The benchmark tasks: each is ours against what a user would otherwise write (``peers``).

All on the paper's vehicle (14 states, 8 road inputs). ``quick`` shrinks sizes and rounds for a
smoke run; its numbers are not the benchmark.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
from functools import cache
from pathlib import Path

import numpy as np

from . import peers
from .harness import (
    SINGLE_THREAD_ENV,
    Case,
    Target,
    Task,
    Timed,
    max_rel_error,
    median_seconds,
)

REPO = Path(__file__).resolve().parents[1]
BUMP_SPEED = 30.0  # m/s, the slowest of the paper's ramp cases (Figs. 12-15)
BUMP_HEIGHT = 0.2  # m
BUMP_UNITS = (1, 3)  # the ramp hits the right-hand units
DURATION = 1.5  # s
DT = 0.0005  # s, the paper's Newmark step


@cache
def paper_model():
    from regen_suspension.model import VehicleModel
    from regen_suspension.vehicle import paper_vehicle

    return VehicleModel(paper_vehicle())


def bump_road():
    """The paper's half-sine ramp on units 1 and 3 at 30 m/s (RoadInput)."""
    from regen_suspension.roads.profiles import HalfSineBump, pattern_road_input

    units = paper_model().vehicle.units
    return pattern_road_input(
        [u.x for u in units],
        [u.y for u in units],
        BUMP_SPEED,
        HalfSineBump(BUMP_HEIGHT, 1.0),
        BUMP_UNITS,
    )


def sample_times(duration: float = DURATION) -> np.ndarray:
    return DT * np.arange(round(duration / DT) + 1)


# --------------------------------------------------------------------------------------------
# frf
# --------------------------------------------------------------------------------------------


# Sizes of a full and a --quick run.
FRF_FREQUENCIES = (10_000, 1000)
BATCH_SETS = (10_000, 1000)


def _frf_omega(quick: bool) -> np.ndarray:
    return 2 * math.pi * np.geomspace(0.1, 100.0, FRF_FREQUENCIES[1 if quick else 0])


def write_floor(shape: tuple[int, ...], rounds: int) -> float:
    """Median time [s] to allocate and write a fresh complex array of ``shape``."""
    return median_seconds(lambda: np.ones(shape, complex), rounds)


def _frf_case(sys_, quick: bool) -> Case:
    """Ours against python-control on ``sys_``, and ours (a fresh result each call) against
    its floor: the time to write a fresh result array of that size (``ours_over_floor``)."""
    import control as ct

    from regen_suspension.numerics.frf import frequency_response

    omega = _frf_omega(quick)
    rounds = 1 if quick else 7
    shape = (sys_.noutputs, sys_.ninputs, omega.size)

    def checks(ours, peer):
        fresh = median_seconds(lambda: frequency_response(sys_, omega), rounds)
        floor = write_floor(shape, rounds)
        return {"write_floor_s": floor, "ours_over_floor": fresh / floor}

    return Case(
        ours=lambda: frequency_response(sys_, omega),
        peer=lambda: ct.frequency_response(sys_, omega).frdata,
        agreement=lambda a, b: max_rel_error(a, b, axis=-1),
        rounds=rounds,
        notes={"outputs": sys_.noutputs, "inputs": sys_.ninputs, "frequencies": omega.size},
        checks=checks,
    )


def _frf(quick: bool) -> Case:
    """The 14 states as outputs (C = I): the response itself, without output algebra."""
    import control as ct

    A, B = paper_model().state_space
    return _frf_case(ct.ss(A, B, np.eye(A.shape[0]), np.zeros((A.shape[0], B.shape[1]))), quick)


def _frf_45_outputs(quick: bool) -> Case:
    """The vehicle's named system (45 outputs)."""
    from regen_suspension.model.state_space import vehicle_state_space

    return _frf_case(vehicle_state_space(paper_model()), quick)


# --------------------------------------------------------------------------------------------
# random_road_metrics
# --------------------------------------------------------------------------------------------


def _metric_list(result: dict, n_units: int, units) -> list[tuple[str, str, float]]:
    """(metric key, output name, factor on the variance) for every finite metric; the value
    is sqrt(variance) for rms_* and factor * variance for powers."""
    metrics = []
    for dof in ("heave", "roll", "pitch"):
        metrics.append((f"rms_body_acceleration_m_s2.{dof}", f"{dof}_acc", 0.0))
    metrics.append(("rms_weighted_acceleration_m_s2", "heave_acc_Wk", 0.0))
    for dof in ("roll", "pitch"):
        metrics.append((f"rms_weighted_rotational_acceleration_rad_s2.{dof}", f"{dof}_acc_We", 0.0))
    from regen_suspension.random_road import PER_UNIT_RMS

    for key, base in PER_UNIT_RMS.items():
        metrics += [(f"{key}[{i}]", f"{base}_{i + 1}", 0.0) for i in range(n_units)]
    for i, u in enumerate(units):
        metrics.append(
            (f"harvester_dissipation_w[{i}]", f"travel_rate_{i + 1}", u.harvester_damping)
        )
        metrics.append(
            (f"harvested_power_w[{i}]", f"travel_rate_{i + 1}", u.harvester_damping * u.load_share)
        )
    return [m for m in metrics if math.isfinite(_lookup(result, m[0]))]


def _lookup(result: dict, key: str) -> float:
    name, _, rest = key.partition("[")
    name, _, sub = name.partition(".")
    value = result[name]
    if sub:
        value = value[sub]
    if rest:
        value = value[int(rest[:-1])]
    return float(value)


def _random_road(quick: bool) -> Case:
    import control as ct

    from regen_suspension.model.state_space import vehicle_state_space
    from regen_suspension.numerics.comfort import iso2631_weighting
    from regen_suspension.random_road import WEIGHTED, RoadSpec, random_road_response, road_system

    model = paper_model()
    spec = RoadSpec("C", 20.0, tracks="independent", wheelbase_delay=False)
    reference = random_road_response(model, spec).as_dict()
    metrics = _metric_list(reference, model.n_units, model.vehicle.units)

    # The peer's system, connected by signal names with python-control (setup, not timed).
    road = road_system(model, spec)
    vehicle = vehicle_state_space(model, coordinates="quasi_static")
    weightings = []
    for output, name in WEIGHTED:  # the same ISO 2631-1 filters ours appends
        w = iso2631_weighting(name)
        weightings.append(
            ct.ss(
                w.A,
                w.B,
                w.C,
                w.D,
                inputs=[output],
                outputs=[f"{output}_{name}"],
                name=f"{name}_{output}",
            )
        )
    outputs = sorted({name for _, name, _ in metrics})
    whole = ct.interconnect(
        [road.system, vehicle, *weightings],
        inplist=list(road.system.input_labels),
        outlist=outputs,
        check_unused=False,
    )
    # Unit white noise in the state space; the road's intensity scales the variance.
    systems = {
        name: ct.ss(whole.A, whole.B, whole.C[[i]], whole.D[[i]]) for i, name in enumerate(outputs)
    }
    q = road.intensity

    def ours():
        result = random_road_response(model, spec).as_dict()
        return [_lookup(result, key) for key, _, _ in metrics]

    def peer():
        values = []
        for _, name, factor in metrics:  # one H2 norm per metric, as the peer
            variance = q * ct.norm(systems[name], 2) ** 2
            values.append(factor * variance if factor else math.sqrt(variance))
        return values

    return Case(
        ours=ours,
        peer=peer,
        agreement=lambda a, b: max_rel_error(a, b, axis=()),  # metric by metric
        rounds=1 if quick else 15,
        notes={"metrics": len(metrics)},
    )


# --------------------------------------------------------------------------------------------
# newmark, reference_integration
# --------------------------------------------------------------------------------------------


def _bump_force():
    road = bump_road()
    t = sample_times()
    m = paper_model().matrices
    return road.heights(t).T @ m.K_road.T + road.rates(t).T @ m.C_road.T


def _newmark(quick: bool) -> Case:
    from regen_suspension.numerics.integrators import newmark

    m = paper_model().matrices
    force = _bump_force()
    zero = np.zeros(m.M.shape[0])

    def ours():
        h = newmark(m.M, m.C, m.K, force, DT)
        return np.stack([h.q, h.v, h.a])

    return Case(
        ours=ours,
        peer=lambda: np.stack(peers.plain_newmark(m.M, m.C, m.K, force, DT, zero, zero)),
        agreement=lambda a, b: max_rel_error(a, b, axis=1),
        rounds=1 if quick else 9,
    )


def accurate_bump_response(t: np.ndarray, tol: float = 1e-13) -> np.ndarray:
    """Independent reference for the bump at times t: DOP853 at rtol = tol, restarted at every
    breakpoint (where the road's rate jumps), so no step straddles a discontinuity. (nt, 14)."""
    from scipy.integrate import solve_ivp

    A, B = paper_model().state_space
    road = bump_road()
    starts = np.concatenate([road.delays_s, road.delays_s + math.pi / BUMP_SPEED])
    edges = np.unique(np.clip(np.concatenate([[t[0], t[-1]], starts]), t[0], t[-1]))
    x = np.zeros(A.shape[0])
    out = np.empty((t.size, A.shape[0]))
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        mid = np.array([0.5 * (a + b)])
        on = np.abs(road.heights(mid)[:, 0]) + np.abs(road.rates(mid)[:, 0]) > 0.0

        def rhs(time, state, on=on):
            moment = np.array([time])
            u = np.concatenate([road.heights(moment)[:, 0] * on, road.rates(moment)[:, 0] * on])
            return A @ state + B @ u

        sel = (t >= a) & (t <= b)
        sol = solve_ivp(
            rhs, (a, b), x, method="DOP853", rtol=tol, atol=1e-16, t_eval=t[sel], dense_output=True
        )
        out[sel] = sol.y.T
        x = sol.sol(b)
    return out


def _reference(quick: bool) -> Case:
    from regen_suspension.roads.exact import road_response

    model = paper_model()
    road = bump_road()
    t = sample_times(0.3 if quick else DURATION)
    A, B = model.state_space
    reference = accurate_bump_response(t)
    return Case(
        ours=lambda: road_response(model, road, t),
        peer=lambda: peers.solve_ivp_response(A, B, road, t, rtol=1e-9),
        agreement=lambda a, b: max_rel_error(a, b, axis=0),
        rounds=1 if quick else 5,
        notes={"duration_s": float(t[-1]), "samples": t.size},
        checks=lambda ours, peer: {
            "ours_error_vs_accurate": max_rel_error(ours, reference, axis=0),
            "peer_error_vs_accurate": max_rel_error(peer, reference, axis=0),
        },
        target_error_key="ours_error_vs_accurate",
    )


def _nonlinear_bump(quick: bool) -> Case:
    """The full vehicle on the paper's bump (lift-off active): our CVODES run (static state,
    integration, ledger check included) against solve_ivp DOP853 at rtol 1e-9 on the plain
    NumPy right-hand side of the same equations; agreement in harvested energy per unit."""
    from regen_suspension.full_vehicle.nonlinear import simulate_nonlinear

    from .nonlinear_reference import solve_ivp_nonlinear

    model = paper_model()
    road = bump_road()
    t = sample_times(0.3 if quick else DURATION)
    h, h_dot = road.heights(t).T, road.rates(t).T

    def agreement(ours, peer):
        return float(np.abs(ours - peer).max() / np.abs(peer).sum())

    return Case(
        ours=lambda: simulate_nonlinear(model, t, h, h_dot).ledger.harvested_energy_j,
        peer=lambda: solve_ivp_nonlinear(model.vehicle, t, h, h_dot, rtol=1e-9)[1],
        agreement=agreement,
        rounds=1 if quick else 5,
        notes={"duration_s": float(t[-1]), "samples": t.size},
    )


def _drive_udds_nonlinear(quick: bool) -> Case:
    """The full vehicle through the EPA UDDS (1369 s, 12 km) on a class-C road, independent
    tracks: our drive (CVODES on samples that follow the speed, ledger checked) against
    solve_ivp DOP853 on the plain NumPy right-hand side, same samples and road; agreement in
    total harvested energy. Quick: the first 25 s of the cycle (20 s at rest, then moving
    off)."""
    from regen_suspension.model.state_space import quasi_static_gain
    from regen_suspension.time_domain import drive as drives

    from .nonlinear_reference import solve_ivp_nonlinear

    model = paper_model()
    vehicle = model.vehicle
    udds = drives.SpeedProfile.standard("udds")
    if quick:
        keep = udds.time_s <= 25.0
        udds = drives.SpeedProfile(udds.time_s[keep], udds.speed_m_s[keep], "udds")
    length = drives.road_length(vehicle, udds.total_distance)
    profiles = drives.iso8608_unit_profiles(vehicle, length, "C", tracks="independent")
    road = drives.DrivenRoad(vehicle, profiles, udds)
    t = udds.sample_times()
    h, h_dot = road.heights(t).T, road.rates(t).T
    # Both start at rest in equilibrium on the initial road heights (the rear wheels stand on
    # the road behind the start).
    x0 = np.r_[quasi_static_gain(model) @ h[0], np.zeros(model.n_dofs)]

    def ours():
        return drives.drive(model, udds, profiles, kind="nonlinear", progress=False)

    def peer():
        rtol = drives.DRIVE_RTOL
        return solve_ivp_nonlinear(vehicle, t, h, h_dot, rtol=rtol, atol=rtol * 1e-3, x0=x0)[1]

    return Case(
        ours=ours,
        peer=peer,
        agreement=lambda a, b: float(abs(a.harvested_energy_j.sum() - b.sum()) / b.sum()),
        rounds=1,
        notes={"duration_s": udds.duration, "distance_m": udds.total_distance, "samples": t.size},
    )


def _mmr_sine(quick: bool) -> Case:
    """The MMR sedan (examples/mmr_sedan.toml) on the issue's sine (H = 0.01 m, beta = pi
    rad/m, 10 m/s, 3 s): our event-located CVODES run against solve_ivp DOP853 with terminal
    events at every clutch switch (rtol 1e-11) on the plain NumPy model; agreement in the
    harvested (load) energy per unit, relative to the total."""
    from regen_suspension.full_vehicle.nonlinear import simulate_nonlinear
    from regen_suspension.model import VehicleModel
    from regen_suspension.time_domain.runs import build_road
    from regen_suspension.vehicle import load_vehicle

    from .nonlinear_reference import solve_ivp_rectified

    vehicle = load_vehicle(Path(__file__).parents[1] / "examples" / "mmr_sedan.toml")
    model = VehicleModel(vehicle)
    t = sample_times(0.3 if quick else 3.0)
    road = build_road(vehicle, "sine", 10.0, float(t[-1]), height=0.01, wavenumber=3.14159)
    h, h_dot = road.heights(t).T, road.rates(t).T

    def agreement(ours, peer):
        return float(np.abs(ours - peer).max() / np.abs(peer).sum())

    return Case(
        ours=lambda: simulate_nonlinear(model, t, h, h_dot).ledger.load_energy_j,
        peer=lambda: solve_ivp_rectified(vehicle, t, h, h_dot)[1]["load"],
        agreement=agreement,
        rounds=1 if quick else 3,
        notes={"duration_s": float(t[-1]), "samples": t.size},
    )


# --------------------------------------------------------------------------------------------
# batch_matrices
# --------------------------------------------------------------------------------------------


def _batch(quick: bool) -> Case:
    import sympy as sp
    from regen_suspension.derivation.equations import DerivedModel

    from regen_suspension.model import parameter_vector
    from regen_suspension.model.batch import batch_matrices

    derived = DerivedModel(4)
    functions = [
        sp.lambdify(derived.symbols.parameters, derived.matrices[k], "numpy") for k in "MCK"
    ]
    rng = np.random.default_rng(6)
    p = parameter_vector(paper_model().vehicle)
    P = p * rng.uniform(0.8, 1.2, size=(BATCH_SETS[1 if quick else 0], p.size))

    def ours():
        out = batch_matrices(4, P, names=("M", "C", "K"))
        return np.stack([out[k] for k in "MCK"])

    return Case(
        ours=ours,
        peer=lambda: np.stack(peers.lambdify_loop(functions, P)),
        agreement=lambda a, b: max_rel_error(a, b, axis=(1,)),
        rounds=1 if quick else 5,
        notes={"parameter_sets": P.shape[0]},
    )


# --------------------------------------------------------------------------------------------
# derive_n4 (each side in a fresh interpreter)
# --------------------------------------------------------------------------------------------

_OURS_SCRIPT = """
import json, time
start = time.perf_counter()
from regen_suspension.derivation.codegen import generate
text = generate({n})
seconds = time.perf_counter() - start
namespace = {{}}
exec(compile(text, "vehicle_n{n}", "exec"), namespace)
# The peer's parameters by name; the paper's special case (MR = 1, no inerters or bars) else.
named = {named}
p = [named.get(k, 1.0 if k.startswith("MR_") else 0.0) for k in namespace["PARAMETERS"]]
out = {{k: v.full().tolist() for k, v in namespace["matrices"]()(p=p).items()}}
print(json.dumps({{"seconds": seconds, "matrices": out}}))
"""

_PEER_SCRIPT = """
import json, sys, time
sys.path.insert(0, {repo!r})
start = time.perf_counter()
from benchmarks.peers import kane_linear_matrices
parameters, matrices = kane_linear_matrices({n})
seconds = time.perf_counter() - start
import numpy as np, sympy as sp
values = {{k: np.array(sp.lambdify(parameters, v)(*{p}), dtype=float).tolist()
           for k, v in matrices.items()}}
print(json.dumps({{"seconds": seconds, "matrices": values}}))
"""


def _fresh(script: str) -> Timed:
    import os

    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(script)],
        capture_output=True,
        text=True,
        cwd=REPO,
        env={**os.environ, **SINGLE_THREAD_ENV},
        check=False,
    )
    if proc.returncode != 0:
        raise RuntimeError(f"benchmark subprocess failed:\n{proc.stderr}")
    data = json.loads(proc.stdout.strip().splitlines()[-1])
    return Timed(data["seconds"], np.stack([np.array(data["matrices"][k]) for k in "MCK"]))


def derive_in_fresh_process(n: int) -> Timed:
    """Cold derivation + code generation of n units in a new interpreter (time from imports)."""
    return _fresh(_OURS_SCRIPT.format(n=n, named=_named_parameters(n)))


PEER_UNIT_PARAMETERS = ("x", "y", "K", "C", "m", "k", "c")  # the Kane peer's order per unit


def _named_parameters(n: int) -> dict[str, float]:
    """The peer's parameter vector (:func:`_parameters`) by generated parameter name."""
    names = ["M", "J_X", "J_Y"]
    names += [f"{base}_{i}" for i in range(1, n + 1) for base in PEER_UNIT_PARAMETERS]
    return dict(zip(names, map(float, _parameters(n)), strict=True))


def _parameters(n: int) -> np.ndarray:
    """A physical parameter vector for n units in the Kane peer's order (body, then x, y, K,
    C, m, k, c per unit; the paper's sedan for n = 4)."""
    if n == 4:
        v = paper_model().vehicle
        units = [
            [
                u.x,
                u.y,
                u.spring_stiffness,
                u.harvester_damping,
                u.unsprung_mass,
                u.tire_stiffness,
                u.tire_damping,
            ]
            for u in v.units
        ]
        b = v.body
        return np.array([b.mass, b.roll_inertia, b.pitch_inertia, *np.ravel(units)])
    body = [1440.0, 900.0, 2000.0]
    xs = np.linspace(1.016, -1.524, n // 2 + n % 2)
    units = []
    for i in range(n):
        y = 0.75 if i % 2 else -0.75
        units += [xs[i // 2], y, 32e3, 2.2e3, 80.0, 2e5, 10.0]
    return np.array(body + units)


def _derive(quick: bool) -> Case:
    n = 3 if quick else 4  # the smoke run takes the smallest topology: Kane's method is slow
    p = list(map(float, _parameters(n)))
    return Case(
        ours=lambda: derive_in_fresh_process(n),
        peer=lambda: _fresh(_PEER_SCRIPT.format(n=n, p=p, repo=str(REPO))),
        agreement=lambda a, b: max_rel_error(a, b, axis=(1, 2)),
        rounds=1 if quick else 3,
    )


# --------------------------------------------------------------------------------------------
# optimize_vs_sweep
# --------------------------------------------------------------------------------------------

# Most comfortable harvester damping per axle of the paper car under a travel limit, on a
# class C road at 20 m/s (coherent tracks, wheelbase delay). The limit is active (travel is
# 9.8 mm at the unconstrained optimum), so the optimum lies on a curved boundary that a grid
# only approaches slowly.
OPTIMIZE_PROBLEM = {
    "variable": [
        {
            "name": f"{axle}_damping",
            "target": "harvester_damping",
            "axle": axle,
            "range": [300.0, 8000.0],
        }
        for axle in ("front", "rear")
    ],
    "road": {"road_class": "C", "speed": 20.0},
    "objective": {"minimize": "rms_weighted_acceleration_m_s2"},
    "constraint": [{"metric": "rms_suspension_travel_m[1]", "max": 0.009}],
}
SWEEP_TOLERANCE = 1e-3  # the sweep must get within 0.1 % of the optimum


def _sweep_to_within(spec, optimum: float, tolerance: float) -> Timed:
    """Grids of 3, 5, 9, 17, ... levels per variable until the best feasible design is within
    ``tolerance`` of ``optimum``; the time is that of the first grid that gets there alone (as
    if the user had known which density to run)."""
    import time

    from regen_suspension.design.sweep.designs import design_batch
    from regen_suspension.design.sweep.evaluate import evaluate_designs
    from regen_suspension.design.sweep.sampling import design_columns

    objective = spec.objective
    limit = spec.constraints[0]
    metrics = tuple(dict.fromkeys((objective.key, limit.metric.key)))
    column = f"{limit.metric.key}_u{limit.metric.unit + 1}"
    points = 3
    while True:
        sweep = spec.sweep_spec(points, metrics)
        start = time.perf_counter()
        columns = design_columns(sweep, range(sweep.n_designs))
        out = evaluate_designs(sweep, design_batch(sweep, columns))
        feasible = out[column] <= limit.limit
        best = float(out[objective.key][feasible].min()) if feasible.any() else math.inf
        seconds = time.perf_counter() - start
        if best <= optimum * (1.0 + tolerance):
            return Timed(seconds, np.array([best, points]))
        points = 2 * points - 1


def _optimize_vs_sweep(quick: bool) -> Case:
    from regen_suspension.design.optimize import optimize, parse_spec

    problem = dict(OPTIMIZE_PROBLEM, solver={"starts": 1 if quick else 3})
    spec = parse_spec(problem, "benchmarks/tasks.py (optimize_vs_sweep)")
    reference = optimize(spec)
    if reference.status != "optimal":
        raise RuntimeError(f"optimize_vs_sweep: the optimiser returned {reference.status}")
    optimum = reference.values[spec.objective.name]
    tolerance = 1e-2 if quick else SWEEP_TOLERANCE
    travel = reference.values[spec.constraints[0].name]
    if not travel >= spec.constraints[0].limit * (1.0 - 1e-6):
        raise RuntimeError("optimize_vs_sweep: the travel limit is meant to be active")
    notes = {"optimum_wk_m_s2": optimum, "sweep_tolerance": tolerance}
    notes |= {f"optimal_{k}": v for k, v in reference.design.items()}
    return Case(
        ours=lambda: np.array([optimize(spec).values[spec.objective.name]]),
        peer=lambda: _sweep_to_within(spec, optimum, tolerance),
        agreement=lambda a, b: abs(b[0] - a[0]) / abs(a[0]),
        rounds=1,  # the sweep side alone takes minutes
        notes=notes,
        checks=lambda a, b: {"sweep_grid_points_per_variable": float(b[1])},
    )


TASKS = (
    Task(
        "frf",
        "frequency response at {size} frequencies, the 14 states as outputs",
        # Restated (issue 21): the response is bound by writing its result, as the 45-output
        # case shows (1.0-1.3x of that floor), so it is judged against the floor, not the peer.
        Target(
            max_error=1e-10,
            max_over_floor=1.5,
            text="within 1.5x of the write floor (ours_over_floor <= 1.5), error <= 1e-10",
        ),
        _frf,
        FRF_FREQUENCIES,
    ),
    Task(
        "frf_45_outputs",
        "the named 45-output system, fresh result; against the time to write that array",
        Target(
            max_error=1e-10,
            max_over_floor=2.0,
            text="within 2x of the write floor (ours_over_floor <= 2), error <= 1e-10",
        ),
        _frf_45_outputs,
    ),
    Task(
        "random_road_metrics",
        "every random-road metric of one design (one Lyapunov solution)",
        Target(min_ratio=10, max_error=1e-8, text=">= 10x"),
        _random_road,
    ),
    Task(
        "newmark",
        "1.5 s half-sine bump, dt = 0.0005 s, Newmark (average acceleration)",
        Target(min_ratio=7, max_error=1e-12, text=">= 7x, error <= 1e-12"),
        _newmark,
    ),
    Task(
        "reference_integration",
        "same case, accurate solution (exact for sinusoidal road pieces)",
        Target(min_ratio=10, max_error=1e-7, text=">= 10x, ours' error <= 1e-7"),
        _reference,
    ),
    Task(
        "nonlinear_bump",
        "full vehicle, 0.2 m bump on units 1, 3 at 30 m/s, 1.5 s, lift-off active",
        # Issue 21: 10x was met at the edge (10.2-10.5x); the target is 20 % above it.
        Target(min_ratio=12, max_error=1e-6, text=">= 12x, harvested energy within 1e-6"),
        _nonlinear_bump,
    ),
    Task(
        "drive_udds_nonlinear",
        "full vehicle through the EPA UDDS (1369 s, 12 km), class-C road, independent tracks",
        Target(min_ratio=10, max_error=1e-3, text=">= 10x, harvested energy within 0.1 %"),
        _drive_udds_nonlinear,
    ),
    Task(
        "mmr_sine",
        "MMR sedan, 0.01 m sine at pi rad/m, 10 m/s, 3 s: clutch events located",
        Target(min_ratio=10, max_error=1e-6, text=">= 10x, harvested energy within 1e-6"),
        _mmr_sine,
    ),
    Task(
        "batch_matrices",
        "M, C, K for {size} parameter sets",
        Target(min_ratio=48, max_error=1e-12, text=">= 48x (20 % above 40x, issue 21)"),
        _batch,
        BATCH_SETS,
    ),
    Task(
        "derive_n4",
        "cold symbolic derivation + code generation, 4 units (fresh interpreter)",
        Target(min_ratio=1.0, max_error=1e-12, max_ours_s=2.0, text="<= 2 s, faster than peer"),
        _derive,
    ),
    Task(
        "optimize_vs_sweep",
        "best design on a random road (2 dampings, travel limit): IPOPT vs the sweep grid "
        "that gets within 0.1 % of it",
        Target(min_ratio=20, max_error=SWEEP_TOLERANCE, text=">= 20x, sweep within 0.1 %"),
        _optimize_vs_sweep,
    ),
)

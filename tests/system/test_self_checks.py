"""Every numerical result checks itself before it is shown: modes (eigen-residual bounds),
harmonic responses (solve residual), energy ledgers (balance), random roads (Lyapunov
residual). The ill-conditioned inputs here gave exit 0 and wrong numbers before; each must now
raise IllConditionedError (exit 2 from the CLI, with the reason), and well-posed neighbours at
the same magnitudes must still pass with accurate numbers (an mpmath reference for modes)."""

from __future__ import annotations

import tomllib
from dataclasses import replace

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from regen_suspension.cli import main
from regen_suspension.errors import IllConditionedError, InputError
from regen_suspension.linear import harmonic
from regen_suspension.linear.energy import TIME_LEDGER_RTOL, time_ledger
from regen_suspension.linear.modes import MODES_RTOL, natural_modes
from regen_suspension.linear.simulation import simulate
from regen_suspension.model import VehicleModel
from regen_suspension.random_road import RoadSpec, random_road_response
from regen_suspension.vehicle import (
    Harvester,
    VehicleFileError,
    paper_vehicle,
    parse_vehicle,
    vehicle_to_toml,
)


def scaled(vehicle, **factors):
    """The vehicle with the named unit fields (and "body" for all body fields) multiplied."""
    body = vehicle.body
    if "body" in factors:
        f = factors.pop("body")
        body = replace(body, **{k: getattr(body, k) * f for k in vars(body)})
    units = tuple(
        replace(u, **{k: getattr(u, k) * f for k, f in factors.items()}) for u in vehicle.units
    )
    return replace(vehicle, body=body, units=units)


def exact_eigenvalues(model: VehicleModel) -> np.ndarray:
    """omega^2 of the pencil (K, M) as given (float entries), in 60-digit arithmetic."""
    mpmath.mp.dps = 60
    m = model.matrices
    A = mpmath.inverse(mpmath.matrix(m.M.tolist())) * mpmath.matrix(m.K.tolist())
    return np.sort([float(mpmath.re(e)) for e in mpmath.eig(A, left=False, right=False)])


def test_error_types():
    assert issubclass(IllConditionedError, InputError) and issubclass(InputError, ValueError)


# --- modes ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "factors",
    [
        {"body": 1e9, "unsprung_mass": 1e9},  # every mass: frequencies scale, nothing else
        {"body": 1e-300, "unsprung_mass": 1e-300},
        {"spring_stiffness": 1e300, "tire_stiffness": 1e300},
        {"spring_stiffness": 1e-300, "tire_stiffness": 1e-300},
        {"unsprung_mass": 1e9},
    ],
)
def test_modes_of_uniformly_scaled_vehicles_are_accurate(factors):
    model = VehicleModel(scaled(paper_vehicle(), **factors))
    omega2 = natural_modes(model).omega ** 2
    np.testing.assert_allclose(omega2, exact_eigenvalues(model), rtol=MODES_RTOL)


@pytest.mark.parametrize(
    "factors",
    [
        {"tire_stiffness": 1e9},  # wheel hop 3e4 times body bounce: bound 1e-5
        {"tire_stiffness": 1e-9},
        {"unsprung_mass": 1e-9},
        {"tire_stiffness": 1e300},
        {"unsprung_mass": 1e300},
    ],
)
def test_ill_conditioned_modes_raise(factors):
    with pytest.raises(IllConditionedError, match="natural modes of 'paper sedan'"):
        natural_modes(VehicleModel(scaled(paper_vehicle(), **factors)))


@settings(max_examples=25, deadline=None)
@given(
    st.sampled_from(["spring_stiffness", "tire_stiffness", "unsprung_mass", "body"]),
    st.integers(-12, 12),
)
def test_modes_are_accurate_or_refused(field, exponent):
    """Over extreme magnitudes: either within MODES_RTOL of the exact eigenvalues, or refused."""
    model = VehicleModel(scaled(paper_vehicle(), **{field: 10.0**exponent}))
    try:
        omega2 = natural_modes(model).omega ** 2
    except IllConditionedError:
        return
    np.testing.assert_allclose(omega2, exact_eigenvalues(model), rtol=MODES_RTOL)


def test_modes_cli_refuses_with_exit_2(tmp_path, capsys):
    """Inside the file bounds but 1e11 between body and wheel-hop stiffness per mass."""
    path = tmp_path / "stiff_tires.toml"
    vehicle = scaled(paper_vehicle(), spring_stiffness=1e-4, tire_stiffness=1e5)
    path.write_text(vehicle_to_toml(vehicle))
    assert main(["modes", "--vehicle", str(path)]) == 2
    err = capsys.readouterr().err
    assert "ill-conditioned" in err and "Traceback" not in err


# --- harmonic ---------------------------------------------------------------------------------


@pytest.mark.parametrize("solve", [harmonic.direct, harmonic.modal])
def test_harmonic_with_huge_harvester_damping_raises(solve):
    """C = 1e300 N s/m gave negative input power: the solve residual is 2.5 of the forcing."""
    v = paper_vehicle()
    v = replace(v, units=tuple(replace(u, harvester_damping=1e300) for u in v.units))
    with pytest.raises(IllConditionedError, match="ill-conditioned at omega = 20 rad/s"):
        solve(VehicleModel(v), [20.0], np.ones(4))


def test_well_posed_harmonic_solves_pass_far_below_the_tolerance(monkeypatch):
    seen = []
    check = harmonic.check_solution

    def spy(dynamic, x, rhs, omega, what):
        r = np.abs(np.einsum("wij,wj->wi", dynamic, x) - rhs).max(axis=1)
        seen.append(np.max(r / np.abs(rhs).max(axis=1)))
        check(dynamic, x, rhs, omega, what)

    monkeypatch.setattr(harmonic, "check_solution", spy)
    omega = np.linspace(0.1, 200.0, 2000)
    for scale in (0.0, 1.0, 100.0):
        model = VehicleModel(paper_vehicle().with_damping_scale(scale))
        harmonic.direct(model, omega, np.ones(4))
        harmonic.modal(model, omega, np.ones(4))
    assert max(seen) < 1e-3 * harmonic.SOLVE_RTOL


def exact_harmonic(model: VehicleModel, omega: float, road: np.ndarray) -> np.ndarray:
    """Q of (K - w^2 M + j w C) Q = (K_road + j w C_road) H in 400-digit arithmetic (the
    matrix entries span up to 1e300, so 60 digits would not resolve the small ones)."""
    mpmath.mp.dps = 400
    m = model.matrices
    w = mpmath.mpf(omega)
    rows, cols = m.M.shape
    A = mpmath.matrix(rows, cols)
    for i in range(rows):
        for j in range(cols):
            A[i, j] = (
                mpmath.mpf(m.K[i, j])
                - w**2 * mpmath.mpf(m.M[i, j])
                + 1j * w * mpmath.mpf(m.C[i, j])
            )
    f = mpmath.matrix(rows, 1)
    for i in range(rows):
        f[i] = sum(
            (mpmath.mpf(m.K_road[i, j]) + 1j * w * mpmath.mpf(m.C_road[i, j])) * complex(road[j])
            for j in range(len(road))
        )
    q = mpmath.lu_solve(A, f)
    return np.array([complex(q[i]) for i in range(rows)])


@settings(max_examples=20, deadline=None)
@given(
    st.sampled_from(["harvester_damping", "tire_damping", "tire_stiffness", "unsprung_mass"]),
    st.integers(-12, 300).filter(lambda e: e <= 12 or e % 50 == 0),
    st.sampled_from([0.5, 8.4, 54.0, 150.0]),
)
def test_harmonic_responses_are_accurate_or_refused(field, exponent, omega):
    """Over extreme magnitudes: within 1e-6 of a 60-digit solve (relative to the largest
    displacement), or refused with IllConditionedError; never a silently wrong number."""
    vehicle = scaled(paper_vehicle(), **{field: 10.0**exponent})
    model = VehicleModel(vehicle)
    road = np.array([1.0, 0.0, 1.0, 0.0])
    try:
        q = harmonic.direct(model, [omega], road).q[0]
    except IllConditionedError:
        return
    exact = exact_harmonic(model, omega, road)
    assert np.abs(q - exact).max() <= 1e-6 * np.abs(exact).max()


def test_harmonic_cli_refuses_huge_damping_scale(capsys):
    """Refused by the option's bound first; past it the solve's self-check would."""
    assert main(["harmonic", "--speed", "20", "--damping-scale", "1e300"]) == 2
    assert "--damping-scale: must be <= 1000" in capsys.readouterr().err


# --- time histories ---------------------------------------------------------------------------


def _with_inductance(inductance: float):
    v = paper_vehicle()
    h = Harvester(141.4, 4.0, 4.0, inductance)
    return replace(
        v, units=tuple(replace(u, harvester=h, harvester_damping=h.damping) for u in v.units)
    )


def _bump(model, dt=5e-4, duration=0.5):
    t = np.arange(0.0, duration, dt)
    s = 30.0 * t
    on = s <= np.pi
    h = np.zeros((t.size, 4))
    hd = np.zeros((t.size, 4))
    h[:, [0, 2]] = (0.2 * np.sin(s) * on)[:, None]
    hd[:, [0, 2]] = (0.2 * 30.0 * np.cos(s) * on)[:, None]
    return simulate(model, h, hd, dt, method="exact")


def test_tiny_coil_inductance_is_refused_by_the_ledger():
    """L = 1e-20 H: the exact method reported more harvested energy than input (residual 0.88)."""
    model = VehicleModel(_with_inductance(1e-20))
    response = _bump(model)
    assert time_ledger(model, response, check=False).relative_residual > 0.5
    with pytest.raises(IllConditionedError, match="energy ledger of the time history"):
        time_ledger(model, response)


def test_a_realistic_coil_balances():
    model = VehicleModel(_with_inductance(1e-3))
    assert time_ledger(model, _bump(model)).relative_residual < 1e-3 * TIME_LEDGER_RTOL


def test_simulate_cli_refuses_an_unbalanced_ledger(tmp_path, capsys):
    path = tmp_path / "coil.toml"
    # 1e-20 H is outside the file bounds, so build the run through the bounds' gap: a coarse
    # step on a realistic vehicle leaves a ledger residual far above the tolerance (at 6 m/s the
    # step resolves the bump, which simulate checks first, but not the wheel hop).
    path.write_text(vehicle_to_toml(paper_vehicle()))
    code = main(["simulate", "--vehicle", str(path), "--road", "ramp", "--speed", "6",
                 "--method", "exact", "--dt", "0.05", "--duration", "1.5"])  # fmt: skip
    assert code == 2
    assert "energy ledger" in capsys.readouterr().err


# --- random roads -----------------------------------------------------------------------------


def test_lyapunov_residual_refuses_an_ill_conditioned_vehicle():
    """Tires 1e6 times stiffer: the Lyapunov solution leaves 0.4 of the forcing."""
    model = VehicleModel(scaled(paper_vehicle(), tire_stiffness=1e6))
    with pytest.raises(IllConditionedError, match="Lyapunov"):
        random_road_response(model, RoadSpec("C", 20.0, tracks="coherent", wheelbase_delay=False))


def test_lyapunov_solver_failure_is_an_ill_conditioned_error():
    v = paper_vehicle()  # dampings x 1e8, past with_damping_scale's bound (the Python API)
    units = tuple(replace(u, harvester_damping=1e8 * u.harvester_damping) for u in v.units)
    model = VehicleModel(replace(v, units=units))
    with pytest.raises(IllConditionedError, match="Lyapunov"):
        random_road_response(model, RoadSpec("C", 20.0, tracks="coherent", wheelbase_delay=False))


@pytest.mark.parametrize(
    "factors",
    [
        {"harvester_damping": 1e9},  # Re(eig) = +1e-7 by rounding: not "unstable"
        {"body": 1e-9},  # the quasi-static check flagged rounding as an inconsistency
        {"spring_stiffness": 1e9},
    ],
)
def test_random_road_on_extreme_vehicles_is_refused_as_ill_conditioned(factors):
    model = VehicleModel(scaled(paper_vehicle(), **factors))
    with pytest.raises(IllConditionedError):
        random_road_response(
            model, RoadSpec("C", 20.0, tracks="independent", wheelbase_delay=False)
        )


# --- vehicle files: magnitude bounds and layout -----------------------------------------------


def paper_dict() -> dict:
    return tomllib.loads(vehicle_to_toml(paper_vehicle()))


def problems_of(data) -> list[str]:
    with pytest.raises(VehicleFileError) as info:
        parse_vehicle(data, "v.toml")
    return info.value.problems


@pytest.mark.parametrize(
    ("table", "key", "value", "why"),
    [
        ("body", "mass", 1e-9, "body mass = 1e-09 kg"),
        ("body", "roll_inertia", 1e-9, "J_X / M = 6.94e-13 m^2"),
        ("body", "pitch_inertia", 1e300, "J_Y / M = 6.94e+296 m^2"),
        ("unit", "x", 1e300, "position = 1.02e+300 m"),  # the first unit's own x is 1.016
        ("unit", "unsprung_mass", 1e9, "m / M = 6.94e+05"),
        ("unit", "spring_stiffness", 1e300, "K / M = 6.94e+296 s^-2"),
        ("unit", "tire_stiffness", 1e14, "k / m = 1.25e+12 s^-2"),
        ("unit", "harvester_damping", 1e300, "C / sqrt(K m) = 5.98e+296"),
        ("unit", "tire_damping", 1e9, "c / sqrt(k m) = 2.5e+05"),
    ],
)
def test_impossible_magnitudes_are_rejected_with_the_ratio(table, key, value, why):
    data = paper_dict()
    target = data["body"] if table == "body" else data["unit"][0]
    target[key] = value * (1.016 if key == "x" else 1.0)
    where = "body" if table == "body" else 'unit 1 ("front right")'
    # Other keys measured against this one may be out of range too; this key's own message:
    (problem,) = [p for p in problems_of(data) if p.startswith(f'{where}: key "{key}"')]
    assert why in problem and "beyond what any vehicle has" in problem


def test_electrical_bounds_and_no_overflow_in_the_derived_damping():
    data = paper_dict()
    unit = data["unit"][0]
    del unit["harvester_damping"]
    unit["harvester"] = {
        "flux_length": 1e155,  # (B l)^2 overflowed (OverflowError) before
        "coil_resistance": 4.0,
        "load_resistance": 4.0,
    }
    problems = problems_of(data)
    assert any('harvester: key "flux_length"' in p for p in problems)
    assert any('"harvester_damping" (from [unit.harvester]' in p for p in problems)
    for unit in data["unit"]:
        unit.pop("harvester_damping", None)
        unit["harvester"] = {
            "flux_length": 140.0,
            "coil_resistance": 4.0,
            "load_resistance": 4.0,
            "inductance": 1e-20,
        }
    problems = problems_of(data)
    assert len(problems) == 4
    assert all("coil time constant L / (R + r) = 1.25e-21 s" in p for p in problems)


def test_huge_positions_do_not_overflow_the_layout_check():
    """Positions of 1e300 m gave false "same point" messages; now only the bounds speak."""
    data = paper_dict()
    for unit in data["unit"]:
        unit["x"] *= 1e300
        unit["y"] *= 1e300
    problems = problems_of(data)
    assert len(problems) == 8 and not any("same point" in p for p in problems)


def test_the_paper_sedan_and_the_examples_are_within_bounds(examples_dir):
    from regen_suspension.vehicle import load_vehicle

    parse_vehicle(paper_dict(), "paper.toml")
    for path in sorted(examples_dir.glob("*.toml")):
        if "unit" in tomllib.loads(path.read_text()):
            load_vehicle(path)


def test_batched_modes_flag_each_design_and_match_the_single_solver():
    """Sweeps use the same solver: a stack with one ill-conditioned design flags that one."""
    from regen_suspension.linear.modes import undamped_eigen

    good = VehicleModel(paper_vehicle())
    bad = VehicleModel(scaled(paper_vehicle(), tire_stiffness=1e9))
    M = np.stack([good.matrices.M, bad.matrices.M, good.matrices.M])
    K = np.stack([good.matrices.K, bad.matrices.K, good.matrices.K])
    solution = undamped_eigen(M, K, with_shapes=False)
    assert solution.failed.tolist() == [False, True, False] and solution.shapes is None
    np.testing.assert_allclose(
        np.sqrt(solution.omega2[0]), natural_modes(good).omega, rtol=1e-14, atol=0
    )


@pytest.mark.parametrize("exponent", [-20, -18, -16, -14, -12, -9, -7, -5])
def test_tiny_inductances_give_the_damper_result_or_are_refused(exponent):
    """As L -> 0 the RL-circuit model tends to the damper C = (B l)^2 / (R + r): the exact
    method's harvested energy must match the damper model's (same road, same step) to the
    ledger's guarantee (about 3 x TIME_LEDGER_RTOL; L = 1e-16 H is 1.6 % off), or the run must
    be refused."""
    rl = VehicleModel(_with_inductance(10.0**exponent))
    damper_vehicle = _with_inductance(1e-3)
    damper_vehicle = replace(
        damper_vehicle, units=tuple(replace(u, harvester=replace(u.harvester, inductance=None))
                                    for u in damper_vehicle.units)
    )  # fmt: skip
    damper = VehicleModel(damper_vehicle)
    reference = time_ledger(damper, _bump(damper)).total_harvested_j
    try:
        harvested = time_ledger(rl, _bump(rl)).total_harvested_j
    except IllConditionedError:
        return
    assert harvested == pytest.approx(reference, rel=3 * TIME_LEDGER_RTOL)

"""Property-based tests over random valid vehicles (N = 3..8 units, random layouts and
parameters, damper or RL-circuit harvesters): symmetric M, C, K; positive definite M, K; the
energy identity at random states through the generated code; ledger balance along simulated
trajectories and in the harmonic steady state.

Topologies the package does not ship (3, 5, 7, 8 units) come from the session's generated
folder (tests/conftest.py; the runtime memoises loaded topologies, so each is derived once).
Hypothesis runs derandomized with a fixed budget, so CI is deterministic.
"""

from __future__ import annotations

import functools
import itertools

import casadi as ca
import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from regen_suspension.linear import harmonic
from regen_suspension.linear.simulation import simulate
from regen_suspension.model import CACHE_ENV, VehicleModel, generated_function, parameter_layout
from regen_suspension.vehicle import Body, Harvester, Unit, Vehicle

# Needs the derivation of four topologies the package does not ship (once per session).
pytestmark = pytest.mark.slow

PROFILE = settings(
    max_examples=50,
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


@pytest.fixture(scope="module", autouse=True)
def runtime_cache(generated_topologies):
    """Point the runtime's cache at the session's unshipped topologies (derived once)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(CACHE_ENV, str(generated_topologies))
        yield generated_topologies


def log_uniform(lo, hi):
    return st.floats(np.log(lo), np.log(hi)).map(np.exp)


@st.composite
def vehicles(draw):
    n = draw(st.integers(3, 8))
    xy = st.tuples(st.floats(-3.0, 3.0), st.floats(-1.5, 1.5))
    points = np.array(draw(st.lists(xy, min_size=n, max_size=n)))
    # A valid layout: no two units closer than 0.1 m, clearly off a common line.
    spread = np.linalg.svd(points - points.mean(axis=0), compute_uv=False)
    gaps = [np.linalg.norm(a - b) for a, b in itertools.combinations(points, 2)]
    assume(min(gaps) > 0.1 and spread[-1] > 0.2 * spread[0] and spread[-1] > 0.3)
    electrical = draw(st.booleans())
    body = Body(
        draw(log_uniform(200.0, 2e4)), draw(log_uniform(100.0, 1e5)), draw(log_uniform(100.0, 1e5))
    )
    units = []
    for i, (x, y) in enumerate(points):
        harvester = None
        damping = draw(log_uniform(100.0, 2e4))
        if electrical:
            harvester = Harvester(
                draw(log_uniform(20.0, 400.0)),
                draw(log_uniform(0.5, 10.0)),
                draw(log_uniform(0.5, 50.0)),
                draw(log_uniform(1e-4, 5e-2)),
            )
            damping = harvester.damping
        units.append(
            Unit(
                name=f"unit {i + 1}",
                x=float(x),
                y=float(y),
                spring_stiffness=draw(log_uniform(1e4, 5e5)),
                harvester_damping=damping,
                unsprung_mass=draw(log_uniform(20.0, 500.0)),
                tire_stiffness=draw(log_uniform(1e5, 2e6)),
                tire_damping=draw(st.floats(0.0, 500.0)),
                harvester=harvester,
            )
        )
    return Vehicle("random", body, tuple(units))


def is_positive_definite(a: np.ndarray) -> bool:
    """Cholesky of the diagonally scaled matrix (mixed units: m and rad)."""
    d = 1.0 / np.sqrt(np.diag(a))
    try:
        np.linalg.cholesky(a * d[:, None] * d[None, :])
    except np.linalg.LinAlgError:
        return False
    return True


@given(vehicles())
@PROFILE
def test_matrices_symmetric_and_definite(vehicle):
    m = VehicleModel(vehicle).matrices
    for name in ("M", "C", "K"):
        a = getattr(m, name)
        np.testing.assert_allclose(a, a.T, rtol=0, atol=1e-12 * np.abs(a).max(), err_msg=name)
    assert np.all(np.diag(m.M) > 0) and np.count_nonzero(m.M - np.diag(np.diag(m.M))) == 0
    assert is_positive_definite(m.K)
    assert np.all(np.linalg.eigvalsh(m.C) > -1e-9 * np.abs(m.C).max())  # dissipative


@functools.cache
def balance_function(n: int) -> ca.Function:
    """dE/dt + D - P of both splits for the RL-circuit model, from the generated functions.

    d/dt by CasADi's derivative of the generated energy along x_e' = A x_e + B u (generated
    circuit state space) and h' = h_dot. Also returns a scale |P| + |D| + |dE/dt|.
    """
    nq = 3 + n
    xe, h, hd = ca.SX.sym("x_e", 2 * nq + n), ca.SX.sym("h", n), ca.SX.sym("h_dot", n)
    layout = parameter_layout(n)
    p, e = ca.SX.sym("p", len(layout.names)), ca.SX.sym("e", len(layout.circuit_names))
    mech = generated_function(n, "energy")(
        x=xe[: 2 * nq], h=h, h_dot=hd, p=p, load_share=ca.DM.ones(n)
    )
    coil = generated_function(n, "circuit_energy")(x_e=xe, p=p, e=e)
    ss = generated_function(n, "circuit_state_space")(p=p, e=e)
    xe_dot = ss["A"] @ xe + ss["B"] @ ca.vertcat(h, hd)
    losses = ca.sum1(mech["harvester_dissipation"] + coil["coil_loss"] + coil["harvested_power"])
    out = []
    for potential, tire, inflow in (
        ("potential_paper", "tire_dissipation_paper", "input_power_paper"),
        ("potential_physical", "tire_loss_physical", "road_power_physical"),
    ):
        stored = mech["kinetic"] + mech[potential] + ca.sum1(coil["magnetic"])
        rate = ca.jtimes(stored, xe, xe_dot) + ca.jtimes(stored, h, hd)
        dissipation = losses + ca.sum1(mech[tire])
        out += [rate + dissipation - ca.sum1(mech[inflow]), ca.fabs(rate) + dissipation]
    return ca.Function("balance", [xe, h, hd, p, e], out)


@given(vehicles(), st.integers(0, 2**32 - 1))
@PROFILE
def test_energy_identity_at_random_states(vehicle, seed):
    """The generated energy terms, dynamics and circuit obey dE/dt + D = P pointwise; the
    damper model is the same circuit with B l = 0 on top of the mechanical damper C_l."""
    model = VehicleModel(vehicle)
    n, nq = vehicle.n_units, model.n_dofs
    rng = np.random.default_rng(seed)
    if model.has_circuit:
        p, e = model.circuit_parameters
    else:
        # Bl = 0: the coil is decoupled (r = R = L = 1 keep its equation regular).
        p, e = model.p, np.zeros(len(model.layout.circuit_names))
        for base in ("r", "R", "L"):
            e[model.layout.circuit_columns(base)] = 1.0
    f = balance_function(n)
    for _ in range(5):
        xe = rng.normal(size=2 * nq + n) * np.r_[np.full(nq, 0.05), np.full(nq, 0.5), np.ones(n)]
        h, hd = rng.normal(0, 0.05, n), rng.normal(0, 0.5, n)
        res_paper, scale_paper, res_phys, scale_phys = (float(v) for v in f(xe, h, hd, p, e))
        inflow = generated_function(n, "energy")(
            x=xe[: 2 * nq], h=h, h_dot=hd, p=p, load_share=np.ones(n)
        )
        in_paper, in_phys = (
            float(ca.sum1(ca.fabs(inflow[k]))) for k in ("input_power_paper", "road_power_physical")
        )
        assert abs(res_paper) <= 1e-10 * (scale_paper + in_paper)
        assert abs(res_phys) <= 1e-10 * (scale_phys + in_phys)


@given(vehicles(), st.integers(0, 2**32 - 1))
@PROFILE
def test_ledger_balances_along_trajectories_and_in_steady_state(vehicle, seed):
    model = VehicleModel(vehicle)
    n = vehicle.n_units
    rng = np.random.default_rng(seed)
    omega_max = np.abs(np.linalg.eigvals(model.state_space[0])).max()
    # Random sinusoids per unit, from rest; exact method (RL circuit when inductances given).
    omega = rng.uniform(0.5, omega_max / 3)
    amplitude, phase = rng.uniform(0.0, 0.05, n), rng.uniform(0, 2 * np.pi, n)
    dt = 0.01 / omega_max
    t = np.arange(1500)[:, None] * dt
    h = amplitude * np.sin(omega * t + phase)
    hd = amplitude * omega * np.cos(omega * t + phase)
    ledger = simulate(model, h, hd, dt, "exact").ledger
    # Trapezoid error <~ (omega_max dt)^2 / 12 ~ 1e-5 of the flows (observed <~ 1e-6).
    assert ledger.relative_residual < 1e-5
    assert ledger.relative_residual_physical < 1e-5
    # Steady state (circuit model when inductances given): balance to round-off.
    freqs = rng.uniform(0.1, 2.0, 3) * omega_max
    road = amplitude * np.exp(1j * phase)
    p = harmonic.steady_state(model, freqs, road).ledger
    dissipation = (p.harvester_dissipation_w + p.tire_dissipation_w).sum(axis=1)
    assert np.all(np.abs(p.residual_w) <= 1e-9 * dissipation)
    loss = (p.harvester_dissipation_w + p.tire_loss_w).sum(axis=1)
    assert np.all(np.abs(p.residual_physical_w) <= 1e-9 * loss)
    np.testing.assert_allclose(
        p.harvested_power_w + p.coil_loss_w, p.harvester_dissipation_w, rtol=1e-12, atol=1e-15
    )

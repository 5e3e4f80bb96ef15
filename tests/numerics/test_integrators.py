"""Tests of regen_suspension.numerics.integrators against closed forms, the plain loop and SciPy.

References used: continuous SDOF closed forms (free, step, ramp, harmonic); the exact discrete
solution of average-acceleration Newmark for an SDOF (it is the trapezoidal rule, so its
eigenvalues are (1 + s dt/2) / (1 - s dt/2) for each continuous root s, and a harmonic input
sees the "warped" frequency (2/dt) tan(w dt/2)); the plain per-step loop in benchmarks/; the
discrete energy identity of the trapezoidal rule; scipy.signal.lsim and cont2discrete.
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import scipy.signal as sig

from regen_suspension.numerics.integrators import (
    TimeHistory,
    discretize,
    exact_foh,
    exact_second_order,
    linear_recurrence,
    newmark,
    newmark_map,
    second_order_state_space,
)

_spec = importlib.util.spec_from_file_location(
    "plain_newmark", Path(__file__).resolve().parents[2] / "benchmarks" / "plain_newmark.py"
)
_plain = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_plain)
plain_newmark = _plain.plain_newmark

# SDOF: m [kg], k [N/m] (w = 20 rad/s), c [N s/m] for 5 % damping.
M1, K1 = 2.0, 800.0
W1 = np.sqrt(K1 / M1)
C1 = 2 * 0.05 * np.sqrt(K1 * M1)


def rel_err(x, ref):
    """Largest deviation relative to the largest reference magnitude."""
    return np.max(np.abs(np.asarray(x) - ref)) / np.max(np.abs(ref))


# --- continuous SDOF closed forms (m x'' + c x' + k x = F) -------------------------------------


def free(t, x0, v0, m=M1, c=C1, k=K1):
    """Underdamped free response (x, v)."""
    wn = np.sqrt(k / m)
    z = c / (2 * np.sqrt(k * m))
    wd = wn * np.sqrt(1 - z**2)
    e = np.exp(-z * wn * t)
    x = e * (x0 * np.cos(wd * t) + (v0 + z * wn * x0) / wd * np.sin(wd * t))
    v = e * (v0 * np.cos(wd * t) - (wn**2 * x0 + z * wn * v0) / wd * np.sin(wd * t))
    return x, v


def with_particular(t, xp, vp, x0, v0, c=C1):
    """Particular solution (sampled, with its t=0 values first) plus the free part."""
    xh, vh = free(t, x0 - xp[0], v0 - vp[0], c=c)
    return xp + xh, vp + vh


def sdof_cases(t, c=C1):
    """name -> (force samples, exact x, exact v, q0, v0) for the SDOF."""
    x0, v0 = 0.01, -0.3
    F0, r, Fh, Om = 5.0, 40.0, 3.0, 13.0
    H = 1.0 / (K1 - M1 * Om**2 + 1j * c * Om)
    ramp_x = r / K1 * (t - c / K1)
    harm = H * Fh * np.exp(1j * Om * t)
    cases = {
        "free": (0 * t, *free(t, x0, v0, c=c)),
        "step": (F0 + 0 * t, *with_particular(t, F0 / K1 + 0 * t, 0 * t, x0, v0, c=c)),
        "ramp": (r * t, *with_particular(t, ramp_x, r / K1 + 0 * t, x0, v0, c=c)),
        "harmonic": (
            Fh * np.sin(Om * t),
            *with_particular(t, harm.imag, (1j * Om * harm).imag, x0, v0, c=c),
        ),
    }
    return {name: (F, x, v, x0, v0) for name, (F, x, v) in cases.items()}


def sdof(method, F, dt, x0, v0, c=C1):
    return method([[M1]], [[c]], [[K1]], F[:, None], dt, [x0], [v0])


# --- exact FOH ---------------------------------------------------------------------------------


@pytest.mark.parametrize("c", [0.0, C1], ids=["undamped", "damped"])
@pytest.mark.parametrize("case", ["free", "step", "ramp"])
def test_exact_second_order_is_exact_for_piecewise_linear_force(case, c):
    dt = 0.01  # coarse on purpose (w dt = 0.2): exactness must not come from a small step
    t = dt * np.arange(501)
    F, x, v, x0, v0 = sdof_cases(t, c)[case]
    th = sdof(exact_second_order, F, dt, x0, v0, c)
    assert isinstance(th, TimeHistory)
    np.testing.assert_allclose(th.t, t, rtol=0, atol=1e-12)
    assert rel_err(th.q[:, 0], x) < 1e-10
    assert rel_err(th.v[:, 0], v) < 1e-10
    assert rel_err(th.a[:, 0], (F - c * v - K1 * x) / M1) < 1e-10


def test_exact_second_order_harmonic_converges_at_second_order():
    # A sine is not piecewise linear: FOH interpolation error is O(dt^2).
    errs = []
    for dt in (4e-3, 2e-3, 1e-3):
        t = dt * np.arange(round(2.0 / dt) + 1)
        F, x, _, x0, v0 = sdof_cases(t)["harmonic"]
        errs.append(rel_err(sdof(exact_second_order, F, dt, x0, v0).q[:, 0], x))
    orders = np.log2(np.array(errs[:-1]) / errs[1:])
    assert np.all((orders > 1.8) & (orders < 2.2)), orders
    assert errs[-1] < 1e-5


def test_zoh_is_exact_for_a_step_and_matches_cont2discrete():
    A, B = second_order_state_space([[M1]], [[C1]], [[K1]])
    dt = 0.01
    rng = np.random.default_rng(3)
    u = rng.standard_normal((301, 1))  # staircase input: ZOH is exact for it by definition
    x0 = np.array([0.01, -0.2])
    _, x = exact_foh(A, B, u, dt, x0, hold="zoh")
    Ad, Bd, *_ = sig.cont2discrete((A, B, np.eye(2), np.zeros((2, 1))), dt, method="zoh")
    _, y, _ = sig.dlsim((Ad, Bd, np.eye(2), np.zeros((2, 1)), dt), u, x0=x0)
    assert rel_err(x, y) < 1e-12

    t = dt * np.arange(301)
    F, xs, vs, q0, v0 = sdof_cases(t)["step"]
    _, x = exact_foh(A, B, F, dt, [q0, v0], hold="zoh")  # 1-D input allowed for one input
    assert rel_err(x[:, 0], xs) < 1e-10
    assert rel_err(x[:, 1], vs) < 1e-10


def test_foh_matches_scipy_lsim_on_smooth_input():
    M, C, K = three_dof()
    A, Bf = second_order_state_space(M, C, K)
    dt = 2e-3
    t = dt * np.arange(1501)
    u = np.column_stack([np.sin(7 * t), np.cos(3 * t) * t, np.exp(-t)])
    x0 = np.array([0.01, -0.02, 0.0, 0.1, 0.0, -0.1])
    tt, x = exact_foh(A, Bf, u, dt, x0)
    _, y, _ = sig.lsim((A, Bf, np.eye(6), np.zeros((6, 3))), u, t, X0=x0, interp=True)
    np.testing.assert_allclose(tt, t, rtol=0, atol=1e-12)
    assert rel_err(x, y) < 1e-10


# --- Newmark against its exact discrete solution -----------------------------------------------


def trapezoidal_free(k, dt, x0, v0, c):
    """Exact Newmark (average acceleration) free response of the SDOF at steps k, via modes."""
    s = np.roots([M1, c, K1])  # continuous roots; the map has the same eigenvectors [1, s]
    lam = (1 + s * dt / 2) / (1 - s * dt / 2)
    V = np.array([[1, 1], s])
    coef = np.linalg.solve(V, np.array([x0, v0], dtype=complex))
    modes = coef * lam ** k[:, None]
    return (modes @ V.T).real.T  # rows: q, v


@pytest.mark.parametrize("c", [0.0, C1], ids=["undamped", "damped"])
def test_newmark_free_vibration_equals_its_discrete_closed_form(c):
    dt = 0.01
    k = np.arange(1001)
    F, _, _, x0, v0 = sdof_cases(dt * k, c)["free"]
    th = sdof(newmark, F, dt, x0, v0, c)
    q, v = trapezoidal_free(k, dt, x0, v0, c)
    assert rel_err(th.q[:, 0], q) < 1e-12
    assert rel_err(th.v[:, 0], v) < 1e-12


def test_newmark_period_elongation():
    # Undamped, q0 = 1, v0 = 0: q_k = cos(w_h t_k), v_k = -w sin(w_h t_k), tan(w_h dt/2) = w dt/2.
    dt = 0.02
    t = dt * np.arange(2001)
    th = sdof(newmark, 0 * t, dt, 1.0, 0.0, c=0.0)
    w_h = 2 / dt * np.arctan(W1 * dt / 2)
    assert rel_err(th.q[:, 0], np.cos(w_h * t)) < 1e-12
    assert rel_err(th.v[:, 0], -W1 * np.sin(w_h * t)) < 1e-12
    # The elongation is real and of the textbook size (w dt)^2 / 12 for small w dt.
    assert 2 * np.pi / w_h / (2 * np.pi / W1) - 1 == pytest.approx((W1 * dt) ** 2 / 12, rel=0.02)


def test_newmark_step_response_equals_its_discrete_closed_form():
    dt = 0.01
    k = np.arange(801)
    F, _, _, x0, v0 = sdof_cases(dt * k)["step"]
    th = sdof(newmark, F, dt, x0, v0)
    q, v = trapezoidal_free(k, dt, x0 - F[0] / K1, v0, C1)  # static solution is a fixed point
    assert rel_err(th.q[:, 0], F[0] / K1 + q) < 1e-12
    assert rel_err(th.v[:, 0], v) < 1e-12


def test_newmark_harmonic_steady_state_sees_the_warped_frequency():
    dt, Om, Fh = 0.01, 13.0, 3.0
    t = dt * np.arange(1001)
    tau = 2j / dt * np.tan(Om * dt / 2)  # the discrete d/dt of e^(i Om t)
    Q = Fh / (K1 + C1 * tau + M1 * tau**2)
    z = np.exp(1j * Om * t)
    # Start on the discrete steady state: the whole history is then the particular solution.
    th = sdof(newmark, Fh * np.sin(Om * t), dt, Q.imag, (tau * Q).imag)
    assert rel_err(th.q[:, 0], (Q * z).imag) < 1e-12
    assert rel_err(th.v[:, 0], (tau * Q * z).imag) < 1e-12
    assert rel_err(th.a[:, 0], (tau**2 * Q * z).imag) < 1e-12


# --- Newmark against the continuous closed forms -----------------------------------------------


@pytest.mark.parametrize("case", ["free", "step", "ramp", "harmonic"])
def test_newmark_converges_at_second_order(case):
    errs = []
    for dt in (4e-3, 2e-3, 1e-3):
        t = dt * np.arange(round(2.0 / dt) + 1)
        F, x, v, x0, v0 = sdof_cases(t)[case]
        th = sdof(newmark, F, dt, x0, v0)
        errs.append(max(rel_err(th.q[:, 0], x), rel_err(th.v[:, 0], v)))
    orders = np.log2(np.array(errs[:-1]) / errs[1:])
    assert np.all((orders > 1.8) & (orders < 2.2)), orders


# --- multi-DOF ---------------------------------------------------------------------------------


def three_dof():
    """A 3-mass chain with non-proportional damping (SI: kg, N s/m, N/m)."""
    M = np.diag([10.0, 2.0, 1.0])
    K = np.array([[3e3, -2e3, 0.0], [-2e3, 5e3, -3e3], [0.0, -3e3, 3e3]]) + np.diag([1e3, 0, 0])
    C = np.array([[30.0, -20.0, 0.0], [-20.0, 21.0, -1.0], [0.0, -1.0, 1.0]])
    return M, C, K


def three_dof_force(nt, dt):
    t = dt * np.arange(nt)
    rng = np.random.default_rng(7)
    return np.column_stack(
        [100 * np.sin(5 * t), 20 * (t > 0.3) + rng.standard_normal(nt), 10 * np.cos(40 * t)]
    )


@pytest.mark.parametrize(
    ("damped", "beta", "gamma"),
    [(True, 0.25, 0.5), (False, 0.25, 0.5), (True, 0.3025, 0.6)],
    ids=["average-acceleration", "undamped", "numerically-damped"],
)
def test_newmark_equals_plain_loop(damped, beta, gamma):
    M, C, K = three_dof()
    C = C if damped else 0 * C
    dt = 1e-3
    F = three_dof_force(3001, dt)
    q0, v0 = np.array([0.01, 0.0, -0.02]), np.array([0.0, 0.5, 0.0])
    th = newmark(M, C, K, F, dt, q0, v0, beta=beta, gamma=gamma)
    q, v, a = plain_newmark(M, C, K, F, dt, q0, v0, beta=beta, gamma=gamma)
    assert rel_err(th.q, q) < 1e-12
    assert rel_err(th.v, v) < 1e-12
    assert rel_err(th.a, a) < 1e-12


def test_newmark_conserves_energy_of_undamped_free_system():
    M, _, K = three_dof()
    th = newmark(M, 0 * M, K, np.zeros((3001, 3)), 5e-3, [0.01, 0.0, -0.02], [0.0, 0.5, 0.0])
    energy = 0.5 * np.einsum("ki,ij,kj->k", th.v, M, th.v) + 0.5 * np.einsum(
        "ki,ij,kj->k", th.q, K, th.q
    )
    assert np.max(np.abs(energy - energy[0])) / energy[0] < 1e-12


def test_newmark_discrete_energy_balance_with_damping_and_force():
    # Trapezoidal rule: E_k+1 - E_k = dq . (F_k + F_k+1) / 2 - (dt / 4) vs . C vs, vs = v_k + v_k+1.
    M, C, K = three_dof()
    dt = 2e-3
    F = three_dof_force(2001, dt)
    th = newmark(M, C, K, F, dt, [0.01, 0.0, -0.02], [0.0, 0.5, 0.0])
    energy = 0.5 * np.einsum("ki,ij,kj->k", th.v, M, th.v) + 0.5 * np.einsum(
        "ki,ij,kj->k", th.q, K, th.q
    )
    dq = np.diff(th.q, axis=0)
    vs = th.v[1:] + th.v[:-1]
    work = np.einsum("ki,ki->k", dq, F[1:] + F[:-1]) / 2
    dissipated = dt / 4 * np.einsum("ki,ij,kj->k", vs, C, vs)
    balance = energy[1:] - energy[0] - np.cumsum(work - dissipated)
    assert np.max(np.abs(balance)) / np.max(energy) < 1e-11
    assert np.max(np.cumsum(dissipated)) > 0.1 * np.max(energy)  # the identity is not trivial


def test_newmark_and_exact_agree_on_multi_dof_at_second_order():
    # Both are second order in dt for a smooth force, so their gap must shrink 4x per halving.
    M, C, K = three_dof()
    gaps = []
    for dt in (2e-3, 1e-3, 5e-4):
        t = dt * np.arange(round(1.0 / dt) + 1)
        F = np.column_stack([100 * np.sin(5 * t), 20 * t, 10 * np.cos(40 * t)])
        args = (M, C, K, F, dt, [0.01, 0.0, -0.02], [0.0, 0.5, 0.0])
        gaps.append(rel_err(newmark(*args).q, exact_second_order(*args).q))
    orders = np.log2(np.array(gaps[:-1]) / gaps[1:])
    assert np.all((orders > 1.8) & (orders < 2.2)), orders


def test_second_order_state_space_roots_solve_the_quadratic_eigenproblem():
    M, C, K = three_dof()
    A, Bf = second_order_state_space(M, C, K)
    for s in np.linalg.eigvals(A):
        P = M * s**2 + C * s + K
        sv = np.linalg.svd(P, compute_uv=False)
        assert sv[-1] / sv[0] < 1e-10
    np.testing.assert_allclose(Bf[:3], 0.0, atol=0)
    np.testing.assert_allclose(M @ Bf[3:], np.eye(3), atol=1e-14)


# --- the shared recurrence and input checks -----------------------------------------------------


@pytest.mark.parametrize("nt", [1, 2, 3, 17, 64, 65, 1000])
def test_linear_recurrence_equals_step_by_step_loop(nt):
    rng = np.random.default_rng(nt)
    Phi = rng.standard_normal((5, 5))
    Phi *= 0.99 / np.max(np.abs(np.linalg.eigvals(Phi)))
    G0, G1 = rng.standard_normal((2, 5, 2))
    u = rng.standard_normal((nt, 2))
    x0 = rng.standard_normal(5)
    ref = np.empty((nt, 5))
    ref[0] = x0
    for k in range(nt - 1):
        ref[k + 1] = Phi @ ref[k] + G0 @ u[k] + G1 @ u[k + 1]
    assert rel_err(linear_recurrence(Phi, G0, G1, u, x0), ref) < 1e-12


def test_discretize_foh_splits_the_zoh_integral():
    # G1 (ZOH input matrix) = Gamma0 + Gamma1 of FOH: both integrate e^(A s) B over one step.
    M, C, K = three_dof()
    A, Bf = second_order_state_space(M, C, K)
    Phi_f, G0_f, G1_f = discretize(A, Bf, 1e-2)
    Phi_z, G0_z, G1_z = discretize(A, Bf, 1e-2, hold="zoh")
    np.testing.assert_allclose(Phi_f, Phi_z, rtol=0, atol=1e-15)
    np.testing.assert_allclose(G0_f + G1_f, G0_z, rtol=1e-12, atol=1e-18)
    assert np.all(G1_z == 0)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: newmark(np.eye(2), np.eye(2), np.eye(3), np.zeros((5, 2)), 0.1), "K must"),
        (lambda: newmark(np.eye(2), np.eye(2), np.eye(2), np.zeros((5, 3)), 0.1), "force must"),
        (lambda: newmark(np.eye(2), np.eye(2), np.eye(2), np.zeros((5, 2)), 0.0), "dt must"),
        (lambda: newmark(np.eye(2), np.eye(2), np.eye(2), np.zeros((5, 2)), 0.1, [1.0]), "q0"),
        (lambda: newmark(np.zeros((2, 2)), np.eye(2), np.eye(2), np.zeros((5, 2)), 0.1), "M is"),
        (lambda: newmark_map(np.eye(2), np.eye(2), np.eye(2), 0.1, beta=-1.0), "beta"),
        (lambda: newmark(np.eye(2), np.eye(2), np.eye(2), np.full((5, 2), np.nan), 0.1), "finite"),
        (lambda: second_order_state_space(np.diag([1.0, 0.0]), np.eye(2), np.eye(2)), "M is"),
        (lambda: exact_foh(np.eye(2), np.ones((2, 1)), np.zeros(5), 0.1, hold="cubic"), "hold"),
        (lambda: exact_foh(np.eye(2), np.ones((3, 1)), np.zeros(5), 0.1), "B must"),
        (lambda: exact_foh(np.eye(2), np.ones((2, 2)), np.zeros(5), 0.1), "u must"),
    ],
)
def test_bad_input_raises_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()

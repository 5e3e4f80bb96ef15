"""Fast frequency responses of linear state-space systems x' = A x + B u, y = C x + D u.

One eigendecomposition A = V diag(lambda) V^-1 turns the response at every frequency into a
modal sum, H(j w) = sum_i R_i / (j w - lambda_i) + D with residues R_i = (C V)_i (V^-1 B)_i,
which is one matrix product over all frequencies, outputs and inputs at once (python-control
solves one linear system per frequency in a Python loop).

The modal sum loses about cond(V) * eps of relative accuracy, so when V is ill-conditioned
(a defective or nearly defective A) the response falls back to batched linear solves
(j w I - A) X = B, which are as accurate as the per-frequency solve. Stacks of systems
(A of shape (..., n, n), e.g. one system per design) are handled in one call; the check and the
fallback are per system.

Layout (as python-control's ``FrequencyResponseData.frdata``): H[..., output, input, frequency].
Units: omega in rad/s; H in output units per input unit.
"""

from __future__ import annotations

import sys
import threading

import control as ct
import numpy as np

from ..errors import InputError

__all__ = ["MAX_CONDITION", "METHODS", "frequency_response", "frequency_response_data"]

METHODS = ("auto", "modal", "solve")
# cond(V) above which "auto" uses linear solves: the modal sum then guarantees only about
# MAX_CONDITION * eps ~ 2e-10 relative accuracy.
MAX_CONDITION = 1e6
_SOLVE_CHUNK = 1024  # frequencies per batched solve (bounds memory to chunk * n^2 complex)


def _system_matrices(system) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C, D) as float arrays with consistent (possibly stacked) shapes."""
    if isinstance(system, ct.StateSpace):
        if system.isdtime(strict=True):
            raise InputError("frequency_response handles continuous-time systems only")
        A, B, C, D = system.A, system.B, system.C, system.D
    else:
        try:
            A, B, C, D = system
        except (TypeError, ValueError):
            raise InputError(
                "system must be a control.StateSpace or a tuple (A, B, C, D)"
            ) from None
    A, B, C, D = (np.asarray(X, dtype=float) for X in (A, B, C, D))
    if A.ndim < 2 or A.shape[-1] != A.shape[-2] or A.shape[-1] == 0:
        raise InputError(f"A must be square (..., n, n), got shape {A.shape}")
    n = A.shape[-1]
    if B.ndim < 2 or B.shape[-2] != n:
        raise InputError(f"B must have shape (..., {n}, n_inputs), got {B.shape}")
    if C.ndim < 2 or C.shape[-1] != n:
        raise InputError(f"C must have shape (..., n_outputs, {n}), got {C.shape}")
    if D.ndim < 2 or D.shape[-2:] != (C.shape[-2], B.shape[-1]):
        raise InputError(f"D must have shape (..., {C.shape[-2]}, {B.shape[-1]}), got {D.shape}")
    for name, X in zip("ABCD", (A, B, C, D), strict=True):
        if not np.all(np.isfinite(X)):
            raise InputError(f"{name} contains non-finite entries")
    batch = np.broadcast_shapes(A.shape[:-2], B.shape[:-2], C.shape[:-2], D.shape[:-2])
    return tuple(np.broadcast_to(X, batch + X.shape[-2:]) for X in (A, B, C, D))


def _frequencies(omega) -> np.ndarray:
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if w.ndim != 1 or w.size == 0 or not np.all(np.isfinite(w)):
        raise InputError("omega must be a non-empty 1-D array of finite frequencies [rad/s]")
    return w


def _modal_kernels(lam: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Modal sum of one real system as a real product: (mode order, complex kernels).

    Eigenvalues of a real A are real or conjugate pairs (LAPACK returns each pair as
    consecutive entries with conjugate eigenvectors), so a pair lambda, conj(lambda) with
    residues R = X + j Y, conj(R) contributes R g1 + conj(R) g2, g = 1 / (j w - eigenvalue):

        Re = X Re(g1 + g2) + Y Re(j (g1 - g2)),   Im = X Im(g1 + g2) + Y Im(j (g1 - g2)),

    with g1 + g2 = 2 s / den and j (g1 - g2) = -2 nu / den, s = j w - sigma,
    den = s^2 + nu^2 (lambda = sigma + j nu). A real eigenvalue with real residue X adds X g.
    Returns the eigenvalue indices in the order [upper pair members, real ones] and the
    kernels K (n + 1, nw) complex, rows [g1 + g2 (pairs); j (g1 - g2) (pairs); g (real); 1 (D)],
    so that H = [X_pairs, Y_pairs, X_real, D] @ K.view(float) in interleaved re/im layout.
    """
    upper = np.flatnonzero(lam.imag > 0.0)
    real = np.flatnonzero(lam.imag == 0.0)
    if 2 * upper.size + real.size != lam.size:
        raise np.linalg.LinAlgError("eigenvalues are not in conjugate pairs")
    p = upper.size
    K = np.empty((lam.size + 1, w.size), dtype=complex)
    s = 1j * w - lam.real[upper, None]
    inv = 1.0 / (s * s + lam.imag[upper, None] ** 2)
    np.multiply(2.0 * s, inv, out=K[:p])
    np.multiply(-2.0 * lam.imag[upper, None], inv, out=K[p : 2 * p])
    np.divide(1.0, 1j * w - lam.real[real, None], out=K[2 * p : -1])
    K[-1] = 1.0
    return np.concatenate([upper, real]), K


def _modal(A, B, C, D, w, lam, V, out: np.ndarray) -> None:
    """Modal sum for one system in real arithmetic (half the flops of complex) into out.

    out (ny, nu, nw) complex, C-contiguous. The product writes real and imaginary parts
    interleaved, which is the memory layout of the complex result, so it goes straight into
    ``out`` (the result is large, ny nu nw, and memory passes cost as much as the product);
    D rides along as a constant extra term.
    """
    order, K = _modal_kernels(lam, w)
    ny, nu = C.shape[0], B.shape[1]
    CV = C @ V[:, order]
    W = np.linalg.solve(V, B.astype(complex))[order]
    residues = (CV[:, None, :] * W.T[None, :, :]).reshape(ny * nu, -1)  # (ny nu, modes)
    p = np.count_nonzero(lam.imag > 0.0)
    coefficients = np.hstack(
        [residues[:, :p].real, residues[:, :p].imag, residues[:, p:].real, D.reshape(-1, 1)]
    )
    kernels = K.view(float).reshape(lam.size + 1, 2 * w.size)
    np.matmul(coefficients, kernels, out=out.view(float).reshape(ny * nu, 2 * w.size))


def _solve(A, B, C, D, w, out: np.ndarray) -> None:
    """Batched solves of (j w I - A) X = B for one system into out (ny, nu, nw)."""
    n = A.shape[-1]
    eye = np.eye(n)
    for start in range(0, w.size, _SOLVE_CHUNK):
        s = 1j * w[start : start + _SOLVE_CHUNK, None, None]
        X = np.linalg.solve(s * eye - A, np.broadcast_to(B, (s.shape[0], n, B.shape[1])))
        out[:, :, start : start + s.shape[0]] = np.moveaxis(C @ X + D, 0, -1)


# The memory of the last two fresh results, reused once their caller has let go of them: a
# fresh result of tens of MB is otherwise mapped and page-faulted anew on every call, which
# on a 2-core VM costs several times the arithmetic. Two, because ``H = frequency_response()``
# in a loop still holds the previous result while the next one is computed.
_POOL_SIZE = 2
_POOL_MAX_BYTES = 2**28  # larger results are not kept (256 MiB each)
_RESULT_POOL: list[np.ndarray] = []
_RESULT_POOL_LOCK = threading.Lock()


def _fresh_result(shape: tuple[int, ...]) -> np.ndarray:
    """An uninitialised complex array of ``shape`` that nobody else references."""
    with _RESULT_POOL_LOCK:
        for H in _RESULT_POOL:
            # References: the pool's list, ``H`` and getrefcount's argument. More means that a
            # caller (or a view, which holds its base) still has that result.
            if H.shape == shape and sys.getrefcount(H) <= 3:
                return H
        H = np.empty(shape, dtype=complex)
        if H.nbytes <= _POOL_MAX_BYTES:
            _RESULT_POOL.insert(0, H)
            del _RESULT_POOL[_POOL_SIZE:]
        return H


def frequency_response(
    system,
    omega,
    *,
    method: str = "auto",
    max_condition: float = MAX_CONDITION,
    out: np.ndarray | None = None,
) -> np.ndarray:
    """Complex frequency response H(j omega) of a continuous-time state space.

    system: ``control.StateSpace`` or ``(A, B, C, D)`` with A (..., n, n), B (..., n, nu),
    C (..., ny, n), D (..., ny, nu) (leading axes broadcast: a stack of systems); omega (nw,)
    [rad/s]. method: "modal" (eigendecomposition), "solve" (linear solve per frequency, batched)
    or "auto" (modal unless cond(V) > max_condition for that system).
    out: optional complex array of the result's shape to write into. Without it the result is
    fresh memory, or the memory of one of this function's two previous results that nothing
    references any more (so a loop that replaces its result pays the page faults only once).
    Returns H (..., ny, nu, nw) (``out`` when given); entries at a frequency equal to a pole are
    not finite.
    """
    if method not in METHODS:
        raise InputError(f"method must be one of {METHODS}, got {method!r}")
    if not max_condition >= 1.0:
        raise InputError(f"max_condition must be >= 1, got {max_condition}")
    A, B, C, D = _system_matrices(system)
    w = _frequencies(omega)
    batch = A.shape[:-2]
    shape = batch + (C.shape[-2], B.shape[-1], w.size)
    if out is None:
        H = _fresh_result(shape)
    elif out.shape != shape or out.dtype != complex or not out.flags.c_contiguous:
        raise InputError(f"out must be a C-contiguous complex array of shape {shape}")
    else:
        H = out
    use_solve = np.full(batch, method == "solve")
    if method != "solve":
        lam, V = np.linalg.eig(A)  # batched over the stack
        if method == "auto":
            use_solve = ~(np.linalg.cond(V) <= max_condition)  # also catches cond = nan/inf
    with np.errstate(divide="ignore", invalid="ignore"):  # w exactly at a pole -> inf
        for idx in np.ndindex(batch):  # a single empty index for an unstacked system
            system_idx = (A[idx], B[idx], C[idx], D[idx], w)
            if use_solve[idx]:
                _solve(*system_idx, out=H[idx])
            else:
                _modal(*system_idx, lam[idx], V[idx], out=H[idx])
    return H


def frequency_response_data(sys: ct.StateSpace, omega, **kwargs) -> ct.FrequencyResponseData:
    """:func:`frequency_response` wrapped as a named ``control.FrequencyResponseData``."""
    if not isinstance(sys, ct.StateSpace):
        raise InputError("frequency_response_data needs a control.StateSpace (for the names)")
    w = _frequencies(omega)
    return ct.FrequencyResponseData(
        frequency_response(sys, w, **kwargs),
        w,
        inputs=sys.input_labels,
        outputs=sys.output_labels,
        name=sys.name,
    )

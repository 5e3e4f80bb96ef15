"""Undamped natural modes (paper Eqs. 23-28) and their classification.

(K - Omega^2 M) phi = 0 with Phi^T M Phi = I and Phi^T K Phi = Lambda^2. Symmetry is judged
against the vehicle's left-right mirror (a unit at (x, y) maps to the identical unit at
(x, -y)); the dominant motion from each mode's kinetic-energy distribution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import IllConditionedError
from ..model import VehicleModel
from ..vehicle import Vehicle

# A mode is (anti)symmetric when its mirror image equals (minus) itself to this tolerance,
# relative to the mode's mass-normalised size.
_SYMMETRY_TOL = 1e-6
# Body heave and pitch both above this share of the body's modal kinetic energy: "heave-pitch".
_COUPLED_SHARE = 0.1
# An axle takes part in an unsprung mode when it holds at least this share of its energy.
_AXLE_SHARE = 0.1

MODES_RTOL = 1e-6
"""Largest accepted error bound of each omega^2, relative to omega^2 (so about half of it in
omega), and largest accepted deviation of Phi^T M Phi from I (see :func:`eigen_error_bounds`)."""


@dataclass(frozen=True)
class Modes:
    """Natural modes of a vehicle, ascending in frequency.

    Attributes
    ----------
    omega : numpy.ndarray, shape (3+N,)
        Undamped natural angular frequencies [rad/s], ascending.
    shapes : numpy.ndarray, shape (3+N, 3+N)
        Mode shapes Phi as columns, mass-normalised [m, rad per sqrt(kg)].
    symmetry : tuple of str
        Per mode: "S" (left-right symmetric), "AS" (antisymmetric) or "none".
    motion : tuple of str
        Per mode: what moves ("body roll", "unsprung front, heave", ...).
    """

    omega: np.ndarray
    shapes: np.ndarray
    symmetry: tuple[str, ...]
    motion: tuple[str, ...]

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.omega / (2 * np.pi)


def mirror_permutation(vehicle: Vehicle) -> np.ndarray | None:
    """Unit index of each unit's mirror image (x, -y) with identical parameters, or None."""
    units = vehicle.units
    perm = []
    for u in units:
        match = [
            j
            for j, v in enumerate(units)
            if np.isclose(v.x, u.x)
            and np.isclose(v.y, -u.y)
            and all(
                np.isclose(getattr(v, k), getattr(u, k))
                for k in (
                    "spring_stiffness",
                    "harvester_damping",
                    "unsprung_mass",
                    "tire_stiffness",
                    "tire_damping",
                )
            )
        ]
        if not match:
            return None
        perm.append(match[0])
    return np.array(perm)


def mirror_operator(vehicle: Vehicle) -> np.ndarray | None:
    """Matrix S with q_mirror = S q (roll flips sign, units swap sides), or None."""
    perm = mirror_permutation(vehicle)
    if perm is None:
        return None
    n = vehicle.n_units
    S = np.zeros((3 + n, 3 + n))
    S[0, 0], S[1, 1], S[2, 2] = 1.0, -1.0, 1.0
    for i, j in enumerate(perm):
        S[3 + j, 3 + i] = 1.0
    return S


def _symmetry(phi: np.ndarray, S: np.ndarray | None) -> str:
    if S is None:
        return "none"
    scale = np.linalg.norm(phi)
    if np.linalg.norm(S @ phi - phi) <= _SYMMETRY_TOL * scale:
        return "S"
    if np.linalg.norm(S @ phi + phi) <= _SYMMETRY_TOL * scale:
        return "AS"
    return "none"


def _motion(phi: np.ndarray, model: VehicleModel) -> str:
    """Dominant motion: body heave/roll/pitch or front/rear unsprung masses in heave/roll."""
    energy = np.diag(model.matrices.M) * phi**2  # modal kinetic energy distribution
    units = model.vehicle.units
    if energy[:3].sum() >= energy[3:].sum():
        body = energy[:3] / energy[:3].sum()
        if body[1] >= 0.5:
            return "body roll"
        # Heave and pitch couple when the axles are not symmetric about the mass centre; name
        # the end of the body that moves most.
        moving = units[int(np.argmax(np.abs(model.body_point_matrix @ phi)))]
        end = "front" if moving.x > 0 else "rear"
        kind = (
            "heave-pitch"
            if min(body[0], body[2]) >= _COUPLED_SHARE
            else ("heave" if body[0] > body[2] else "pitch")
        )
        return f"body {kind}, {end}"
    # Unsprung-dominated: the axles (groups of equal x) holding a share of the energy.
    xs = np.array([u.x for u in units])
    ys = np.array([u.y for u in units])
    axles = sorted(set(np.round(xs, 6)), reverse=True)  # front to rear
    on = [np.isclose(xs, a) for a in axles]
    share = np.array([energy[3:][m].sum() for m in on]) / energy[3:].sum()
    involved = [k for k in range(len(axles)) if share[k] >= _AXLE_SHARE]
    z = phi[3:]
    kinds = {_axle_kind(z[on[k]]) for k in involved}
    kind = kinds.pop() if len(kinds) == 1 else "mixed"
    if len(involved) == 1:
        return f"unsprung {_axle_name(involved[0], len(axles))}, {kind}"
    # Several axles (e.g. a tandem): their relative phase, from each axle's heave or roll
    # coordinate (sum of z, or of z signed by the side).
    side = np.where(ys >= 0.0, 1.0, -1.0) if kind == "roll" else np.ones(len(units))
    coordinate = [float(np.sum((z * side)[on[k]])) for k in involved]
    phase = "in phase" if all(c * coordinate[0] > 0 for c in coordinate) else "out of phase"
    names = "+".join(str(k + 1) for k in involved) if len(axles) > 2 else "front+rear"
    return f"unsprung axles {names}, {kind}, {phase}"


def _axle_kind(z: np.ndarray) -> str:
    """'heave' when the axle's unsprung masses move together, else 'roll'."""
    return "heave" if np.all(z * z[np.argmax(np.abs(z))] >= -1e-12 * np.abs(z).max()) else "roll"


def _axle_name(k: int, n_axles: int) -> str:
    """Axle k (0-based from the front): "front"/"rear" on two axles, else "axle <k + 1>" (the
    numbering of sweep files)."""
    if n_axles == 2:
        return ("front", "rear")[k]
    return f"axle {k + 1}"


@dataclass(frozen=True)
class EigenSolution:
    """(K - omega^2 M) phi = 0 for a stack of designs, with each eigenvalue's error bound.

    omega2 (n, d) ascending [s^-2]; shapes (n, d, d) mass-normalised columns or None; bound
    (n, d) upper bound of |omega^2 error| / omega^2 (inf where the arithmetic certifies
    nothing)."""

    omega2: np.ndarray
    shapes: np.ndarray | None
    bound: np.ndarray

    @property
    def failed(self) -> np.ndarray:
        """(n,) designs whose modes fail the self-check (``MODES_RTOL``, positive omega^2)."""
        return ~(np.all(self.bound <= MODES_RTOL, axis=1) & np.all(self.omega2 > 0.0, axis=1))


def undamped_eigen(M: np.ndarray, K: np.ndarray, *, with_shapes: bool = True) -> EigenSolution:
    """Natural modes of stacked (n, d, d) mass and stiffness matrices, self-checked.

    Solved on the diagonally scaled pencil D K D / s, D M D (D = diag(M)^-1/2, s the largest
    entry of D K D), so that SI magnitudes (kg against kg m^2, N/m) do not matter, in standard
    form A = L^-1 (D K D / s) L^-T with L the Cholesky factor of D M D. The bound of each
    eigenvalue is the certified one for a symmetric matrix, ||A y - lambda y|| (y of unit
    norm), plus the rounding of that residual itself, d eps (|A| |y| + |lambda| |y|): it grows
    with the spread of the problem's scales (a tire 10^9 times stiffer than usual: ~1e-5).
    Designs whose matrices overflow, or whose mass matrix is not positive definite, get an
    infinite bound. ``with_shapes=False`` skips the back-transformation of the shapes (sweeps
    need the frequencies only; ``shapes`` is then None).
    """
    M, K = np.asarray(M, dtype=float), np.asarray(K, dtype=float)
    dim = M.shape[1]
    eye = np.broadcast_to(np.eye(dim), M.shape)
    with np.errstate(all="ignore"):
        d = 1.0 / np.sqrt(np.diagonal(M, axis1=1, axis2=2))
        M_s = M * d[:, :, None] * d[:, None, :]
        K_s = K * d[:, :, None] * d[:, None, :]
        s = np.abs(K_s).max(axis=(1, 2))
        K_s = K_s / s[:, None, None]
        usable = (
            np.all(np.isfinite(d), axis=1)
            & np.isfinite(s)
            & (s > 0.0)
            & np.all(np.isfinite(M_s) & np.isfinite(K_s), axis=(1, 2))
        )
        # Unusable designs are replaced by the identity to keep the stacked LAPACK calls going.
        M_s = np.where(usable[:, None, None], M_s, eye)
        try:
            L = np.linalg.cholesky(M_s)
        except np.linalg.LinAlgError:  # some mass matrix is not positive definite: find which
            usable &= np.linalg.eigvalsh(M_s)[:, 0] > 0.0
            M_s = np.where(usable[:, None, None], M_s, eye)
            L = np.linalg.cholesky(M_s)
        K_s = np.where(usable[:, None, None], K_s, eye)
        X = np.linalg.solve(L, K_s)  # L^-1 K_s
        A = np.linalg.solve(L, np.swapaxes(X, 1, 2))  # L^-1 K_s L^-T (K_s symmetric)
        A = 0.5 * (A + np.swapaxes(A, 1, 2))
        lam, y = np.linalg.eigh(A)
        residual = A @ y - y * lam[:, None, :]
        noise = (dim * np.finfo(float).eps) * (
            np.abs(A) @ np.abs(y) + np.abs(y) * np.abs(lam)[:, None, :]
        )
        bound = (np.linalg.norm(residual, axis=1) + np.linalg.norm(noise, axis=1)) / np.abs(lam)
        omega2 = lam * s[:, None]
        shapes = None
        if with_shapes:
            shapes = d[:, :, None] * np.linalg.solve(np.swapaxes(L, 1, 2), y)  # D L^-T y
    ok = usable[:, None] & np.isfinite(bound) & np.isfinite(omega2)
    if shapes is not None:
        ok &= np.all(np.isfinite(shapes), axis=1)
    return EigenSolution(omega2, shapes, np.where(ok, bound, np.inf))


def natural_modes(model: VehicleModel) -> Modes:
    """Natural modes: solve (K - omega^2 M) phi = 0 of the undamped vehicle.

    Shapes are mass-normalised and sign-fixed for readability; each mode is labelled with its
    symmetry and motion.

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.

    Returns
    -------
    Modes
        ``omega`` [rad/s] ascending, ``frequencies_hz`` [Hz], ``shapes``, ``symmetry``,
        ``motion``.

    Raises
    ------
    IllConditionedError
        The eigen-residual exceeds its tolerance (``MODES_RTOL``).

    Examples
    --------
    >>> import regen_suspension as rs
    >>> rs.natural_modes(rs.VehicleModel(rs.paper_vehicle())).frequencies_hz.round(2)[:3]
    array([1.33, 1.34, 1.57])
    """
    m = model.matrices
    solution = undamped_eigen(m.M[None], m.K[None])
    eigvals, shapes, bounds = solution.omega2[0], solution.shapes[0], solution.bound[0]
    name = model.vehicle.name
    if np.any(eigvals <= 0) and np.all(np.isfinite(bounds)):
        raise IllConditionedError(
            f"natural modes of {name!r}: the stiffness matrix is not positive definite in "
            "floating point: the vehicle is unsupported, or its stiffnesses differ too much in "
            "scale to be resolved"
        )
    if solution.failed[0]:
        worst = int(np.argmax(bounds))
        raise IllConditionedError(
            f"natural modes of {name!r} are ill-conditioned: the eigen-residual bounds the "
            f"error of omega^2 of mode {worst + 1} only to {bounds[worst]:.2g} (relative; "
            f"tolerance {MODES_RTOL:g}); the masses and stiffnesses differ too much in scale "
            "for double precision"
        )
    # Make the largest component of each shape positive so output is deterministic.
    signs = np.sign(shapes[np.argmax(np.abs(shapes), axis=0), np.arange(shapes.shape[1])])
    shapes = shapes * signs
    S = mirror_operator(model.vehicle)
    symmetry = tuple(_symmetry(shapes[:, i], S) for i in range(shapes.shape[1]))
    motion = tuple(_motion(shapes[:, i], model) for i in range(shapes.shape[1]))
    return Modes(np.sqrt(eigvals), shapes, symmetry, motion)

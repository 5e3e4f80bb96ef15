"""Undamped natural modes (paper Eqs. 23-28) and their classification.

(K - Omega^2 M) phi = 0 with Phi^T M Phi = I and Phi^T K Phi = Lambda^2. Symmetry is judged
against the vehicle's left-right mirror (a unit at (x, y) maps to the identical unit at
(x, -y)); the dominant motion from each mode's kinetic-energy distribution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .errors import IllConditionedError
from .model import VehicleModel
from .vehicle import Vehicle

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
    """omega (rad/s, ascending), shapes Phi (columns, mass-normalised), labels per mode."""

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


def eigen_error_bounds(K: np.ndarray, M: np.ndarray, omega2: np.ndarray, shapes: np.ndarray):
    """Upper bound of |omega_i^2 - (nearest exact eigenvalue)| / omega_i^2 for each mode.

    For a symmetric-definite pencil, some exact eigenvalue lies within
    ||r||_{M^-1} / ||phi||_M of omega^2, r = K phi - omega^2 M phi. The residual computed in
    floating point is itself uncertain by about n eps (|K| |phi| + omega^2 |M| |phi|), so that
    is added: the bound is what the arithmetic can certify, and it grows with the spread of
    the problem's scales (e.g. a tire 10^9 times stiffer than usual: ~1e-5). Non-finite
    bounds (overflow) come back as inf.
    """
    n = K.shape[0]
    with np.errstate(all="ignore"):
        residual = K @ shapes - (M @ shapes) * omega2
        noise = (
            n
            * np.finfo(float).eps
            * (np.abs(K) @ np.abs(shapes) + (np.abs(M) @ np.abs(shapes)) * np.abs(omega2))
        )
        try:
            L = np.linalg.cholesky(M)
        except np.linalg.LinAlgError:
            return np.full(n, np.inf)
        size = np.linalg.norm(L.T @ shapes, axis=0)  # ||phi||_M
        bound = (
            np.linalg.norm(scipy.linalg.solve_triangular(L, residual, lower=True), axis=0)
            + np.linalg.norm(scipy.linalg.solve_triangular(L, noise, lower=True), axis=0)
        ) / (size * np.abs(omega2))
    return np.where(np.isfinite(bound), bound, np.inf)


def _scaled_pencil(model: VehicleModel) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(K_s, M_s, d, s): K_s = D K D / s, M_s = D M D with D = diag(d), d = diag(M)^-1/2 and s
    the largest |entry| of D K D. The same eigenvectors up to D and eigenvalues up to s, but
    unit mass diagonal and unit stiffness scale: SI magnitudes (kg against kg m^2, N/m) no
    longer matter to the eigensolver or to the residual check."""
    m = model.matrices
    with np.errstate(all="ignore"):
        d = 1.0 / np.sqrt(np.diag(m.M))
        M_s = m.M * d[:, None] * d[None, :]
        K_s = m.K * d[:, None] * d[None, :]
        s = float(np.abs(K_s).max())
        K_s = K_s / s
    if not (np.all(np.isfinite(d)) and np.isfinite(s) and s > 0.0):
        raise IllConditionedError(
            f"natural modes of {model.vehicle.name!r}: the mass and stiffness matrices do not "
            "fit in double precision (their scaled entries overflow or vanish)"
        )
    if not (np.all(np.isfinite(K_s)) and np.all(np.isfinite(M_s))):
        raise IllConditionedError(
            f"natural modes of {model.vehicle.name!r}: the scaled mass and stiffness matrices "
            "overflow in double precision"
        )
    return K_s, M_s, d, s


def natural_modes(model: VehicleModel) -> Modes:
    """Solve (K - Omega^2 M) phi = 0; shapes are mass-normalised, sign-fixed for readability.

    Solved on the diagonally scaled pencil (:func:`_scaled_pencil`). Self-check: every
    eigenvalue's error bound (:func:`eigen_error_bounds`, on the scaled pencil) and the mass
    normalisation within ``MODES_RTOL``, else
    :class:`~regen_suspension.errors.IllConditionedError`.
    """
    name = model.vehicle.name
    K_s, M_s, d, scale = _scaled_pencil(model)
    try:
        lam, y = scipy.linalg.eigh(K_s, M_s)
    except (np.linalg.LinAlgError, ValueError) as err:  # M not definite in floating point
        raise IllConditionedError(
            f"natural modes of {name!r}: the eigensolver failed ({err}); the mass matrix is not "
            "positive definite in double precision"
        ) from None
    if np.any(lam <= 0):
        raise IllConditionedError(
            f"natural modes of {name!r}: the stiffness matrix is not positive definite in "
            "floating point: the vehicle is unsupported, or its stiffnesses differ too much in "
            "scale to be resolved"
        )
    bounds = eigen_error_bounds(K_s, M_s, lam, y)
    normalisation = float(np.abs(y.T @ M_s @ y - np.eye(len(lam))).max())
    worst = int(np.argmax(bounds))
    if bounds[worst] > MODES_RTOL or not normalisation <= MODES_RTOL:
        raise IllConditionedError(
            f"natural modes of {name!r} are ill-conditioned: the eigen-residual bounds the "
            f"error of omega^2 of mode {worst + 1} only to {bounds[worst]:.2g} (relative; "
            f"tolerance {MODES_RTOL:g}), mass normalisation off by {normalisation:.2g}; the "
            "masses and stiffnesses differ too much in scale for double precision"
        )
    with np.errstate(all="ignore"):
        eigvals, shapes = lam * scale, y * d[:, None]
    if not (np.all(np.isfinite(eigvals)) and np.all(np.isfinite(shapes)) and np.all(eigvals > 0)):
        raise IllConditionedError(
            f"natural modes of {name!r}: the frequencies or shapes overflow in double precision"
        )
    # Make the largest component of each shape positive so output is deterministic.
    signs = np.sign(shapes[np.argmax(np.abs(shapes), axis=0), np.arange(shapes.shape[1])])
    shapes = shapes * signs
    S = mirror_operator(model.vehicle)
    symmetry = tuple(_symmetry(shapes[:, i], S) for i in range(shapes.shape[1]))
    motion = tuple(_motion(shapes[:, i], model) for i in range(shapes.shape[1]))
    return Modes(np.sqrt(eigvals), shapes, symmetry, motion)

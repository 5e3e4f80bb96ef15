"""Undamped natural modes (paper Eqs. 23-28) and their classification.

(K - Omega^2 M) phi = 0 with Phi^T M Phi = I and Phi^T K Phi = Lambda^2. Symmetry is judged
against the vehicle's left-right mirror (a unit at (x, y) maps to the identical unit at
(x, -y)); the dominant motion from each mode's kinetic-energy distribution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .errors import InputError
from .model import VehicleModel
from .vehicle import Vehicle

# A mode is (anti)symmetric when its mirror image equals (minus) itself to this tolerance,
# relative to the mode's mass-normalised size.
_SYMMETRY_TOL = 1e-6
# Body heave and pitch both above this share of the body's modal kinetic energy: "heave-pitch".
_COUPLED_SHARE = 0.1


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
    # Unsprung-dominated: the axle (group of equal x) holding most of the energy.
    xs = np.array([u.x for u in units])
    axles = sorted(set(np.round(xs, 6)), reverse=True)
    share = [energy[3:][np.isclose(xs, a)].sum() for a in axles]
    axle = axles[int(np.argmax(share))]
    on_axle = np.isclose(xs, axle)
    names = {0: "front", len(axles) - 1: "rear"}
    where = names.get(axles.index(axle), f"axle {axles.index(axle) + 1}")
    z = phi[3:][on_axle]
    kind = "heave" if np.all(z * z[np.argmax(np.abs(z))] >= -1e-12 * np.abs(z).max()) else "roll"
    return f"unsprung {where}, {kind}"


def natural_modes(model: VehicleModel) -> Modes:
    """Solve (K - Omega^2 M) phi = 0; shapes are mass-normalised, sign-fixed for readability."""
    m = model.matrices
    eigvals, shapes = scipy.linalg.eigh(m.K, m.M)
    if np.any(eigvals <= 0):
        raise InputError("stiffness matrix is not positive definite: the vehicle is unsupported")
    # Make the largest component of each shape positive so output is deterministic.
    signs = np.sign(shapes[np.argmax(np.abs(shapes), axis=0), np.arange(shapes.shape[1])])
    shapes = shapes * signs
    S = mirror_operator(model.vehicle)
    symmetry = tuple(_symmetry(shapes[:, i], S) for i in range(shapes.shape[1]))
    motion = tuple(_motion(shapes[:, i], model) for i in range(shapes.shape[1]))
    return Modes(np.sqrt(eigvals), shapes, symmetry, motion)

"""Static equilibrium under gravity: deflections, spring compressions and tire loads.

The weight enters the derivation (``derivation.equations.DerivedModel.gravity_force``): with
coordinates measured from the unloaded state (springs and tires at free length, road at 0),
the equilibrium solves K q_static = gravity_force, K being the same stiffness matrix as the
linear model's. For N > 3 units the vehicle is statically indeterminate, so the tire loads
follow from the stiffnesses (and anti-roll bars), not from lever arms alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import InputError
from ..model import VehicleModel

# Solve residual |K q - f| / (|K| |q| + |f|) beyond which the equilibrium is not trusted.
STATIC_RESIDUAL_TOL = 1e-10


class ImpossibleStaticState(InputError):
    """A vehicle that cannot stand: a tire or spring would be in tension at rest."""


@dataclass(frozen=True)
class StaticState:
    """Equilibrium of a vehicle at rest on an even road.

    Attributes
    ----------
    q : numpy.ndarray, shape (3+N,)
        Displacements from the unloaded state [m, rad], in the generated DOF order.
    tire_load : numpy.ndarray, shape (N,)
        Tire loads [N] (positive: the road pushes up).
    spring_compression : numpy.ndarray, shape (N,)
        Compression of each suspension at the wheel [m] (strut spring compression / motion
        ratio).
    gravity : float
        Gravitational acceleration g [m/s^2].
    residual : float
        Relative solve residual [1].
    """

    q: np.ndarray
    tire_load: np.ndarray
    spring_compression: np.ndarray
    gravity: float
    residual: float

    @cached_property
    def total_load(self) -> float:
        return float(self.tire_load.sum())


def static_state(model: VehicleModel) -> StaticState:
    """The static equilibrium of ``model`` under its gravity ``model.gravity`` (cached).

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.

    Returns
    -------
    StaticState
        Displacements, tire loads [N] and spring compressions [m] at rest on an even road.

    Raises
    ------
    ImpossibleStaticState
        The vehicle cannot stand (a tire would have to pull); an ``InputError``.
    """
    # One equilibrium per model: random-road metrics and every run ask for it.
    return model.kept("static state", lambda: _solve_static(model))


def _solve_static(model: VehicleModel) -> StaticState:
    out = model.function("static_load")(p=model.p)
    K = np.asarray(out["K"].full())
    f = np.asarray(out["gravity_force"].full()).ravel()
    q = np.linalg.solve(K, f)
    scale = np.linalg.norm(K, np.inf) * np.linalg.norm(q, np.inf) + np.linalg.norm(f, np.inf)
    residual = float(np.linalg.norm(K @ q - f, np.inf) / scale) if scale else 0.0
    if not residual <= STATIC_RESIDUAL_TOL:
        raise InputError(
            f"{model.vehicle.source}: the static equilibrium is ill-conditioned (solve residual "
            f"{residual:.2g} > {STATIC_RESIDUAL_TOL:g}); check the stiffnesses"
        )
    k = np.array([u.tire_stiffness for u in model.vehicle.units])
    z = q[3:]
    tire_load = -k * z  # k (h - z) with h = 0
    compression = -(model.deflection_matrix @ q)
    return StaticState(q, tire_load, compression, model.gravity, residual)


def check_static(model: VehicleModel, state: StaticState) -> None:
    """Refuse a vehicle whose static state is impossible (naming the file and the units)."""
    problems = []
    units = model.vehicle.units
    for i, u in enumerate(units):
        label = f'unit {i + 1} ("{u.name}")'
        if state.tire_load[i] <= 0.0:
            problems.append(
                f"{label}: tire load at rest {state.tire_load[i]:.4g} N: the tire would pull on "
                "the road (the mass centre is outside the support of the tires)"
            )
        if state.spring_compression[i] <= 0.0:
            problems.append(
                f"{label}: suspension compression at rest {state.spring_compression[i]:.4g} m: "
                "the spring would be in tension (the mass centre is outside the support)"
            )
    if problems:
        lines = "".join(f"\n  - {p}" for p in problems)
        raise ImpossibleStaticState(
            f"{model.vehicle.source}: the vehicle cannot stand at rest under g = "
            f"{state.gravity:g} m/s^2:{lines}"
        )


def checked_static_state(model: VehicleModel) -> StaticState:
    """:func:`static_state`, refusing an impossible one (:class:`ImpossibleStaticState`)."""
    state = static_state(model)
    check_static(model, state)
    return state

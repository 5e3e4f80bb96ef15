"""Runtime model: a vehicle's numbers fed through the generated CasADi functions.

No SymPy work happens here. The generated module of a topology (number of units) is taken from
the package (``regen_suspension.generated``) or, for topologies the package does not ship, from
the user cache that ``regen-suspension derive`` writes to (``$REGEN_SUSPENSION_CACHE``, default
``~/.cache/regen-suspension/generated``).
"""

from __future__ import annotations

import importlib
import importlib.util
import os
from dataclasses import dataclass
from functools import cache, cached_property
from pathlib import Path
from types import ModuleType

import casadi as ca
import numpy as np

from .derivation.provenance import inputs_hash
from .errors import InputError
from .vehicle import Vehicle

CACHE_ENV = "REGEN_SUSPENSION_CACHE"


class TopologyNotGenerated(InputError, LookupError):
    """No (current) generated module exists for a vehicle's number of units."""


def cache_dir() -> Path:
    """Folder for generated topologies the package does not ship."""
    env = os.environ.get(CACHE_ENV)
    return Path(env) if env else Path.home() / ".cache" / "regen-suspension" / "generated"


@cache
def load_topology(n: int) -> ModuleType:
    """The generated module for ``n`` units; raises :class:`TopologyNotGenerated` with the fix."""
    name = f"vehicle_n{n}"
    try:
        module = importlib.import_module(f"regen_suspension.generated.{name}")
    except ModuleNotFoundError:
        path = cache_dir() / f"{name}.py"
        if not path.exists():
            raise TopologyNotGenerated(
                f"no generated model for {n} suspension units; generate it with "
                f"`regen-suspension derive --vehicle FILE` (writes to {cache_dir()})"
            ) from None
        spec = importlib.util.spec_from_file_location(f"regen_suspension_cache.{name}", path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    if module.INPUTS_HASH != inputs_hash(n):
        raise TopologyNotGenerated(
            f"generated model {module.__file__} is stale (made by another version of the "
            f"derivation); regenerate it with `regen-suspension derive --vehicle FILE`"
        )
    return module


@cache
def generated_function(n: int, name: str) -> ca.Function:
    """The CasADi function ``name`` (matrices, state_space, dynamics, energy, ...) for n units."""
    return getattr(load_topology(n), name)()


def parameter_vector(vehicle: Vehicle) -> np.ndarray:
    """p = [M, J_X, J_Y, then per unit x, y, K, C, m, k, c] in SI units (generated ordering)."""
    b = vehicle.body
    rows = [[b.mass, b.roll_inertia, b.pitch_inertia]]
    for u in vehicle.units:
        rows.append(
            [
                u.x,
                u.y,
                u.spring_stiffness,
                u.harvester_damping,
                u.unsprung_mass,
                u.tire_stiffness,
                u.tire_damping,
            ]
        )
    return np.concatenate([np.asarray(r, dtype=float) for r in rows])


def circuit_vector(vehicle: Vehicle) -> np.ndarray:
    """e = [B l, r, R, L] per unit for the RL-circuit model; every unit needs an inductance."""
    missing = [
        i + 1
        for i, u in enumerate(vehicle.units)
        if u.harvester is None or u.harvester.inductance is None
    ]
    if missing:
        raise InputError(
            f"the RL-circuit model needs an electrical harvester with an inductance on every "
            f"unit; units {missing} have none"
        )
    h = [u.harvester for u in vehicle.units]
    return np.array(
        [[x.flux_length, x.coil_resistance, x.load_resistance, x.inductance] for x in h]
    ).ravel()


def _dense(value: ca.DM) -> np.ndarray:
    return np.asarray(ca.DM(value).full(), dtype=float)


@dataclass(frozen=True)
class Matrices:
    """M q'' + C q' + K q = K_road h + C_road h' (SI units; q = [z, theta_X, theta_Y, z_l])."""

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    K_road: np.ndarray
    C_road: np.ndarray


class VehicleModel:
    """Numeric model of one vehicle. Matrices and state space come from generated code."""

    def __init__(self, vehicle: Vehicle) -> None:
        self.vehicle = vehicle
        self.n_units = vehicle.n_units
        self._module = load_topology(self.n_units)
        self.dofs: tuple[str, ...] = tuple(self._module.DOFS)
        self.n_dofs = len(self.dofs)
        self.p = parameter_vector(vehicle)

    def function(self, name: str) -> ca.Function:
        return generated_function(self.n_units, name)

    @cached_property
    def matrices(self) -> Matrices:
        out = self.function("matrices")(p=self.p)
        return Matrices(**{k: _dense(out[k]) for k in ("M", "C", "K", "K_road", "C_road")})

    @cached_property
    def state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) of x' = A x + B u, x = [q; q'], u = [h; h'] (damper model)."""
        out = self.function("state_space")(p=self.p)
        return _dense(out["A"]), _dense(out["B"])

    @property
    def has_circuit(self) -> bool:
        """True when every unit's harvester has an inductance (RL-circuit model applies)."""
        return all(u.harvester is not None and u.harvester.inductance for u in self.vehicle.units)

    @cached_property
    def circuit_parameters(self) -> tuple[np.ndarray, np.ndarray]:
        """(p, e) for the circuit functions: mechanical damping C_l is zero, the coil acts."""
        e = circuit_vector(self.vehicle)
        p = self.p.copy()
        p[3 + 3 :: 7] = 0.0
        return p, e

    @cached_property
    def circuit_state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) of x_e' = A x_e + B u, x_e = [q; q'; I] (RL-circuit model)."""
        p, e = self.circuit_parameters
        out = self.function("circuit_state_space")(p=p, e=e)
        return _dense(out["A"]), _dense(out["B"])

    @cached_property
    def load_share(self) -> np.ndarray:
        """Per-unit R/(R + r): share of harvester dissipation collected in the load."""
        return np.array([u.load_share for u in self.vehicle.units])

    @cached_property
    def body_point_matrix(self) -> np.ndarray:
        """N x (3+N) map q -> Z, body point above each unit: Z_l = z + y_l theta_X - x_l theta_Y."""
        T = np.zeros((self.n_units, self.n_dofs))
        for i, u in enumerate(self.vehicle.units):
            T[i, :3] = (1.0, u.y, -u.x)
        return T

    @cached_property
    def deflection_matrix(self) -> np.ndarray:
        """N x (3+N) map q -> Z_l - z_l (suspension deflection, extension positive)."""
        return self.body_point_matrix - np.hstack(
            [np.zeros((self.n_units, 3)), np.eye(self.n_units)]
        )

    def evaluate(self, name: str, **inputs: np.ndarray) -> dict[str, np.ndarray]:
        """Generated function ``name`` over nt samples at once (CasADi ``map``).

        Each input is either (nt, k) rows, one per sample, or a constant (k,) vector shared by
        all samples (e.g. ``p``). Returns (nt,) for scalar outputs and (nt, k) otherwise.
        """
        nt = next(v.shape[0] for v in inputs.values() if np.ndim(v) == 2)
        f = self.function(name).map(nt)
        out = f(**{k: (v.T if np.ndim(v) == 2 else v) for k, v in inputs.items()})
        result = {}
        for key in f.name_out():
            value = _dense(out[key]).T
            result[key] = value[:, 0] if value.shape[1] == 1 else value
        return result

    def energy(self, x: np.ndarray, h: np.ndarray, h_dot: np.ndarray) -> dict[str, np.ndarray]:
        """Energy terms of the damper model along a trajectory.

        x (nt, 2(3+N)), h and h_dot (nt, N). Returns arrays of shape (nt,) for energies (J) and
        (nt, N) for per-unit powers (W): kinetic, potential_paper, potential_physical,
        input_power_paper, tire_dissipation_paper, road_power_physical, tire_loss_physical,
        harvester_dissipation, harvested_power, coil_loss (see ``DerivedModel.energy``).
        """
        x, h, h_dot = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (x, h, h_dot))
        return self.evaluate("energy", x=x, h=h, h_dot=h_dot, p=self.p, load_share=self.load_share)

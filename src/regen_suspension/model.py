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
from .vehicle import Unit, Vehicle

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


STANDARD_GRAVITY = 9.81  # m/s^2, the default g of the static state and the nonlinear model


class ParameterLayout:
    """Positions in the parameter vectors p and e, read from a generated module by name.

    The generated module is the one source of the layout (``PARAMETERS``,
    ``CIRCUIT_PARAMETERS``, ``BAR_PAIRS``); nothing else may assume an order.
    """

    def __init__(self, module: ModuleType) -> None:
        self.n_units: int = module.N_UNITS
        self.names: tuple[str, ...] = tuple(module.PARAMETERS)
        self.circuit_names: tuple[str, ...] = tuple(module.CIRCUIT_PARAMETERS)
        self.unit_bases: tuple[str, ...] = tuple(module.UNIT_PARAMETERS)
        self.circuit_bases: tuple[str, ...] = tuple(module.CIRCUIT_UNIT_PARAMETERS)
        self.bar_pairs: tuple[tuple[int, int], ...] = tuple(module.BAR_PAIRS)
        self._index = {name: i for i, name in enumerate(self.names)}
        self._circuit_index = {name: i for i, name in enumerate(self.circuit_names)}

    def column(self, base: str, unit: int | None = None) -> int:
        """Position of parameter ``base`` in p (of 0-based ``unit`` for per-unit ones)."""
        return self._index[base if unit is None else f"{base}_{unit + 1}"]

    def unit_columns(self, base: str) -> np.ndarray:
        """Positions of the per-unit parameter ``base`` in p, units 1..N."""
        return np.array([self.column(base, i) for i in range(self.n_units)])

    def circuit_columns(self, base: str) -> np.ndarray:
        """Positions of the per-unit circuit parameter ``base`` in e, units 1..N."""
        return np.array([self._circuit_index[f"{base}_{i + 1}"] for i in range(self.n_units)])

    def bar_column(self, i: int, j: int) -> int:
        """Position in p of the anti-roll bar between 1-based units i and j."""
        a, b = sorted((i, j))
        return self._index[f"k_bar_{a}_{b}"]


@cache
def parameter_layout(n: int) -> ParameterLayout:
    """The parameter layout of the generated model for ``n`` units."""
    return ParameterLayout(load_topology(n))


# Vehicle-file key -> parameter base name (per-unit keys at the strut: K, C; else at the wheel).
BODY_FIELD_PARAMETER = {"mass": "M", "roll_inertia": "J_X", "pitch_inertia": "J_Y"}
UNIT_FIELD_PARAMETER = {
    "x": "x",
    "y": "y",
    "spring_stiffness": "K",
    "harvester_damping": "C",
    "unsprung_mass": "m",
    "tire_stiffness": "k",
    "tire_damping": "c",
    "motion_ratio": "MR",
    "jounce_travel": "s_j",
    "rebound_travel": "s_r",
    "stop_stiffness": "k_s",
}
# A unit without stops: no stop force (k_s = 0) behind a nominal 1 m clearance.
NO_STOPS = {"jounce_travel": 1.0, "rebound_travel": 1.0, "stop_stiffness": 0.0}


def unit_parameters(unit: Unit) -> dict[str, float]:
    """Per-unit parameter base name -> value of ``unit`` (SI)."""
    values = {
        base: NO_STOPS[key] if getattr(unit, key) is None else getattr(unit, key)
        for key, base in UNIT_FIELD_PARAMETER.items()
    }
    values["b"] = unit.inertance
    return values


def parameter_vector(vehicle: Vehicle, gravity: float = STANDARD_GRAVITY) -> np.ndarray:
    """p in SI units, in the generated ordering (looked up by name)."""
    layout = parameter_layout(vehicle.n_units)
    p = np.zeros(len(layout.names))
    for key, base in BODY_FIELD_PARAMETER.items():
        p[layout.column(base)] = getattr(vehicle.body, key)
    p[layout.column("g")] = gravity
    for i, u in enumerate(vehicle.units):
        for base, value in unit_parameters(u).items():
            p[layout.column(base, i)] = value
    for bar in vehicle.anti_roll_bars:
        p[layout.bar_column(*bar.units)] += bar.stiffness
    return p


# A unit without an electrical harvester in the nonlinear model: no force constant, and a
# nominal 1 ohm so that the (zero) current stays defined.
_NO_HARVESTER = {"Bl": 0.0, "r": 0.0, "R": 1.0, "L": 0.0, "V_d": 0.0, "V_b": 0.0}


def circuit_vector(vehicle: Vehicle, require_inductance: bool = True) -> np.ndarray:
    """e = [Bl, r, R, L, V_d, V_b] per unit (generated ordering).

    For the RL-circuit model (``require_inductance``) every unit needs an electrical harvester
    with an inductance; otherwise units without one get zero force constant.
    """
    if require_inductance:
        missing = [
            i + 1
            for i, u in enumerate(vehicle.units)
            if u.harvester is None or u.harvester.inductance is None
        ]
        if missing:
            raise InputError(
                f"the RL-circuit model needs an electrical harvester with an inductance on "
                f"every unit; units {missing} have none"
            )
    layout = parameter_layout(vehicle.n_units)
    e = np.zeros(len(layout.circuit_names))
    for i, u in enumerate(vehicle.units):
        h = u.harvester
        values = (
            _NO_HARVESTER
            if h is None
            else {
                "Bl": h.force_constant,
                "r": h.coil_resistance,
                "R": h.load_resistance,
                "L": h.inductance or 0.0,
                "V_d": h.diode_drop,
                "V_b": h.battery_voltage,
            }
        )
        for base in layout.circuit_bases:
            e[layout.circuit_columns(base)[i]] = values[base]
    return e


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

    def __init__(self, vehicle: Vehicle, gravity: float = STANDARD_GRAVITY) -> None:
        self.vehicle = vehicle
        self.n_units = vehicle.n_units
        self._module = load_topology(self.n_units)
        self.layout = parameter_layout(self.n_units)
        self.dofs: tuple[str, ...] = tuple(self._module.DOFS)
        self.n_dofs = len(self.dofs)
        self.gravity = gravity
        self.p = parameter_vector(vehicle, gravity)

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
        p[self.layout.unit_columns("C")] = 0.0
        return p, e

    @cached_property
    def circuit_state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) of x_e' = A x_e + B u, x_e = [q; q'; I] (RL-circuit model)."""
        p, e = self.circuit_parameters
        out = self.function("circuit_state_space")(p=p, e=e)
        return _dense(out["A"]), _dense(out["B"])

    @cached_property
    def nonlinear_parameters(self) -> tuple[np.ndarray, np.ndarray]:
        """(p, e) for the nonlinear functions: electrical harvesters act through their circuit
        (rectifier, inductance neglected), damper-form ones through C_l."""
        e = circuit_vector(self.vehicle, require_inductance=False)
        p = self.p.copy()
        electrical = [i for i, u in enumerate(self.vehicle.units) if u.harvester is not None]
        p[self.layout.unit_columns("C")[electrical]] = 0.0
        return p, e

    @cached_property
    def wheel_damping(self) -> np.ndarray:
        """Harvester damping seen at each wheel, MR^2 C [N s/m] (its power: this times s'^2)."""
        p, layout = self.p, self.layout
        return p[layout.unit_columns("C")] * p[layout.unit_columns("MR")] ** 2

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
    def tire_rows(self) -> np.ndarray:
        """N x (3+N) map q -> z_l, the unsprung coordinates."""
        return np.hstack([np.zeros((self.n_units, 3)), np.eye(self.n_units)])

    @cached_property
    def deflection_matrix(self) -> np.ndarray:
        """N x (3+N) map q -> Z_l - z_l (suspension deflection, extension positive)."""
        return self.body_point_matrix - self.tire_rows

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

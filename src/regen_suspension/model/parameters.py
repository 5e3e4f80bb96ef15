"""The parameter layout of the generated code and a vehicle's parameter vectors p and e."""

from __future__ import annotations

from functools import cache
from types import ModuleType

import numpy as np

from ..errors import InputError
from ..vehicle import Unit, Vehicle
from .generated_code import load_topology

STANDARD_GRAVITY = 9.81  # m/s^2, the default g of the static state and the nonlinear model


class ParameterLayout:
    """Positions in the parameter vectors p and e, read from a generated module by name.

    The generated module is the one source of the layout (``PARAMETERS``,
    ``CIRCUIT_PARAMETERS``, ``BAR_PAIRS``); nothing else may assume an order.

    Parameters
    ----------
    module : module
        A generated topology module (:func:`load_topology`).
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
    """The parameter layout of the generated model for ``n`` units.

    Parameters
    ----------
    n : int
        Number of units N.

    Returns
    -------
    ParameterLayout
        Positions of every parameter in p and e.

    Raises
    ------
    TopologyNotGenerated
        No generated code for ``n`` units.
    """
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
    """Per-unit parameter base name -> value of ``unit`` (SI).

    Parameters
    ----------
    unit : Unit
        The suspension unit.

    Returns
    -------
    dict of str to float
        Base name (as in the generated ``UNIT_PARAMETERS``) -> value.
    """
    values = {
        base: NO_STOPS[key] if getattr(unit, key) is None else getattr(unit, key)
        for key, base in UNIT_FIELD_PARAMETER.items()
    }
    values["b"] = unit.inertance
    return values


def parameter_vector(vehicle: Vehicle, gravity: float = STANDARD_GRAVITY) -> np.ndarray:
    """The parameter vector p of ``vehicle`` in the generated ordering (looked up by name).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    gravity : float
        Gravitational acceleration g [m/s^2].

    Returns
    -------
    numpy.ndarray
        p in SI units.
    """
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
    """The circuit parameter vector e = [Bl, r, R, L, V_d, V_b] per unit (generated ordering).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    require_inductance : bool
        For the RL-circuit model every unit needs an electrical harvester with an inductance;
        otherwise units without one get zero force constant.

    Returns
    -------
    numpy.ndarray
        e in SI units [N/A, ohm, ohm, H, V, V].

    Raises
    ------
    InputError
        ``require_inductance`` and a unit without an inductance.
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

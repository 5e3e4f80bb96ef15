"""The parameter layout of the generated code and a vehicle's parameter vectors p and e."""

from __future__ import annotations

from functools import cache
from types import ModuleType

import numpy as np

from ..errors import InputError
from ..vehicle import Unit, Vehicle
from ..vehicle.fields import field_parameter, parameter_fields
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
        self.rectifier_names: tuple[str, ...] = tuple(module.RECTIFIER_PARAMETERS)
        self.rectifier_bases: tuple[str, ...] = tuple(module.RECTIFIER_UNIT_PARAMETERS)
        self.bar_pairs: tuple[tuple[int, int], ...] = tuple(module.BAR_PAIRS)
        self._index = {name: i for i, name in enumerate(self.names)}
        self._circuit_index = {name: i for i, name in enumerate(self.circuit_names)}
        self._rectifier_index = {name: i for i, name in enumerate(self.rectifier_names)}

    def column(self, base: str, unit: int | None = None) -> int:
        """Position of parameter ``base`` in p (of 0-based ``unit`` for per-unit ones)."""
        return self._index[base if unit is None else f"{base}_{unit + 1}"]

    def unit_columns(self, base: str) -> np.ndarray:
        """Positions of the per-unit parameter ``base`` in p, units 1..N."""
        return np.array([self.column(base, i) for i in range(self.n_units)])

    def circuit_columns(self, base: str) -> np.ndarray:
        """Positions of the per-unit circuit parameter ``base`` in e, units 1..N."""
        return np.array([self._circuit_index[f"{base}_{i + 1}"] for i in range(self.n_units)])

    def rectifier_columns(self, base: str) -> np.ndarray:
        """Positions of the per-unit motion-rectifier parameter ``base`` in mmr, units 1..N."""
        return np.array([self._rectifier_index[f"{base}_{i + 1}"] for i in range(self.n_units)])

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


# Vehicle-file key -> parameter base name (from the field table, ``vehicle.fields``).
BODY_FIELD_PARAMETER = field_parameter("body")
UNIT_FIELD_PARAMETER = field_parameter("unit")


def unit_parameters(unit: Unit) -> dict[str, float]:
    """Per-unit parameter base name -> value of ``unit`` (SI).

    Parameters
    ----------
    unit : Unit
        The suspension unit.

    Returns
    -------
    dict of str to float
        Base name (as in the generated ``UNIT_PARAMETERS``) -> value; the field table's
        ``absent`` value where the file leaves an optional key out (e.g. no stops).
    """
    values = {}
    for f in parameter_fields("unit"):
        value = getattr(unit, f.source)
        values[f.parameter] = f.absent if value is None else value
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
        # Without a harvester (or an inductance) the field table's ``absent`` values apply.
        for f in parameter_fields("harvester"):
            value = None if u.harvester is None else getattr(u.harvester, f.source)
            e[layout.circuit_columns(f.parameter)[i]] = f.absent if value is None else value
    return e


# A unit without a motion rectifier: no ratio and no torque constant (no force, no current);
# nominal inertia and resistance keep the coasting law J w' = -c_e w defined.
_NO_RECTIFIER = {"J_mr": 1.0, "n_mr": 0.0, "k_mr": 0.0, "r_mr": 0.0, "R_mr": 1.0}


def rectifier_vector(vehicle: Vehicle) -> np.ndarray:
    """mmr = [J, n, k_t, r, R] per unit (generated ordering) of the motion rectifiers."""
    layout = parameter_layout(vehicle.n_units)
    mmr = np.zeros(len(layout.rectifier_names))
    for i, u in enumerate(vehicle.units):
        h = u.harvester
        values = (
            {
                "J_mr": h.rotor_inertia,
                "n_mr": h.transmission_ratio,
                "k_mr": h.torque_constant,
                "r_mr": h.coil_resistance,
                "R_mr": h.load_resistance,
            }
            if u.motion_rectifier
            else _NO_RECTIFIER
        )
        for base in layout.rectifier_bases:
            mmr[layout.rectifier_columns(base)[i]] = values[base]
    return mmr

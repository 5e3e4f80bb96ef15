"""Numeric model of one vehicle: its numbers fed through the generated CasADi functions."""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass
from functools import cached_property
from typing import TypeVar

import casadi as ca
import numpy as np

from ..vehicle import Vehicle
from .generated_code import generated_function, load_topology
from .parameters import (
    STANDARD_GRAVITY,
    circuit_vector,
    parameter_layout,
    parameter_vector,
    rectifier_vector,
)

T = TypeVar("T")


def _dense(value: ca.DM) -> np.ndarray:
    return np.asarray(ca.DM(value).full(), dtype=float)


@dataclass(frozen=True)
class Matrices:
    """The linear equations of motion M q'' + C q' + K q = K_road h + C_road h'.

    SI units; q = [z, theta_X, theta_Y, z_1..z_N].

    Attributes
    ----------
    M, C, K : numpy.ndarray, shape (3+N, 3+N)
        Mass [kg, kg m^2], damping [N s/m] and stiffness [N/m] matrices.
    K_road, C_road : numpy.ndarray, shape (3+N, N)
        Road stiffness and damping input matrices.
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    K_road: np.ndarray
    C_road: np.ndarray


class VehicleModel:
    """Numeric model of one vehicle: its numbers fed through the generated CasADi functions.

    Matrices, state space and energy terms come from the generated code of the vehicle's
    topology (``regen-suspension derive`` makes a missing one).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    gravity : float
        Gravitational acceleration g [m/s^2] for the static state and the full vehicle.

    Raises
    ------
    TopologyNotGenerated
        No generated code for this number of units and harvester kinds (an ``InputError``).

    Examples
    --------
    >>> import regen_suspension as rs
    >>> model = rs.VehicleModel(rs.paper_vehicle())
    >>> model.n_dofs
    7
    """

    def __init__(self, vehicle: Vehicle, gravity: float = STANDARD_GRAVITY) -> None:
        self.vehicle = vehicle
        self.n_units = vehicle.n_units
        self._module = load_topology(self.n_units)
        self.layout = parameter_layout(self.n_units)
        self.dofs: tuple[str, ...] = tuple(self._module.DOFS)
        self.n_dofs = len(self.dofs)
        self.gravity = gravity
        self.p = parameter_vector(vehicle, gravity)
        self._kept: dict = {}

    def function(self, name: str) -> ca.Function:
        return generated_function(self.n_units, name)

    def kept(self, key: Hashable, build: Callable[[], T]) -> T:
        """``build()``, computed once per ``key`` for this model and kept with it.

        What the model's runs derive from its numbers and share: a CasADi function with the
        vehicle's numbers folded in costs milliseconds to build and is the same for every
        road. Models are immutable, so what is kept never goes stale.

        Parameters
        ----------
        key : hashable
            What is kept, with whatever it depends on besides the model.
        build : callable
            Makes it, without arguments.

        Returns
        -------
        object
            The kept value (built on the first call with ``key``).
        """
        if key not in self._kept:
            self._kept[key] = build()
        return self._kept[key]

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
        # A motion rectifier's inertance and generator act through the rectifier functions.
        rectified = [i - 1 for i in self.vehicle.rectifier_units]
        p[self.layout.unit_columns("b")[rectified]] = 0.0
        e[self.layout.circuit_columns("Bl")[rectified]] = 0.0
        return p, e

    @cached_property
    def rectifier_parameters(self) -> np.ndarray:
        """mmr for the rectifier functions: [J, n, k_t, r, R] per unit (n = 0 without one)."""
        return rectifier_vector(self.vehicle)

    @property
    def has_rectifier(self) -> bool:
        """True when any unit has a mechanical motion rectifier (nonlinear model only)."""
        return bool(self.vehicle.rectifier_units)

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
    def output_matrices(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Generated linear outputs by name: (C (N, 2(3+N)) on x = [q; q'], D (N, 2N) on
        [h; h']), y = C x + D [h; h'] (generated ``output_matrices``; names in its module's
        ``LINEAR_OUTPUTS``: body_point, travel, travel_rate, tire_deflection [m, m/s],
        tire_spring_load k (h - z), tire_load k (h - z) + c (h' - z') [N])."""
        out = self.function("output_matrices")(p=self.p)
        C, D = _dense(out["C_out"]), _dense(out["D_out"])
        N = self.n_units
        return {
            name: (C[k * N : (k + 1) * N], D[k * N : (k + 1) * N])
            for k, name in enumerate(self._module.LINEAR_OUTPUTS)
        }

    def linear_output(
        self, name: str, x: np.ndarray, h: np.ndarray, h_dot: np.ndarray
    ) -> np.ndarray:
        """Linear output ``name`` (see :attr:`output_matrices`) along samples.

        Parameters
        ----------
        name : str
            One of the generated ``LINEAR_OUTPUTS`` (e.g. ``"tire_load"``).
        x : numpy.ndarray
            (nt, 2(3+N)) states `[q; q']` [m, rad, m/s, rad/s].
        h, h_dot : numpy.ndarray
            (nt, N) road heights [m] and rates [m/s] under the units.

        Returns
        -------
        numpy.ndarray
            (nt, N) in SI units (m, m/s or N).
        """
        C, D = self.output_matrices[name]
        return x @ C.T + np.hstack([h, h_dot]) @ D.T

    @cached_property
    def body_point_matrix(self) -> np.ndarray:
        """N x (3+N) map q -> Z, body point above each unit: Z_l = z + y_l theta_X - x_l theta_Y
        (the q block of the generated ``body_point`` output)."""
        return self.output_matrices["body_point"][0][:, : self.n_dofs]

    @cached_property
    def deflection_matrix(self) -> np.ndarray:
        """N x (3+N) map q -> Z_l - z_l (suspension deflection at the wheel, extension positive;
        the q block of the generated ``travel`` output)."""
        return self.output_matrices["travel"][0][:, : self.n_dofs]

    def evaluate(self, name: str, **inputs: np.ndarray) -> dict[str, np.ndarray]:
        """Generated function ``name`` over nt samples at once.

        Each input is either (nt, k) rows, one per sample, or a constant (k,) vector shared by
        all samples (e.g. ``p``). Returns (nt,) for scalar outputs and (nt, k) otherwise.
        Evaluated by the cached NumPy replay of its SX algorithm (``batch.evaluate_generated``:
        the same numbers, bit for bit, as CasADi's ``map``, which cost about 30 times more
        here, building the map included).
        """
        from .batch import evaluate_generated  # with SciPy: only for runs that need it

        return evaluate_generated(self.n_units, name, **inputs)

    def energy(self, x: np.ndarray, h: np.ndarray, h_dot: np.ndarray) -> dict[str, np.ndarray]:
        """Energy terms of the damper model along a trajectory.

        x (nt, 2(3+N)), h and h_dot (nt, N). Returns arrays of shape (nt,) for energies (J) and
        (nt, N) for per-unit powers (W): kinetic, potential_paper, potential_physical,
        input_power_paper, tire_dissipation_paper, road_power_physical, tire_loss_physical,
        harvester_dissipation, harvested_power, coil_loss (see ``DerivedModel.energy``).
        """
        x, h, h_dot = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (x, h, h_dot))
        return self.evaluate("energy", x=x, h=h, h_dot=h_dot, p=self.p, load_share=self.load_share)

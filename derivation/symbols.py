"""Named symbols of the N-unit model: parameters, generalised coordinates, road inputs.

The orderings defined here are the single source of the parameter layout: the code generator
writes them into the generated module (``PARAMETERS``, ``CIRCUIT_PARAMETERS``, per-unit base
names), and every runtime consumer looks positions up there by name, never by offset.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cached_property

import sympy as sp

from regen_suspension.vehicle.fields import parameter_fields


def _rows(*tables: str) -> tuple[tuple[str, str, str], ...]:
    """(symbol base name, meaning, SI unit) of the field table's parameters of ``tables``."""
    return tuple((f.parameter, f.meaning, f.unit) for f in parameter_fields(*tables))


# The parameters come from the one field table (``regen_suspension.vehicle.fields``), in its
# order. Body and global parameters come first in p.
BODY_PARAMETERS = _rows("body", "model")
# Per unit, at the strut (K, C, b) or at the wheel (the others). MR is strut travel per unit
# wheel travel, so the strut elements act at the wheel as MR^2 K, MR^2 C and MR^2 b.
UNIT_PARAMETERS = _rows("unit")
# Electrical harvester parameters per unit: the RL-circuit model (paper Eq. 15) and the
# rectifier of the nonlinear model. Bl is the strut's force per ampere (= EMF per strut
# velocity): B l for a linear harvester, k_tau n for a rotary one.
CIRCUIT_PARAMETERS = _rows("harvester")
# Mechanical motion rectifier per unit (rotary harvester behind two one-way clutches): a unit
# without one has n_mr = 0 and k_mr = 0 (no force, no current) and nominal J_mr = 1, R_mr = 1.
RECTIFIER_PARAMETERS = (
    ("J_mr", "rotor and flywheel inertia of the motion rectifier", "kg m^2"),
    ("n_mr", "transmission ratio: rotor angle per strut travel", "rad/m"),
    ("k_mr", "generator torque constant", "N m/A"),
    ("r_mr", "generator coil resistance", "ohm"),
    ("R_mr", "load resistance the generator sees", "ohm"),
)
# Anti-roll bars between unit pairs i < j: potential k (s_i - s_j)^2 / 2 at the wheels.
(BAR_PARAMETER,) = _rows("anti_roll_bar")

# The paper's vehicle as a special case of this layout.
PAPER_SPECIAL_CASE = {"MR": 1, "b": 0, "k_bar": 0}


def _real(name: str) -> sp.Symbol:
    return sp.Symbol(name, real=True)


def bar_pairs(n: int) -> tuple[tuple[int, int], ...]:
    """Unit index pairs (i, j), 0-based, i < j, in the order of the bar parameters."""
    return tuple(itertools.combinations(range(n), 2))


def bar_name(i: int, j: int) -> str:
    """Parameter name of the bar between 0-based units i < j (1-based in the name)."""
    return f"k_bar_{i + 1}_{j + 1}"


@dataclass(frozen=True)
class ModelSymbols:
    """All symbols of a vehicle with ``n`` suspension units (units numbered 1..n)."""

    n: int

    def __post_init__(self) -> None:
        if self.n < 3:
            raise ValueError(
                f"a rigid body in heave, roll and pitch needs >= 3 units, got {self.n}"
            )

    # --- parameters -------------------------------------------------------------------------
    @cached_property
    def body(self) -> tuple[sp.Symbol, sp.Symbol, sp.Symbol]:
        """(M, J_X, J_Y)."""
        return tuple(_real(name) for name, _, _ in BODY_PARAMETERS[:3])

    @cached_property
    def gravity(self) -> sp.Symbol:
        return _real("g")

    def _per_unit(self, base: str) -> tuple[sp.Symbol, ...]:
        return tuple(_real(f"{base}_{i}") for i in range(1, self.n + 1))

    @cached_property
    def unit(self) -> dict[str, tuple[sp.Symbol, ...]]:
        """Per-unit parameter symbols keyed by base name: unit["K"][l] is K_{l+1}."""
        return {base: self._per_unit(base) for base, _, _ in UNIT_PARAMETERS}

    @cached_property
    def circuit(self) -> dict[str, tuple[sp.Symbol, ...]]:
        return {base: self._per_unit(base) for base, _, _ in CIRCUIT_PARAMETERS}

    @cached_property
    def rectifier(self) -> dict[str, tuple[sp.Symbol, ...]]:
        """Per-unit motion-rectifier parameter symbols keyed by base name."""
        return {base: self._per_unit(base) for base, _, _ in RECTIFIER_PARAMETERS}

    @cached_property
    def rectifier_parameters(self) -> tuple[sp.Symbol, ...]:
        """[J_mr_1, n_mr_1, k_mr_1, r_mr_1, R_mr_1, J_mr_2, ...] (RECTIFIER_PARAMETERS per unit)."""
        return tuple(
            self.rectifier[base][i] for i in range(self.n) for base, _, _ in RECTIFIER_PARAMETERS
        )

    @cached_property
    def engaged(self) -> sp.Matrix:
        """Clutch state per unit: 1 while the rectifier drives the flywheel, 0 while it coasts."""
        return sp.Matrix(self._per_unit("engaged"))

    @cached_property
    def direction(self) -> sp.Matrix:
        """Which clutch drives, per unit: the sign (+1 or -1) of the strut rate while engaged."""
        return sp.Matrix(self._per_unit("direction"))

    @cached_property
    def flywheel_speed(self) -> sp.Matrix:
        """Generator and flywheel speed w_l >= 0 (rad/s), a state while the clutch is open."""
        return sp.Matrix(self._per_unit("w"))

    @cached_property
    def bars(self) -> dict[tuple[int, int], sp.Symbol]:
        """Anti-roll bar stiffness symbol per 0-based unit pair (i, j), i < j."""
        return {(i, j): _real(bar_name(i, j)) for i, j in bar_pairs(self.n)}

    @cached_property
    def parameters(self) -> tuple[sp.Symbol, ...]:
        """p = [M, J_X, J_Y, g, unit 1 (UNIT_PARAMETERS order), unit 2, ..., bars]."""
        per_unit = [self.unit[base][i] for i in range(self.n) for base, _, _ in UNIT_PARAMETERS]
        return (*self.body, self.gravity, *per_unit, *self.bars.values())

    @cached_property
    def circuit_parameters(self) -> tuple[sp.Symbol, ...]:
        """e = [Bl_1, r_1, R_1, L_1, V_d_1, V_b_1, Bl_2, ...] (CIRCUIT_PARAMETERS per unit)."""
        return tuple(
            self.circuit[base][i] for i in range(self.n) for base, _, _ in CIRCUIT_PARAMETERS
        )

    @cached_property
    def paper_special_case(self) -> dict[sp.Symbol, int]:
        """Substitution giving the paper's vehicle: MR = 1, no inerters, no bars."""
        subs = {sym: PAPER_SPECIAL_CASE["MR"] for sym in self.unit["MR"]}
        subs |= {sym: PAPER_SPECIAL_CASE["b"] for sym in self.unit["b"]}
        subs |= {sym: PAPER_SPECIAL_CASE["k_bar"] for sym in self.bars.values()}
        return subs

    # --- coordinates and inputs ---------------------------------------------------------------
    @cached_property
    def dof_names(self) -> tuple[str, ...]:
        return ("heave", "roll", "pitch", *(f"unsprung_{i}" for i in range(1, self.n + 1)))

    def _vector(self, template: str) -> sp.Matrix:
        names = ("z", "theta_X", "theta_Y", *(f"z_{i}" for i in range(1, self.n + 1)))
        return sp.Matrix([_real(template.format(name)) for name in names])

    @cached_property
    def q(self) -> sp.Matrix:
        """Generalised coordinates [z, theta_X, theta_Y, z_1..z_n] (m, rad)."""
        return self._vector("{}")

    @cached_property
    def qd(self) -> sp.Matrix:
        return self._vector("{}_dot")

    @cached_property
    def qdd(self) -> sp.Matrix:
        return self._vector("{}_ddot")

    @cached_property
    def q_static(self) -> sp.Matrix:
        """Static equilibrium coordinates (m, rad), measured from the unloaded state."""
        return self._vector("{}_s")

    @cached_property
    def h(self) -> sp.Matrix:
        """Road heights under the units (m)."""
        return sp.Matrix(self._per_unit("h"))

    @cached_property
    def hd(self) -> sp.Matrix:
        """Road height rates dh/dt (m/s): a symbol of its own, not a derivative of h."""
        return sp.Matrix(self._per_unit("h_dot"))

    @cached_property
    def current(self) -> sp.Matrix:
        """Harvester coil currents I_1..I_n (A) of the RL-circuit model."""
        return sp.Matrix(self._per_unit("I"))

    @cached_property
    def current_rate(self) -> sp.Matrix:
        return sp.Matrix(self._per_unit("I_dot"))

    # --- kinematics (paper Eqs. 3-4) ------------------------------------------------------------
    def body_point(self, coords: sp.Matrix) -> list[sp.Expr]:
        """Body point above each unit (Eq. 3): Z_l = z + y_l theta_X - x_l theta_Y."""
        z, roll, pitch = coords[0], coords[1], coords[2]
        return [
            z + y * roll - x * pitch for x, y in zip(self.unit["x"], self.unit["y"], strict=True)
        ]

    def unsprung(self, coords: sp.Matrix) -> list[sp.Expr]:
        return list(coords[3:])

    def extension(self, coords: sp.Matrix) -> list[sp.Expr]:
        """Suspension extension at each wheel, s_l = Z_l - z_l (of q, q' or q'')."""
        return [a - b for a, b in zip(self.body_point(coords), self.unsprung(coords), strict=True)]

"""The vehicle's types: a rigid body on N suspension units, their harvesters and bars.

All quantities are SI. Axes are ISO 8855 body axes through the sprung mass centre: x forward,
y to the left, z up. Units are numbered 1..N in file order.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from .. import errors


@dataclass(frozen=True)
class Body:
    """Sprung body. mass [kg], roll_inertia J_X [kg m^2], pitch_inertia J_Y [kg m^2]."""

    mass: float
    roll_inertia: float
    pitch_inertia: float


@dataclass(frozen=True)
class Harvester:
    """Electrical description of an electromagnetic harvester (paper Eqs. 13-18).

    Linear form: flux_length B*l [T m = N/A]. Rotary form (ball screw or rack and pinion
    driving a generator): torque_constant k_tau [N m/A = V s/rad], transmission_ratio n [rad of
    rotor per m of strut travel], rotor_inertia J [kg m^2]. Either way the strut sees the force
    constant Bl = B l or k_tau n [N/A]. coil_resistance r [ohm], load_resistance R [ohm],
    inductance L [H] (None: neglected, the harvester is then the damper of Eq. 17).
    Rectifier (nonlinear model only): diode_drop V_d [V] per diode (two in the path of a
    bridge) and battery_voltage V_b [V]; 0 and 0 is the plain resistive harvester.
    motion_rectifier (rotary form only): two one-way clutches drive the generator and its
    flywheel in one direction (the mechanical motion rectifier); engaged it is the rotary
    harvester, disengaged the flywheel coasts and the strut feels nothing (nonlinear model).
    """

    flux_length: float | None
    coil_resistance: float
    load_resistance: float
    inductance: float | None = None
    torque_constant: float | None = None
    transmission_ratio: float | None = None
    rotor_inertia: float | None = None
    diode_drop: float = 0.0
    battery_voltage: float = 0.0
    motion_rectifier: bool = False

    @property
    def shaft_damping(self) -> float:
        """Electrical damping at the generator shaft c_e = k_t^2 / (R + r) [N m s/rad]."""
        k = self.torque_constant
        return k * k / (self.load_resistance + self.coil_resistance)

    @property
    def rotary(self) -> bool:
        return self.flux_length is None

    @property
    def force_constant(self) -> float:
        """Strut force per ampere = EMF per strut velocity [N/A]: B l or k_tau n."""
        if self.rotary:
            return self.torque_constant * self.transmission_ratio
        return self.flux_length

    @property
    def inertance(self) -> float:
        """Inertance at the strut [kg]: J n^2 for a rotary harvester, 0 for a linear one."""
        n = self.transmission_ratio
        return self.rotor_inertia * n * n if self.rotary else 0.0

    @property
    def damping(self) -> float:
        """Equivalent damping at the strut C = Bl^2 / (R + r) [N s/m] (Eq. 17)."""
        # x * x, not x**2: a float power raises OverflowError where a product gives inf.
        force = self.force_constant
        return force * force / (self.load_resistance + self.coil_resistance)

    @property
    def load_share(self) -> float:
        """Share of the harvester's dissipation collected in the load, R / (R + r) (Eq. 18)."""
        return self.load_resistance / (self.load_resistance + self.coil_resistance)

    @property
    def has_rectifier(self) -> bool:
        return self.diode_drop > 0.0 or self.battery_voltage > 0.0

    def with_force_scale(self, factor: float) -> Harvester:
        """The same harvester with its force constant multiplied by ``factor``."""
        if self.rotary:
            return replace(self, torque_constant=self.torque_constant * factor)
        return replace(self, flux_length=self.flux_length * factor)


@dataclass(frozen=True)
class Unit:
    """One suspension unit: spring K and harvester C on a strut between body and unsprung mass
    m, tire k, c between unsprung mass and road.

    x, y [m] body-axis position; spring_stiffness K [N/m] and harvester_damping C [N s/m] at
    the strut; unsprung_mass m [kg]; tire_stiffness k [N/m]; tire_damping c [N s/m];
    motion_ratio MR [1], strut travel per unit wheel travel (at the wheel the strut elements
    act as MR^2 K, MR^2 C, MR^2 b). Optional bump and rebound stops (all three or none):
    jounce_travel and rebound_travel [m] from the static position at the wheel, stop_stiffness
    [N/m] at the wheel. ``harvester`` is set when the file gave the electrical form;
    ``harvester_damping`` is then derived from it. Without it, the paper's limit r -> 0
    applies (all dissipation collected).
    """

    name: str
    x: float
    y: float
    spring_stiffness: float
    harvester_damping: float
    unsprung_mass: float
    tire_stiffness: float
    tire_damping: float
    harvester: Harvester | None = None
    motion_ratio: float = 1.0
    jounce_travel: float | None = None
    rebound_travel: float | None = None
    stop_stiffness: float | None = None

    @property
    def load_share(self) -> float:
        """Share of harvester dissipation collected in the load (1 for the damper form)."""
        return 1.0 if self.harvester is None else self.harvester.load_share

    @property
    def inertance(self) -> float:
        """Inertance at the strut [kg] (rotary harvester's rotor, J n^2)."""
        return 0.0 if self.harvester is None else self.harvester.inertance

    @property
    def motion_rectifier(self) -> bool:
        """Whether the unit's harvester sits behind a mechanical motion rectifier."""
        return self.harvester is not None and self.harvester.motion_rectifier

    @property
    def has_stops(self) -> bool:
        return self.stop_stiffness is not None


@dataclass(frozen=True)
class AntiRollBar:
    """A bar between two units: potential stiffness (s_i - s_j)^2 / 2, s the suspension
    extension at the wheel. units: 1-based (i, j); stiffness [N/m] at the wheels."""

    units: tuple[int, int]
    stiffness: float


@dataclass(frozen=True)
class Vehicle:
    """A named body on N >= 3 units; ``source`` names the file it came from (for messages)."""

    name: str
    body: Body
    units: tuple[Unit, ...]
    source: str = field(default="<built-in>", compare=False)
    anti_roll_bars: tuple[AntiRollBar, ...] = ()

    @property
    def n_units(self) -> int:
        return len(self.units)

    @property
    def rectifier_units(self) -> tuple[int, ...]:
        """1-based numbers of the units with a mechanical motion rectifier."""
        return tuple(i for i, u in enumerate(self.units, start=1) if u.motion_rectifier)

    def with_damping_scale(self, scale: float) -> Vehicle:
        """The same vehicle with every harvester damping multiplied by ``scale`` (>= 0).

        Electrical harvesters keep their load share; only the equivalent damping scales
        (as if the force constant B l or k_tau were scaled by sqrt(scale)).
        """
        scale = errors.damping_scale("damping scale", scale)
        units = tuple(
            replace(
                u,
                harvester_damping=u.harvester_damping * scale,
                harvester=None if u.harvester is None else u.harvester.with_force_scale(scale**0.5),
            )
            for u in self.units
        )
        return replace(self, units=units)

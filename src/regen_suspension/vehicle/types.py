"""The vehicle's types: a rigid body on N suspension units, their harvesters and bars.

All quantities are SI. Axes are ISO 8855 body axes through the sprung mass centre: x forward,
y to the left, z up. Units are numbered 1..N in file order.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from dataclasses import fields as dataclass_fields

from .. import errors
from .harvester import HarvesterKind, StrutElements, kind_of, strut_elements


@dataclass(frozen=True)
class Body:
    """Sprung body of the vehicle.

    Attributes
    ----------
    mass : float
        Sprung mass M [kg].
    roll_inertia : float
        Roll moment of inertia J_X about the mass centre [kg m^2].
    pitch_inertia : float
        Pitch moment of inertia J_Y about the mass centre [kg m^2].
    """

    mass: float
    roll_inertia: float
    pitch_inertia: float


@dataclass(frozen=True)
class Harvester:
    """Electrical description of an electromagnetic harvester (paper Eqs. 13-18).

    Either way (linear or rotary form) the strut sees the force constant B l or k_tau n [N/A];
    the equivalent damping is C = (force constant)^2 / (R + r) and the load collects the share
    R / (R + r) of the harvester's dissipation. That mapping lives in :mod:`.harvester`, for
    every kind (``kind``, ``strut``).

    Attributes
    ----------
    flux_length : float or None
        Linear form: B l [T m = N/A]; None for the rotary form.
    coil_resistance : float
        Coil resistance r [ohm].
    load_resistance : float
        Load resistance R [ohm].
    inductance : float or None
        Coil inductance L [H]; None: neglected (the harvester is the damper of Eq. 17).
    torque_constant : float or None
        Rotary form (ball screw or rack and pinion driving a generator): k_tau [N m/A = V s/rad].
    transmission_ratio : float or None
        Rotary form: n, rad of rotor per m of strut travel [rad/m].
    rotor_inertia : float or None
        Rotary form: rotor inertia J [kg m^2]; the strut sees the inertance J n^2 [kg].
    diode_drop : float
        Rectifier (nonlinear model only): forward drop V_d per diode [V] (two in the path of a
        bridge).
    battery_voltage : float
        Rectifier (nonlinear model only): battery voltage V_b [V]. 0 and 0 is the plain resistive
        harvester.
    motion_rectifier : bool
        Rotary form only: two one-way clutches drive the generator and its flywheel in one
        direction (the mechanical motion rectifier). Engaged it is the rotary harvester;
        coasting (flywheel faster than the input) the strut feels nothing. Nonlinear model
        only (``full_vehicle.motion_rectifier``).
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
    def fields(self) -> dict[str, float | None]:
        """Field name -> value (None where not given), as ``harvester.strut_elements`` takes."""
        return {f.name: getattr(self, f.name) for f in dataclass_fields(self)}

    @property
    def kind(self) -> HarvesterKind:
        """The harvester's kind (``harvester.KINDS``): linear or rotary."""
        return kind_of(self.fields)

    @property
    def rotary(self) -> bool:
        return self.kind.name == "rotary"

    @property
    def strut(self) -> StrutElements:
        """Force constant [N/A], damping [N s/m], inertance [kg] and load share at the strut."""
        return strut_elements(self.kind, self.fields)

    @property
    def force_constant(self) -> float:
        """Strut force per ampere = EMF per strut velocity [N/A]: B l or k_tau n."""
        return self.strut.force_constant

    @property
    def inertance(self) -> float:
        """Inertance at the strut [kg]: J n^2 for a rotary harvester, 0 for a linear one."""
        return self.strut.inertance

    @property
    def damping(self) -> float:
        """Equivalent damping at the strut C = Bl^2 / (R + r) [N s/m] (Eq. 17)."""
        return self.strut.damping

    @property
    def load_share(self) -> float:
        """Share of the harvester's dissipation collected in the load, R / (R + r) (Eq. 18)."""
        return self.strut.load_share

    @property
    def has_rectifier(self) -> bool:
        return self.diode_drop > 0.0 or self.battery_voltage > 0.0

    def with_force_scale(self, factor: float) -> Harvester:
        """The same harvester with its force constant multiplied by ``factor``."""
        key = self.kind.force_key
        return replace(self, **{key: getattr(self, key) * factor})


@dataclass(frozen=True)
class Unit:
    """One suspension unit: spring K and harvester C on a strut between body and unsprung mass m,
    tire k, c between unsprung mass and road.

    At the wheel the strut elements act as MR^2 K, MR^2 C, MR^2 b (MR the motion ratio). Without
    a ``harvester`` the paper's limit r -> 0 applies (all dissipation collected).

    Attributes
    ----------
    name : str
        The unit's name (for messages and tables).
    x, y : float
        Position in body axes (x forward, y to the left of the mass centre) [m].
    spring_stiffness : float
        Spring stiffness K at the strut [N/m].
    harvester_damping : float
        Harvester damping C at the strut [N s/m]; derived from ``harvester`` when that is given.
    unsprung_mass : float
        Unsprung mass m [kg].
    tire_stiffness : float
        Tire stiffness k [N/m].
    tire_damping : float
        Tire damping c [N s/m].
    harvester : Harvester or None
        The electrical form of the harvester, when the file gave it.
    motion_ratio : float
        Strut travel per unit wheel travel MR [1].
    jounce_travel, rebound_travel : float or None
        Bump and rebound stop clearances from the static position at the wheel [m] (all three
        stop fields or none).
    stop_stiffness : float or None
        Stop stiffness at the wheel [N/m].
    tire_radius : float or None
        Tire radius R [m], the rigid ring of ``--tire envelope`` (``roads.envelope``).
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
    tire_radius: float | None = None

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
    """An anti-roll bar between two units: potential energy stiffness (s_i - s_j)^2 / 2, s the
    suspension extension at the wheel.

    Attributes
    ----------
    units : tuple of int
        The two units it joins, 1-based (i, j).
    stiffness : float
        Bar stiffness at the wheels [N/m].
    """

    units: tuple[int, int]
    stiffness: float


@dataclass(frozen=True)
class Battery:
    """A battery store: constant open-circuit voltage behind an internal resistance.

    Attributes
    ----------
    voltage : float
        Open-circuit voltage V [V].
    internal_resistance : float
        R_b [ohm]; a charging or discharging current I loses R_b I^2.
    capacity_wh : float
        Energy between empty and full [W h].
    initial_soc : float
        State of charge at t = 0, 0..1.
    """

    voltage: float
    internal_resistance: float
    capacity_wh: float
    initial_soc: float
    kind = "battery"


@dataclass(frozen=True)
class Supercapacitor:
    """A supercapacitor store: capacitance C behind an ESR, stored energy C v^2 / 2.

    Attributes
    ----------
    capacitance : float
        C [F].
    esr : float
        Equivalent series resistance [ohm].
    initial_voltage : float
        Voltage at t = 0 [V] (> 0, <= ``max_voltage``).
    max_voltage : float
        Rated voltage [V]; energy offered beyond C v_max^2 / 2 is curtailed.
    """

    capacitance: float
    esr: float
    initial_voltage: float
    max_voltage: float
    kind = "supercapacitor"


@dataclass(frozen=True)
class Electronics:
    """The power converter that emulates each unit's load resistance R, and its store.

    Attributes
    ----------
    converter_quiescent_power : float
        Drawn per unit whenever the vehicle runs [W].
    converter_series_resistance : float
        r_s [ohm]: conduction loss i^2 r_s inside the converter (the coil still sees R).
    controller_power : float
        Semi-active electronics, drawn per unit from the store [W].
    storage : Battery or Supercapacitor
        The store the converter charges.
    """

    converter_quiescent_power: float
    converter_series_resistance: float
    controller_power: float
    storage: Battery | Supercapacitor


@dataclass(frozen=True)
class Vehicle:
    """A named rigid body on N >= 3 suspension units.

    Attributes
    ----------
    name : str
        The vehicle's name.
    body : Body
        The sprung body.
    units : tuple of Unit
        The suspension units, numbered 1..N in this order.
    source : str
        The file it came from (for messages); ``"<built-in>"`` otherwise.
    anti_roll_bars : tuple of AntiRollBar
        Anti-roll bars between pairs of units.
    electronics : Electronics or None
        The converter and store (``[electronics]``), None without.

    Examples
    --------
    >>> import regen_suspension as rs
    >>> vehicle = rs.paper_vehicle()
    >>> vehicle.n_units, vehicle.body.mass
    (4, 1440.0)
    """

    name: str
    body: Body
    units: tuple[Unit, ...]
    source: str = field(default="<built-in>", compare=False)
    anti_roll_bars: tuple[AntiRollBar, ...] = ()
    electronics: Electronics | None = None

    @property
    def n_units(self) -> int:
        return len(self.units)

    @property
    def rectifier_units(self) -> tuple[int, ...]:
        """1-based numbers of the units with a mechanical motion rectifier."""
        return tuple(i for i, u in enumerate(self.units, start=1) if u.motion_rectifier)

    def require_linear(self, analysis: str) -> None:
        """Refuse a linear ``analysis`` of a vehicle with motion rectifiers.

        Parameters
        ----------
        analysis : str
            What was asked for (a command name), for the message.

        Raises
        ------
        InputError
            If any unit has a motion rectifier: its clutches switch, so it is no linear
            damper; the message names the commands that handle it.
        """
        if self.rectifier_units:
            raise errors.InputError(
                f"{self.name}: units {list(self.rectifier_units)} have a mechanical motion "
                f"rectifier, which switches (its clutches open and close) and is no linear "
                f"damper, so {analysis} cannot analyse it; use `simulate --model nonlinear` "
                "or `drive`"
            )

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

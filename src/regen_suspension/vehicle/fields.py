"""The one table of a vehicle's numbers: file key <-> model parameter, unit, sign rule.

Every row is one number of a vehicle. The vehicle-file parser and writer
(:mod:`.file_format`) read the rows with a ``key``; the derivation's symbols
(``derivation/symbols.py``: ``BODY_PARAMETERS``, ``UNIT_PARAMETERS``,
``CIRCUIT_PARAMETERS``) are the rows with a ``parameter``, in table order; and the runtime
layout (``model.parameters``) fills each parameter from the row's ``attribute`` of the
parsed ``Body``, ``Unit`` or ``Harvester``. A new model parameter that a vehicle file gives
is one row here (and the attribute on the type, and a magnitude bound in
:mod:`.file_format` for a number), then ``python -m regen_suspension.derivation.codegen
--update``. Example: a per-unit tire radius (m, optional) is
``Field("unit", "tire_radius", POSITIVE, "m", required=False, parameter="r_t", meaning="tire
radius", unit="m", place="wheel", absent=0.0)`` and ``Unit.tire_radius: float | None = None``;
a motion-rectifier flag on rotary harvesters is ``Field("harvester", "motion_rectifier",
FLAG, "the generator turns one way", required=False, parameter=..., absent=0.0)`` and
``Harvester.motion_rectifier: bool = False``.

Columns: ``table`` ("body", "unit", "harvester", "anti_roll_bar", "electronics", "battery",
"supercapacitor", or "model" for numbers no file gives); ``key`` (the file key = the type's
attribute, None for a derived number);
``rule`` (POSITIVE, NON_NEGATIVE, None: any finite number; FLAG: true or false, 1 or 0
as a model parameter); ``si`` (SI unit and what it is,
written as the file comment); ``required``; ``parameter`` (base name of the model symbol,
per unit ``<parameter>_l``, None: not a model parameter); ``meaning`` and ``unit`` of the
parameter (generated docs and FMU units); ``place`` ("strut" or "wheel" for per-unit
parameters: where the element acts); ``attribute`` (where the value is read, default the
key); ``absent`` (the parameter's value when the file leaves an optional key out, or a unit
has no harvester).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..tomldata import NON_NEGATIVE, POSITIVE

FLAG = "true or false"
"""Sign rule of a yes/no field (e.g. a harvester's motion rectifier): a TOML boolean."""


@dataclass(frozen=True)
class Field:
    """One number of a vehicle (see the module docstring for the columns)."""

    table: str
    key: str | None
    rule: str | None = None
    si: str = ""
    required: bool = True
    parameter: str | None = None
    meaning: str = ""
    unit: str = ""
    place: str | None = None
    attribute: str | None = None
    absent: float | None = None

    @property
    def source(self) -> str | None:
        """Attribute of the parsed type that holds the parameter's value."""
        return self.attribute or self.key


FIELDS = (
    # --- body ---------------------------------------------------------------------------------
    Field("body", "mass", POSITIVE, "kg", parameter="M", meaning="body mass", unit="kg"),
    Field(
        "body",
        "roll_inertia",
        POSITIVE,
        "kg m^2",
        parameter="J_X",
        meaning="body roll inertia",
        unit="kg m^2",
    ),
    Field(
        "body",
        "pitch_inertia",
        POSITIVE,
        "kg m^2",
        parameter="J_Y",
        meaning="body pitch inertia",
        unit="kg m^2",
    ),
    Field(
        "model",
        None,
        parameter="g",
        meaning="gravitational acceleration (nonlinear model and static state only)",
        unit="m/s^2",
    ),
    # --- unit (K, C, b act at the strut: MR^2 K, MR^2 C, MR^2 b at the wheel) ------------------
    Field(
        "unit",
        "x",
        None,
        "m, forward of the mass centre",
        parameter="x",
        meaning="longitudinal position (forward)",
        unit="m",
    ),
    Field(
        "unit",
        "y",
        None,
        "m, to the left",
        parameter="y",
        meaning="lateral position (left)",
        unit="m",
    ),
    Field(
        "unit",
        "spring_stiffness",
        POSITIVE,
        "N/m",
        parameter="K",
        meaning="suspension spring stiffness at the strut",
        unit="N/m",
        place="strut",
    ),
    # Required through the either-or rule with [unit.harvester].
    Field(
        "unit",
        "harvester_damping",
        NON_NEGATIVE,
        "N s/m",
        required=False,
        parameter="C",
        meaning="harvester (or parallel mechanical) damping at the strut",
        unit="N s/m",
        place="strut",
    ),
    Field(
        "unit",
        "unsprung_mass",
        POSITIVE,
        "kg",
        parameter="m",
        meaning="unsprung mass",
        unit="kg",
        place="wheel",
    ),
    Field(
        "unit",
        "tire_stiffness",
        POSITIVE,
        "N/m",
        parameter="k",
        meaning="tire stiffness",
        unit="N/m",
        place="wheel",
    ),
    Field(
        "unit",
        "tire_damping",
        NON_NEGATIVE,
        "N s/m",
        parameter="c",
        meaning="tire damping",
        unit="N s/m",
        place="wheel",
    ),
    Field(
        "unit",
        "motion_ratio",
        POSITIVE,
        "strut travel per wheel travel",
        required=False,
        parameter="MR",
        meaning="motion ratio: strut travel per unit wheel travel",
        unit="1",
    ),
    Field(
        "unit",
        None,
        parameter="b",
        meaning="inertance at the strut (rotary harvester: J n^2)",
        unit="kg",
        place="strut",
        attribute="inertance",
    ),
    # Stops: all three or none; without them no stop force (k_s = 0) behind a nominal 1 m.
    Field(
        "unit",
        "jounce_travel",
        POSITIVE,
        "m, bump-stop clearance from static",
        required=False,
        parameter="s_j",
        meaning="jounce (bump-stop) clearance from the static position, at the wheel",
        unit="m",
        place="wheel",
        absent=1.0,
    ),
    Field(
        "unit",
        "rebound_travel",
        POSITIVE,
        "m, rebound-stop clearance from static",
        required=False,
        parameter="s_r",
        meaning="rebound-stop clearance from the static position, at the wheel",
        unit="m",
        place="wheel",
        absent=1.0,
    ),
    Field(
        "unit",
        "stop_stiffness",
        POSITIVE,
        "N/m, at the wheel",
        required=False,
        parameter="k_s",
        meaning="bump/rebound stop stiffness at the wheel (0: no stops)",
        unit="N/m",
        place="wheel",
        absent=0.0,
    ),
    # Not a model parameter: the tire envelope shapes the road input (roads.envelope).
    Field("unit", "tire_radius", POSITIVE, "m, rigid ring of --tire envelope", required=False),
    # --- harvester (electrical form; RL circuit and rectifier) --------------------------------
    # Without a harvester a unit has no force constant and a nominal 1 ohm load, so that the
    # (zero) current stays defined.
    Field("harvester", "flux_length", POSITIVE, "B*l, T m = N/A", required=False),
    Field("harvester", "torque_constant", POSITIVE, "k_tau, N m/A", required=False),
    Field("harvester", "transmission_ratio", POSITIVE, "n, rad per m of strut travel", False),
    Field("harvester", "rotor_inertia", NON_NEGATIVE, "J, kg m^2", required=False),
    Field(
        "harvester",
        None,
        parameter="Bl",
        meaning="force constant at the strut (B l, or k_tau n)",
        unit="N/A",
        place="strut",
        attribute="force_constant",
        absent=0.0,
    ),
    Field(
        "harvester",
        "coil_resistance",
        NON_NEGATIVE,
        "r, ohm",
        parameter="r",
        meaning="coil resistance",
        unit="ohm",
        absent=0.0,
    ),
    Field(
        "harvester",
        "load_resistance",
        POSITIVE,
        "R, ohm",
        parameter="R",
        meaning="load resistance",
        unit="ohm",
        absent=1.0,
    ),
    Field(
        "harvester",
        "inductance",
        POSITIVE,
        "L, H",
        required=False,
        parameter="L",
        meaning="coil inductance",
        unit="H",
        absent=0.0,
    ),
    Field(
        "harvester",
        "diode_drop",
        NON_NEGATIVE,
        "V_d, V per diode",
        required=False,
        parameter="V_d",
        meaning="rectifier diode forward drop (two diodes in the path)",
        unit="V",
        absent=0.0,
    ),
    Field(
        "harvester",
        "battery_voltage",
        NON_NEGATIVE,
        "V_b, V",
        required=False,
        parameter="V_b",
        meaning="battery voltage behind the rectifier",
        unit="V",
        absent=0.0,
    ),
    # --- [electronics]: converter and store (post-processing of a run; no model parameters) ---
    Field("electronics", "converter_quiescent_power", NON_NEGATIVE, "W per unit, always drawn"),
    Field("electronics", "converter_series_resistance", NON_NEGATIVE, "r_s, ohm, i^2 r_s loss"),
    Field("electronics", "controller_power", NON_NEGATIVE, "W per unit, drawn from storage"),
    Field("battery", "voltage", POSITIVE, "V, open-circuit voltage"),
    Field("battery", "internal_resistance", NON_NEGATIVE, "ohm"),
    Field("battery", "capacity_wh", POSITIVE, "W h"),
    Field("battery", "initial_soc", NON_NEGATIVE, "state of charge at t = 0, 0..1"),
    Field("supercapacitor", "capacitance", POSITIVE, "F"),
    Field("supercapacitor", "esr", NON_NEGATIVE, "ohm, equivalent series resistance"),
    Field("supercapacitor", "initial_voltage", POSITIVE, "V at t = 0"),
    Field("supercapacitor", "max_voltage", POSITIVE, "V, rated (energy beyond is curtailed)"),
    # --- anti-roll bars between unit pairs i < j: potential k (s_i - s_j)^2 / 2 ----------------
    Field(
        "anti_roll_bar",
        "stiffness",
        POSITIVE,
        "N/m, at the wheels",
        parameter="k_bar",
        meaning="anti-roll bar stiffness, at the wheels, between units",
        unit="N/m",
        place="wheel",
    ),
)
"""Every number of a vehicle, in the order of the model's parameter vectors."""


def table_fields(table: str) -> tuple[Field, ...]:
    """The rows of one table ("body", "unit", "harvester", "anti_roll_bar", "model")."""
    return tuple(f for f in FIELDS if f.table == table)


def file_fields(table: str) -> tuple[Field, ...]:
    """The rows of ``table`` that a vehicle file gives (those with a key)."""
    return tuple(f for f in table_fields(table) if f.key is not None)


def parameter_fields(*tables: str) -> tuple[Field, ...]:
    """The rows of ``tables`` that are model parameters, in table order."""
    return tuple(f for f in FIELDS if f.table in tables and f.parameter is not None)


def field_parameter(table: str) -> dict[str, str]:
    """Vehicle-file key -> model parameter base name, for the keys of ``table``."""
    return {f.key: f.parameter for f in parameter_fields(table) if f.key is not None}

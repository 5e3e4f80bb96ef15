"""The outputs a sweep can ask for, and the result columns each one fills.

An output name in ``[outputs] metrics`` stands for one or more columns: a per-unit quantity
gives one column per unit (``<name>_u1`` ... ``<name>_uN``) and ``<name>_max``, the largest
over the units (a scalar objective for Pareto fronts). Units are SI as the names say;
roll and pitch accelerations are in rad/s^2.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Output:
    """One sweep output: ``kind`` says how many columns (scalar, per_unit, body, modes)."""

    name: str
    kind: str
    description: str

    def columns(self, n_units: int) -> tuple[str, ...]:
        if self.kind == "scalar":
            return (self.name,)
        if self.kind == "per_unit":
            return (*(f"{self.name}_u{i}" for i in range(1, n_units + 1)), f"{self.name}_max")
        if self.kind == "body":
            return tuple(BODY_ACCELERATION_COLUMNS)
        if self.kind == "modes":
            return tuple(f"natural_frequency_{i}_hz" for i in range(1, n_units + 4))
        if self.kind == "lqr":
            return LQR_COLUMNS
        raise AssertionError(self.kind)


BODY_ACCELERATION_COLUMNS = (
    "rms_heave_acceleration_m_s2",
    "rms_roll_acceleration_rad_s2",
    "rms_pitch_acceleration_rad_s2",
)

LQR_COLUMNS = (
    "lqr_rms_weighted_acceleration_m_s2",
    "lqr_rms_suspension_travel_m_max",
    "lqr_rms_tire_load_n_max",
    "lqr_actuator_power_total_w",
    "lqr_actuator_supplied_power_total_w",
)
"""The LQR active suspension of the same design on the same road
(``regen_suspension.ride_control.active``):
comfort, working space and road holding, net mean actuator power and the mean power it must
supply if nothing is recovered [W]."""

OUTPUTS: dict[str, Output] = {
    o.name: o
    for o in (
        Output("natural_frequencies_hz", "modes", "undamped natural frequencies, ascending"),
        Output("harvested_power_total_w", "scalar", "mean power collected in the loads, W"),
        Output("harvested_power_w", "per_unit", "mean power collected per unit, W"),
        Output("harvester_dissipation_w", "per_unit", "mean harvester dissipation per unit, W"),
        Output(
            "rms_weighted_acceleration_m_s2",
            "scalar",
            "ISO 2631-1 Wk-weighted RMS heave acceleration at the mass centre, m/s^2",
        ),
        Output("rms_body_acceleration_m_s2", "body", "RMS heave (m/s^2), roll, pitch (rad/s^2)"),
        Output("rms_suspension_travel_m", "per_unit", "RMS suspension deflection per unit, m"),
        Output("rms_tire_load_n", "per_unit", "RMS dynamic tire load per unit, N"),
        Output(
            "lqr_comparison",
            "lqr",
            "LQR actuators in place of the harvesters (springs stay), same road (slow: ms each)",
        ),
    )
}
"""Every output name a sweep spec may list, in a fixed order (the column order)."""

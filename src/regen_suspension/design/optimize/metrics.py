"""Objective and constraint names: ``random-road --json`` keys, and their CasADi expressions.

A name is a key of the ``random-road --json`` object: a scalar (``harvested_power_total_w``),
a per-unit entry written ``key[i]`` (1-based, e.g. ``rms_suspension_travel_m[3]``) or an entry
of a table written ``key.field`` (``rms_body_acceleration_m_s2.heave``). :meth:`Metric.value`
reads it from a ``random_road_response(...).as_dict()`` and :meth:`Metric.expression` builds
the same quantity from a :class:`~.covariance.SymbolicCovariance`, following
``random_road.random_road_response``, ``ride_metrics`` and ``road_power_metrics`` (damper
harvesters).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import casadi as ca

from ...errors import InputError
from ...random_road import PER_UNIT_RMS, WEIGHTED
from .covariance import parameter_index

SCALARS = ("harvested_power_total_w", "rms_weighted_acceleration_m_s2")
PER_UNIT = (
    "harvested_power_w",
    "harvester_dissipation_w",
    "input_power_w",
    "tire_dissipation_w",
    "lift_off_probability",
    *PER_UNIT_RMS,
)
TABLES = {
    "rms_body_acceleration_m_s2": ("heave", "roll", "pitch"),
    "rms_weighted_rotational_acceleration_rad_s2": ("roll", "pitch"),
}
_NAME = re.compile(r"^([a-z0-9_]+)(?:\[(\d+)\]|\.([a-z]+))?$")


@dataclass(frozen=True)
class Metric:
    """A random-road quantity: ``key``, with ``unit`` (0-based) or ``field`` where it has one."""

    key: str
    unit: int | None = None
    field: str | None = None

    @property
    def name(self) -> str:
        if self.unit is not None:
            return f"{self.key}[{self.unit + 1}]"
        return f"{self.key}.{self.field}" if self.field else self.key

    def value(self, result: dict) -> float:
        """The value in a ``random-road`` result dict (``RandomRoadResult.as_dict()``)."""
        v = result[self.key]
        if self.unit is not None:
            value = v[self.unit]  # None: unbounded (lift_off_probability on such a road)
            return math.inf if value is None else float(value)
        return float(v[self.field]) if self.field else float(v)

    @property
    def weightings(self) -> tuple[tuple[str, str], ...]:
        """The (output, weighting) filters the quantity needs in series."""
        if self.key == "rms_weighted_acceleration_m_s2":
            return (("heave_acc", "Wk"),)
        if self.key == "rms_weighted_rotational_acceleration_rad_s2":
            return ((f"{self.field}_acc", "We"),)
        return ()

    def expression(self, cov, model, p, load_share) -> ca.MX:
        """The quantity [SI] as an expression of the MX parameter vector p (see module doc).

        load_share: per-unit R/(R + r) (numbers or expressions of the design).
        """
        key, u = self.key, self.unit
        if key == "harvested_power_total_w":
            return sum(
                Metric("harvested_power_w", i).expression(cov, model, p, load_share)
                for i in range(model.n_units)
            )
        if key in ("harvested_power_w", "harvester_dissipation_w"):
            # MR^2 C: the harvester's damping acts on the strut velocity MR s'.
            C = p[parameter_index(model, f"C_{u + 1}")]
            power = C * p[parameter_index(model, f"MR_{u + 1}")] ** 2
            power = power * cov.variance(f"travel_rate_{u + 1}")
            return load_share[u] * power if key == "harvested_power_w" else power
        if key == "input_power_w":
            # E[hdot F] with F the tire force; for c = 0 on a white road k E[z' (h - z)]
            # (random_road.road_power_metrics; boundedness is checked numerically).
            if model.vehicle.units[u].tire_damping == 0.0:
                k = cov.k_tire[u]
                rate = f"{model.dofs[3 + u]}_rate"
                return k * cov.covariance(rate, f"tire_deflection_{u + 1}")
            return cov.covariance(f"hdot_{u + 1}", f"tire_load_total_{u + 1}")
        if key == "tire_dissipation_w":
            rate = f"{model.dofs[3 + u]}_rate"
            return cov.c_tire[u] * cov.variance({f"hdot_{u + 1}": 1.0, rate: -1.0})
        if key == "lift_off_probability":
            # P(dynamic load < -static load) = Phi(-F_static / sigma); the static load from
            # K(p) q_static = weight(p), so stiffness variables move it too.
            load = model.function("static_load")(p=p)
            q_static = ca.solve(load["K"], load["gravity_force"])
            static = -p[parameter_index(model, f"k_{u + 1}")] * q_static[3 + u]
            sigma = ca.sqrt(cov.variance(f"{PER_UNIT_RMS['rms_tire_load_n']}_{u + 1}"))
            return 0.5 * (1.0 - ca.erf(static / (sigma * ca.sqrt(2.0))))
        if key == "rms_weighted_acceleration_m_s2":
            return ca.sqrt(cov.variance("heave_acc_Wk"))
        if key == "rms_weighted_rotational_acceleration_rad_s2":
            return ca.sqrt(cov.variance(f"{self.field}_acc_We"))
        if key == "rms_body_acceleration_m_s2":
            return ca.sqrt(cov.variance(f"{self.field}_acc"))
        return ca.sqrt(cov.variance(f"{PER_UNIT_RMS[key]}_{u + 1}"))


def parse_metric(text: object, n_units: int) -> Metric:
    """A Metric from its name; raises ValueError with the accepted forms."""
    match = _NAME.match(text) if isinstance(text, str) else None
    if match is None:
        raise InputError(f"{text!r} is not a random-road key (key, key[i] or key.field)")
    key, index, field = match.groups()
    if key in SCALARS and index is None and field is None:
        return Metric(key)
    if key in PER_UNIT:
        if index is None or not 1 <= int(index) <= n_units:
            raise InputError(f'"{key}" is per unit: write "{key}[i]" with i in 1..{n_units}')
        return Metric(key, unit=int(index) - 1)
    if key in TABLES:
        if field not in TABLES[key]:
            fields = ", ".join(f'"{key}.{f}"' for f in TABLES[key])
            raise InputError(f'"{key}" is a table: write one of {fields}')
        return Metric(key, field=field)
    if key in SCALARS:
        raise InputError(f'"{key}" is a scalar: write it without [i] or .field')
    known = ", ".join([*SCALARS, *(f"{k}[i]" for k in PER_UNIT), *(f"{k}.*" for k in TABLES)])
    raise InputError(f'unknown random-road key "{key}" (one of {known})')


def weightings_for(metrics) -> tuple[tuple[str, str], ...]:
    """The filters the metrics need, in ``random_road.WEIGHTED`` order."""
    wanted = {w for m in metrics for w in m.weightings}
    return tuple(w for w in WEIGHTED if w in wanted)


def sweep_column(metric: Metric) -> str | None:
    """The sweep result column holding ``metric`` (``sweep.metrics``), or None if none does."""
    if metric.unit is not None:
        return f"{metric.key}_u{metric.unit + 1}"
    if metric.key == "rms_body_acceleration_m_s2":
        return f"rms_{metric.field}_acceleration_" + (
            "m_s2" if metric.field == "heave" else "rad_s2"
        )
    return metric.key if metric.field is None else None

"""Sampled parameter values -> the numbers of each design, as arrays over designs.

Building a Vehicle per design costs about 0.1 ms in Python, more than the analysis itself,
so a block of designs is held as arrays in the generated parameter ordering
(``model.parameter_vector``): p of shape (n_designs, len(PARAMETERS)), plus per-unit load shares,
electrical harvester fields, speed and road class. ``DesignBatch.vehicle(i)`` rebuilds one
design's Vehicle for analyses that need it.

Rules (docs/sweeps.md): an absolute parameter sets every unit it names to the value; a
relative one multiplies each unit's base value. On a unit with an electrical harvester,
harvester damping C = Bl^2 / (R + r) (Bl = B l, or k_tau n for a rotary harvester), its
inertance J n^2 and load share R / (R + r) follow from the electrical fields; sweeping its
harvester_damping instead scales B l or k_tau by sqrt(C / C_base) (the load share is kept, as
``Vehicle.with_damping_scale`` does).
"""

from __future__ import annotations

import numpy as np

from ...model import parameter_layout, parameter_vector
from ...model.batch import (
    HARVESTER_FIELDS,
    DesignBatch,
    body_column,
    harvester_fields,
    unit_column,
)
from .spec import BODY_TARGETS, UNIT_TARGETS, SweepSpec


def _field(name: str) -> int:
    return HARVESTER_FIELDS.index(name)


def design_batch(spec: SweepSpec, columns: dict[str, np.ndarray]) -> DesignBatch:
    """The designs whose parameter values are ``columns`` (from ``sampling.design_columns``)."""
    base = spec.base_vehicle
    N = base.n_units
    layout = parameter_layout(N)
    n = len(next(iter(columns.values())))
    p = np.tile(parameter_vector(base), (n, 1))

    electrical = np.tile(harvester_fields(base), (n, 1, 1))
    has_harvester = np.array([u.harvester is not None for u in base.units])
    rotary = np.array([u.harvester is not None and u.harvester.rotary for u in base.units])
    speed = np.full(n, np.nan if spec.road.speed is None else spec.road.speed)
    road_class = np.full(n, spec.road.road_class or "", dtype=object)
    damping_scale: dict[int, np.ndarray] = {}  # unit -> C / C_base, for electrical units

    for param in spec.parameters:
        value = np.asarray(columns[param.name])
        if param.target == "road_class":
            road_class = value.astype(object)
            continue
        if param.target == "speed":
            speed = value * spec.road.speed if param.relative else value.astype(float)
            continue
        if param.target in BODY_TARGETS:
            col = body_column(N, param.target)
            p[:, col] = value * p[:, col] if param.relative else value
            continue
        for j in param.units:
            if param.target in UNIT_TARGETS:
                col = unit_column(N, j, param.target)
                base_value = p[:, col].copy()
                p[:, col] = value * base_value if param.relative else value
                if param.target == "harvester_damping" and has_harvester[j]:
                    damping_scale[j] = p[:, col] / base_value
            else:
                k = _field(param.target)
                base_value = electrical[:, j, k]
                electrical[:, j, k] = value * base_value if param.relative else value

    # A swept damping of an electrical unit scales its force constant by sqrt(C / C_base).
    for j, scale in damping_scale.items():
        k = _field("torque_constant" if rotary[j] else "flux_length")
        electrical[:, j, k] *= np.sqrt(scale)
    field = {f: electrical[..., _field(f)] for f in HARVESTER_FIELDS}
    force = np.where(
        rotary, field["torque_constant"] * field["transmission_ratio"], field["flux_length"]
    )
    r, R = field["coil_resistance"], field["load_resistance"]
    load_share = np.where(has_harvester, R / (R + r), 1.0)
    for j in np.flatnonzero(has_harvester):
        # The same expressions as Harvester.damping / .inertance, so unswept units are unchanged.
        p[:, layout.column("C", j)] = force[:, j] ** 2 / (R[:, j] + r[:, j])
        if rotary[j]:
            ratio = field["transmission_ratio"][:, j]
            p[:, layout.column("b", j)] = field["rotor_inertia"][:, j] * ratio**2
    return DesignBatch(base, p, load_share, electrical, speed, road_class)

"""Sampled parameter values -> the numbers of each design, as arrays over designs.

Building a Vehicle per design costs about 0.1 ms in Python, more than the analysis itself,
so a block of designs is held as arrays in the generated parameter ordering
(``model.parameter_vector``): p of shape (n_designs, len(PARAMETERS)), plus per-unit load shares,
electrical harvester fields, speed and road class. ``DesignBatch.vehicle(i)`` rebuilds one
design's Vehicle for analyses that need it.

Rules (docs/sweeps.md): an absolute parameter sets every unit it names to the value; a
relative one multiplies each unit's base value. On a unit with an electrical harvester,
its harvester damping, inertance and load share follow from the electrical fields by the one
harvester mapping (``vehicle.harvester.strut_elements``, for every kind); sweeping its
harvester_damping instead scales the kind's force field (B l, or k_tau) by sqrt(C / C_base)
(the load share is kept, as ``Vehicle.with_damping_scale`` does).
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
from ...vehicle.harvester import strut_elements
from ..spec_fields import BODY_TARGETS, UNIT_TARGETS
from .spec import SweepSpec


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
                if param.target == "harvester_damping" and base.units[j].harvester is not None:
                    damping_scale[j] = p[:, col] / base_value
            else:
                k = _field(param.target)
                base_value = electrical[:, j, k]
                electrical[:, j, k] = value * base_value if param.relative else value

    load_share = np.ones((n, N))
    for j, unit in enumerate(base.units):
        if unit.harvester is None:
            continue
        kind = unit.harvester.kind
        if j in damping_scale:  # scale the force constant by sqrt(C / C_base), keep the share
            electrical[:, j, _field(kind.force_key)] *= np.sqrt(damping_scale[j])
        fields = {f: electrical[:, j, k] for k, f in enumerate(HARVESTER_FIELDS)}
        strut = strut_elements(kind, fields)
        p[:, layout.column("C", j)] = strut.damping
        p[:, layout.column("b", j)] = strut.inertance
        load_share[:, j] = strut.load_share
    return DesignBatch(base, p, load_share, electrical, speed, road_class)

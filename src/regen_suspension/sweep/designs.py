"""Sampled parameter values -> the numbers of each design, as arrays over designs.

Building a Vehicle per design costs about 0.1 ms in Python, more than the analysis itself,
so a block of designs is held as arrays in the generated parameter ordering
(``model.parameter_vector``): p of shape (n_designs, 3 + 7 N), plus per-unit load shares,
electrical harvester fields, speed and road class. ``DesignBatch.vehicle(i)`` rebuilds one
design's Vehicle for analyses that need it.

Rules (docs/sweeps.md): an absolute parameter sets every unit it names to the value; a
relative one multiplies each unit's base value. On a unit with an electrical harvester,
harvester damping C = (B l)^2 / (R + r) and load share R / (R + r) follow from the
electrical fields; sweeping its harvester_damping instead scales B l by sqrt(C / C_base)
(the load share is kept, as ``Vehicle.with_damping_scale`` does).
"""

from __future__ import annotations

import numpy as np

from ..batch import HARVESTER_FIELDS, DesignBatch, unit_column
from ..model import parameter_vector
from .spec import BODY_TARGETS, UNIT_TARGETS, SweepSpec

_BODY_COLUMN = {"mass": 0, "roll_inertia": 1, "pitch_inertia": 2}


def design_batch(spec: SweepSpec, columns: dict[str, np.ndarray]) -> DesignBatch:
    """The designs whose parameter values are ``columns`` (from ``sampling.design_columns``)."""
    base = spec.base_vehicle
    n = len(next(iter(columns.values())))
    p = np.tile(parameter_vector(base), (n, 1))
    electrical = np.tile(
        np.array(
            [
                [np.nan] * 3
                if u.harvester is None
                else [getattr(u.harvester, f) for f in HARVESTER_FIELDS]
                for u in base.units
            ]
        ),
        (n, 1, 1),
    )
    has_harvester = np.array([u.harvester is not None for u in base.units])
    speed = np.full(n, np.nan if spec.road.speed is None else spec.road.speed)
    road_class = np.full(n, spec.road.road_class or "", dtype=object)
    electrical_swept = np.zeros(base.n_units, dtype=bool)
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
            col = _BODY_COLUMN[param.target]
            p[:, col] = value * p[:, col] if param.relative else value
            continue
        for j in param.units:
            if param.target in UNIT_TARGETS:
                col = unit_column(j, param.target)
                base_value = p[:, col].copy()
                p[:, col] = value * base_value if param.relative else value
                if param.target == "harvester_damping" and has_harvester[j]:
                    damping_scale[j] = p[:, col] / base_value
            else:
                k = HARVESTER_FIELDS.index(param.target)
                base_value = electrical[:, j, k]
                electrical[:, j, k] = value * base_value if param.relative else value
                electrical_swept[j] = True

    for j, scale in damping_scale.items():
        electrical[:, j, 0] *= np.sqrt(scale)
    flux, r, R = (electrical[..., k] for k in range(3))
    load_share = np.where(has_harvester, R / (R + r), 1.0)
    for j in np.flatnonzero(electrical_swept):
        p[:, unit_column(j, "harvester_damping")] = flux[:, j] ** 2 / (R[:, j] + r[:, j])
    return DesignBatch(base, p, load_share, electrical, speed, road_class)

"""The LQR comparison for each design of a batch, by :mod:`regen_suspension.ride_control.active`.

Each design's harvesters are replaced by LQR-controlled force actuators (springs, tires and
masses stay; ``active.design_lqr`` with the spec's weights) and the closed loop is put on the
design's road (``random_road.output_covariance``). This is per design (a Riccati and a
Lyapunov solution, a few ms); designs that differ only in harvester damping share the active
vehicle, so their result is computed once.
"""

from __future__ import annotations

import numpy as np

from ...model import VehicleModel
from ...model.batch import DesignBatch, unit_column
from ...random_road import RoadOptions, RoadSpec, output_covariance, ride_metrics, road_system
from ...ride_control.active import LqrWeights, actuator_power, design_lqr
from .metrics import LQR_COLUMNS


def _active_key(batch: DesignBatch, i: int) -> tuple:
    """Everything the active design and its road depend on (not the harvester damping)."""
    N = batch.base.n_units
    damping = [unit_column(N, j, "harvester_damping") for j in range(N)]
    p = np.delete(batch.p[i], damping)
    return (tuple(p.tolist()), str(batch.road_class[i]), float(batch.speed[i]))


def lqr_metrics(
    batch: DesignBatch, options: RoadOptions, weights: LqrWeights
) -> dict[str, np.ndarray]:
    """Column of LQR_COLUMNS -> values (n,) for the designs of ``batch``."""
    N = batch.base.n_units
    results: dict[tuple, tuple[float, ...]] = {}
    rows = []
    for i in range(len(batch)):
        key = _active_key(batch, i)
        if key not in results:
            model = VehicleModel(batch.vehicle(i))
            spec = RoadSpec.on(options, batch.road_class[i], batch.speed[i])
            design = design_lqr(model, weights)
            cov = output_covariance(design.closed_loop, road_system(model, spec))
            ride = ride_metrics(cov, N)
            power = actuator_power(cov, N)
            results[key] = (
                ride["rms_weighted_acceleration_m_s2"],
                max(ride["rms_suspension_travel_m"]),
                max(ride["rms_tire_load_n"]),
                power["actuator_power_total_w"],
                power["actuator_supplied_power_total_w"],
            )
        rows.append(results[key])
    values = np.array(rows, dtype=float).reshape(len(batch), len(LQR_COLUMNS))
    return dict(zip(LQR_COLUMNS, values.T, strict=True))

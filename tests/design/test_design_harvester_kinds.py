"""Sweeps and the optimiser on every harvester kind: the designs they build (parameter vector,
load shares, electrical fields) are those of the harvester mapping on the rebuilt vehicle, and
a sweep's random-road rows equal the per-vehicle reference."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from conftest import harvester_kind_vehicle

from regen_suspension.design.optimize.solve import design_parameters
from regen_suspension.design.optimize.spec import parse_spec as parse_optimize_spec
from regen_suspension.design.sweep.designs import design_batch
from regen_suspension.design.sweep.evaluate import road_options
from regen_suspension.design.sweep.sampling import design_columns
from regen_suspension.design.sweep.spec import parse_spec as parse_sweep_spec
from regen_suspension.model import VehicleModel, parameter_vector
from regen_suspension.random_road import RoadSpec, random_road_response
from regen_suspension.random_road.batch import random_road_metrics
from regen_suspension.vehicle import vehicle_to_toml

# Per kind: the base vehicle and the electrical field swept besides the harvester damping.
KINDS = {
    "damper": (None, None),
    "electrical": ("electrical", "flux_length"),
    "inductance": ("inductance", "load_resistance"),
    "rotary": ("rotary", "torque_constant"),
}


def _spec_data(base_file, field, road):
    params = [
        {"name": "c_front", "target": "harvester_damping", "axle": "front", "scale": [0.5, 1.5]}
    ]
    if field is not None:
        params.append({"name": "e_rear", "target": field, "axle": "rear", "scale": [0.7, 1.3]})
    return {
        "base_vehicle": str(base_file),
        "sampling": {"method": "lhs", "samples": 5, "seed": 3},
        "parameter": params,
        "road": road,
        "outputs": {"metrics": ["harvested_power_total_w"]},
    }


@pytest.mark.parametrize("kind", list(KINDS))
def test_sweep_designs_follow_the_harvester_mapping(kind, tmp_path):
    base = harvester_kind_vehicle(kind)
    path = tmp_path / "base.toml"
    path.write_text(vehicle_to_toml(base))
    road = {
        "road_class": "C",
        "speed": 20.0,
        "tracks": "independent",
        "wheelbase_delay": False,
        "band": [0.011, 2.83],
    }
    spec = parse_sweep_spec(_spec_data(path, KINDS[kind][1], road), str(tmp_path / "s.toml"))
    batch = design_batch(spec, design_columns(spec, range(5)))
    for i in range(len(batch)):
        v = batch.vehicle(i)
        np.testing.assert_allclose(batch.p[i], parameter_vector(v), rtol=1e-14, atol=0.0)
        np.testing.assert_allclose(batch.load_share[i], [u.load_share for u in v.units], rtol=1e-14)
    assert len({batch.vehicle(i).units[0].harvester_damping for i in range(5)}) == 5
    got = random_road_metrics(batch, road_options(spec))
    for i in range(len(batch)):
        ref = random_road_response(
            VehicleModel(batch.vehicle(i)),
            RoadSpec.on(road_options(spec), batch.road_class[i], batch.speed[i]),
        ).as_dict()
        assert got["harvested_power_total_w"][i] == pytest.approx(
            ref["harvested_power_total_w"], rel=1e-9
        )


@pytest.mark.parametrize("kind", ["damper", "electrical", "rotary"])
def test_optimiser_parameters_equal_the_sweep_designs(kind, tmp_path):
    """design_parameters (CasADi) and design_batch (NumPy) map a design the same way."""
    base = harvester_kind_vehicle(kind)
    path = tmp_path / "base.toml"
    path.write_text(vehicle_to_toml(base))
    variables = [
        {"name": "c_front", "target": "harvester_damping", "axle": "front", "scale": [0.5, 1.5]}
    ]
    if KINDS[kind][1] is not None:
        variables.append(
            {"name": "e_rear", "target": KINDS[kind][1], "axle": "rear", "scale": [0.7, 1.3]}
        )
    data = {
        "base_vehicle": str(path),
        "variable": variables,
        "road": {"road_class": "C", "speed": 20.0},
        "objective": {"maximize": "harvested_power_total_w"},
    }
    spec = parse_optimize_spec(data, str(tmp_path / "o.toml"))
    model = VehicleModel(spec.base_vehicle)
    d = ca.MX.sym("d", len(variables))
    p, share = design_parameters(spec, model, d)
    f = ca.Function("f", [d], [p, ca.vertcat(*share)])
    values = [1.3, 0.8][: len(variables)]
    p_opt, share_opt = (np.asarray(x).ravel() for x in f(values))
    columns = {v["name"]: np.array([x]) for v, x in zip(variables, values, strict=True)}
    batch = design_batch(spec.sweep_spec(2, ()), columns)
    np.testing.assert_allclose(p_opt, batch.p[0], rtol=1e-14, atol=0.0)
    np.testing.assert_allclose(share_opt, batch.load_share[0], rtol=1e-14)

"""Batched random-road metrics for every harvester kind a vehicle file accepts: damper,
electrical, electrical with inductance (RL circuit) and rotary, each equal to the per-vehicle
``random-road`` reference (``random_road_response``, what the CLI prints)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import HARVESTER_KINDS, harvester_kind_vehicle

from regen_suspension.model import VehicleModel
from regen_suspension.random_road import RoadSpec, random_road_response
from regen_suspension.random_road.batch import batch_random_road
from regen_suspension.vehicle import paper_vehicle

RTOL = 1e-9


def _reference(vehicle, spec) -> dict:
    ref = random_road_response(VehicleModel(vehicle), spec).as_dict()
    acc = ref["rms_body_acceleration_m_s2"]
    return {**ref, "rms_body_acceleration_m_s2": [acc[d] for d in ("heave", "roll", "pitch")]}


ROADS = {
    # The defaults (coherent tracks, wheelbase delay), as the CLI: the per-design path.
    "defaults": RoadSpec("C", 20.0),
    # The modal fast path: no delay, band-limited (travel and tire load bounded).
    "independent-band": RoadSpec(
        "C", 20.0, tracks="independent", wheelbase_delay=False, band=(0.011, 2.83)
    ),
    # White road velocity: unbounded quantities must be inf in both (the rotary harvester's
    # inertance feeds the tire damping's white force through to the body accelerations).
    "independent-white": RoadSpec("D", 25.0, tracks="independent", wheelbase_delay=False),
}


@pytest.mark.parametrize("road", list(ROADS))
@pytest.mark.parametrize("kind", HARVESTER_KINDS)
def test_batched_random_road_equals_the_per_vehicle_reference(kind, road):
    base = harvester_kind_vehicle(kind)
    vehicles = [base, base.with_damping_scale(0.6), base.with_damping_scale(1.5)]
    spec = ROADS[road]
    got = batch_random_road(vehicles, spec)
    for i, v in enumerate(vehicles):
        ref = _reference(v, spec)
        for key, value in got.items():
            expect = np.asarray(ref[key], dtype=float)
            assert np.array_equal(np.isinf(value[i]), np.isinf(expect)), (key, value[i], expect)
            finite = np.isfinite(expect)
            np.testing.assert_allclose(value[i][finite], expect[finite], rtol=RTOL, err_msg=key)


def test_rotary_white_road_body_accelerations_are_unbounded():
    """The reason the fast path needs the road-velocity feedthrough: J n^2 couples body and
    wheel, so the tire damping's white force reaches the body accelerations."""
    rotary = harvester_kind_vehicle("rotary")
    got = batch_random_road([rotary, rotary], ROADS["independent-white"])
    assert np.all(np.isinf(got["rms_body_acceleration_m_s2"]))
    assert np.all(np.isfinite(got["rms_weighted_acceleration_m_s2"]))  # Wk is strictly proper


def test_mixed_harvester_kinds_are_refused():
    with pytest.raises(ValueError, match="same harvester kind"):
        batch_random_road(
            [paper_vehicle(), harvester_kind_vehicle("electrical")], RoadSpec("C", 20.0)
        )

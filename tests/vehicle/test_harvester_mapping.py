"""The one harvester mapping (vehicle/harvester.py): closed forms of Eqs. 17-18, the same
numbers on floats, NumPy arrays and CasADi symbols, and the kind of a harvester."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from regen_suspension.vehicle import Harvester
from regen_suspension.vehicle.harvester import KINDS, kind_of, strut_elements

ROTARY = {
    "torque_constant": 0.1407,
    "transmission_ratio": 2 * np.pi / 0.010,  # ball screw of 10 mm lead
    "rotor_inertia": 5.0e-5,
    "coil_resistance": 0.5,
    "load_resistance": 1.5,
}


def test_rotary_closed_forms():
    s = strut_elements("rotary", ROTARY)
    bl = 0.1407 * 2 * np.pi / 0.010
    assert s.force_constant == pytest.approx(bl, rel=1e-15)
    assert s.damping == pytest.approx(bl**2 / 2.0, rel=1e-15)  # (k_t n)^2 / (R + r)
    assert s.inertance == pytest.approx(5.0e-5 * (2 * np.pi / 0.010) ** 2, rel=1e-15)
    assert s.load_share == 0.75
    assert s.damping == pytest.approx(3907.67, abs=0.01)  # examples/rotary_sedan.toml's strut


def test_linear_closed_forms():
    s = strut_elements(
        "linear", {"flux_length": 60.0, "coil_resistance": 4.0, "load_resistance": 8.0}
    )
    assert (s.force_constant, s.damping, s.inertance, s.load_share) == (60.0, 300.0, 0.0, 8 / 12)


def test_floats_arrays_and_casadi_symbols_agree():
    scales = np.array([0.5, 1.0, 2.0])
    arrays = {**ROTARY, "torque_constant": ROTARY["torque_constant"] * scales}
    batched = strut_elements("rotary", arrays)
    k = ca.SX.sym("k")
    symbolic = strut_elements("rotary", {**ROTARY, "torque_constant": k})
    f = ca.Function("f", [k], [symbolic.damping, symbolic.inertance, symbolic.load_share])
    for i, scale in enumerate(scales):
        single = strut_elements("rotary", {**ROTARY, "torque_constant": 0.1407 * scale})
        assert batched.damping[i] == single.damping
        c, b, share = (float(v) for v in f(0.1407 * scale))
        assert c == pytest.approx(single.damping, rel=1e-15)
        assert (b, share) == (pytest.approx(single.inertance, rel=1e-15), single.load_share)


def test_kind_of_a_harvester():
    linear = Harvester(60.0, 4.0, 8.0)
    rotary = Harvester(
        None, 0.5, 1.5, torque_constant=0.14, transmission_ratio=600.0, rotor_inertia=5e-5
    )
    assert linear.kind is KINDS["linear"] and rotary.kind is KINDS["rotary"]
    # A force constant scaled to zero is still given (0.0 == False must not count as absent).
    assert linear.with_force_scale(0.0).kind is KINDS["linear"]
    assert rotary.with_force_scale(0.0).damping == 0.0
    assert rotary.with_force_scale(2.0).damping == pytest.approx(4 * rotary.damping, rel=1e-15)
    assert rotary.with_force_scale(2.0).load_share == rotary.load_share
    with pytest.raises(ValueError, match="kinds"):
        kind_of({"flux_length": None, "torque_constant": 0.1})

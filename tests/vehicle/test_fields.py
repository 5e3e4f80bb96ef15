"""The one field table: parser, runtime layout, derivation symbols and generated code agree."""

import numpy as np

from regen_suspension.model import load_topology, parameter_layout, parameter_vector
from regen_suspension.model.parameters import unit_parameters
from regen_suspension.vehicle import FIELD_RULES, load_vehicle
from regen_suspension.vehicle import file_format as ff
from regen_suspension.vehicle.fields import (
    FIELDS,
    FLAG,
    Field,
    file_fields,
    parameter_fields,
)


def test_generated_layout_follows_the_table():
    module = load_topology(4)
    assert module.UNIT_PARAMETERS == tuple(f.parameter for f in parameter_fields("unit"))
    harvester = tuple(f.parameter for f in parameter_fields("harvester"))
    assert module.CIRCUIT_UNIT_PARAMETERS == harvester
    body = [f.parameter for f in parameter_fields("body", "model")]
    assert list(module.PARAMETERS[: len(body)]) == body
    for f in parameter_fields("unit", "harvester"):
        assert module.PARAMETER_INFO[f"{f.parameter}_2"] == (f"{f.meaning}, unit 2", f.unit)


def test_parser_reads_exactly_the_tables_keys():
    for table in ("body", "unit", "harvester", "anti_roll_bar"):
        keys = [f.key for f in file_fields(table)]
        assert list(FIELD_RULES[table]) == keys
        assert FIELD_RULES[table] == {f.key: f.rule for f in file_fields(table)}
    assert len({(f.table, f.key) for f in FIELDS if f.key}) == sum(1 for f in FIELDS if f.key)


def test_runtime_layout_fills_every_parameter_from_its_attribute(examples_dir):
    vehicle = load_vehicle(examples_dir / "rotary_sedan.toml")
    layout = parameter_layout(vehicle.n_units)
    p = parameter_vector(vehicle)
    for i, unit in enumerate(vehicle.units):
        values = unit_parameters(unit)
        assert list(values) == [f.parameter for f in parameter_fields("unit")]
        for f in parameter_fields("unit"):
            expected = getattr(unit, f.source)
            expected = f.absent if expected is None else expected
            assert p[layout.column(f.parameter, i)] == expected
        assert values["b"] == unit.harvester.inertance > 0.0  # the derived row


def test_a_flag_row_reads_booleans_only():
    """A yes/no field (the motion rectifier to come) is a TOML boolean, refused otherwise."""
    flag = Field("harvester", "motion_rectifier", FLAG, "one way", required=False)
    problems: list[str] = []
    values = ff._numbers({"motion_rectifier": True}, (flag,), "unit 1", problems)
    assert values == {"motion_rectifier": True} and not problems
    ff._numbers({"motion_rectifier": 1}, (flag,), "unit 1", problems)
    assert problems == ['unit 1: key "motion_rectifier": must be true or false, got 1']


def test_absent_values_cover_every_optional_parameter():
    """Optional keys and units without a harvester fall back to the table's value."""
    for f in parameter_fields("unit", "harvester"):
        if f.table == "harvester" or not f.required:
            assert f.absent is not None or f.key in ("harvester_damping", "motion_ratio")
    assert np.isfinite([f.absent for f in FIELDS if f.absent is not None]).all()

"""Runtime model: a vehicle's numbers fed through the generated CasADi functions.

No SymPy work happens here: :mod:`.generated_code` loads the generated module of a topology,
:mod:`.parameters` lays the vehicle's numbers out as the generated code expects them,
:mod:`.vehicle_model` evaluates matrices, state space and energy terms for one vehicle,
:mod:`.batch` for many, and :mod:`.state_space` builds the python-control systems.
"""

from .generated_code import (
    CACHE_ENV,
    TopologyNotGenerated,
    cache_dir,
    generated_function,
    load_topology,
)
from .parameters import (
    BODY_FIELD_PARAMETER,
    STANDARD_GRAVITY,
    UNIT_FIELD_PARAMETER,
    ParameterLayout,
    circuit_vector,
    parameter_layout,
    parameter_vector,
    unit_parameters,
)
from .vehicle_model import Matrices, VehicleModel

__all__ = [
    "BODY_FIELD_PARAMETER",
    "CACHE_ENV",
    "Matrices",
    "ParameterLayout",
    "STANDARD_GRAVITY",
    "TopologyNotGenerated",
    "UNIT_FIELD_PARAMETER",
    "VehicleModel",
    "cache_dir",
    "circuit_vector",
    "generated_function",
    "load_topology",
    "parameter_layout",
    "parameter_vector",
    "unit_parameters",
]

"""Gradient-based design optimisation on random roads (IPOPT through CasADi).

``spec`` parses and validates an optimisation spec, ``metrics`` names the random-road
quantities, ``covariance`` builds their covariances as CasADi expressions of the parameter
vector, ``solve`` runs IPOPT (multi-start, self-checked against ``random_road``) and traces
fronts. See docs/optimize.md.
"""

from .solve import Solution, design_vehicle, optimize, trace_front
from .spec import OptimizeSpec, OptimizeSpecError, load_spec, parse_spec

__all__ = [
    "OptimizeSpec",
    "OptimizeSpecError",
    "Solution",
    "design_vehicle",
    "load_spec",
    "optimize",
    "parse_spec",
    "trace_front",
]

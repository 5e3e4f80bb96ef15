"""Design: load-resistance choice, design-space sweeps and gradient-based optimisation."""

from ..lazy import lazy_exports

# Public name -> defining module (imported on first use: regen_suspension.lazy). The sweep's
# and the optimiser's spec loaders get distinct names here; their own packages say load_spec.
# (optimize() itself is regen_suspension.optimize: here the name is the subpackage.)
_API = {
    "LoadChoice": "load_resistance",
    "matched_load": "load_resistance",
    "optimal_load": "load_resistance",
    "load_sweep_spec": "sweep.spec:load_spec",
    "run_sweep": "sweep.execute",
    "load_optimize_spec": "optimize.spec:load_spec",
    "trace_front": "optimize.solve",
}
__getattr__, __dir__, __all__ = lazy_exports(__name__, _API)

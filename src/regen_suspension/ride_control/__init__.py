"""Ride control: LQR-optimal active suspension and regenerative semi-active control."""

from ..lazy import lazy_exports

# Public name -> defining module (imported on first use: regen_suspension.lazy).
_API = {
    "LqrWeights": "active",
    "LqrDesign": "active",
    "design_lqr": "active",
    "compare_lqr": "active",
    "tradeoff": "active",
    "compare_semi_active": "semi_active",
    "semi_active_law": "semi_active",
    "HarvesterLimits": "semi_active",
    "harvester_limits": "semi_active",
}
__getattr__, __dir__, __all__ = lazy_exports(__name__, _API)

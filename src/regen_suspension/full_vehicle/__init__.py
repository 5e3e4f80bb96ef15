"""The full (nonlinear) vehicle: static equilibrium under gravity, the nonlinear model
(tire lift-off, stops, rectifier) and the validity of the linear model."""

from ..lazy import lazy_exports

# Public name -> defining module (imported on first use: regen_suspension.lazy).
_API = {
    "StaticState": "static",
    "static_state": "static",
    "ImpossibleStaticState": "static",
    "NonlinearResponse": "nonlinear",
    "NonlinearLedger": "nonlinear",
    "simulate_nonlinear": "nonlinear",
    "TimeValidity": "validity",
    "time_validity": "validity",
}
__getattr__, __dir__, __all__ = lazy_exports(__name__, _API)

"""Exports of the model: C source of the generated functions and FMI 3.0 FMUs."""

from ..lazy import lazy_exports

# Public name -> defining module (imported on first use: regen_suspension.lazy).
_API = {
    "export_c": "c_code",
    "export_fmu": "fmu",
    "FmuExportError": "fmu",
}
__getattr__, __dir__, __all__ = lazy_exports(__name__, _API)

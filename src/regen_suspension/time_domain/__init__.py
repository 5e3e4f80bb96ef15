"""Time-domain runs of the linear and the full vehicle on a road, with their ledgers,
validity fields and CSV columns."""

from ..lazy import lazy_exports

# Public name -> defining module (imported on first use: regen_suspension.lazy).
_API = {
    "run_road": "runs",
    "build_road": "runs",
    "TimeRun": "runs",
    "NonlinearRun": "runs",
    "DriveRun": "drive",
    "SpeedProfile": "drive",
}
__getattr__, __dir__, __all__ = lazy_exports(__name__, _API)

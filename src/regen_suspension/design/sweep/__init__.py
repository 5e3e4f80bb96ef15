"""Design-space sweeps: TOML spec -> sampled designs -> chunked evaluation -> Parquet -> Pareto.

``spec`` parses and validates a sweep file, ``sampling`` draws the designs (grid, Latin
hypercube, Sobol), ``evaluate`` computes one chunk of designs, ``execute`` runs the chunks
in-process or on Dask, ``store`` streams finished chunks into a resumable Parquet dataset and
``pareto`` extracts fronts and best designs. See docs/sweeps.md.
"""

from ...lazy import lazy_exports

# Public name -> defining module (imported on first use: regen_suspension.lazy).
_API = {
    "SweepSpec": "spec",
    "SweepSpecError": "spec",
    "load_spec": "spec",
    "parse_spec": "spec",
    "run_sweep": "execute",
    "RunSummary": "execute",
    "read_results": "store",
    "pareto_mask": "pareto",
    "best_designs": "pareto",
}
__getattr__, __dir__, __all__ = lazy_exports(__name__, _API)

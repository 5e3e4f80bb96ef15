"""Design-space sweeps: TOML spec -> sampled designs -> chunked evaluation -> Parquet -> Pareto.

``spec`` parses and validates a sweep file, ``sampling`` draws the designs (grid, Latin
hypercube, Sobol), ``evaluate`` computes one chunk of designs, ``execute`` runs the chunks
in-process or on Dask, ``store`` streams finished chunks into a resumable Parquet dataset and
``pareto`` extracts fronts and best designs. See docs/sweeps.md.
"""

"""regen-suspension: full-vehicle model of electromagnetic energy-harvesting suspensions.

The package follows its pipeline, one subpackage a stage (docs/architecture.md):
geometry (:mod:`.vehicle`) -> derivation (SymPy, :mod:`.derivation`) -> generated CasADi code
(:mod:`.generated`) -> runtime model (:mod:`.model`) -> analyses (:mod:`.linear`,
:mod:`.full_vehicle`, :mod:`.random_road`, :mod:`.time_domain`, :mod:`.ride_control`,
:mod:`.design`, :mod:`.export`) -> reports (:mod:`.figures`, :mod:`.report`) and :mod:`.cli`.

``import regen_suspension as rs`` gives the curated surface listed in ``__all__``. Names are
imported on first use (PEP 562), so ``import regen_suspension`` and the CLI start without
loading CasADi or python-control.

Example
-------
>>> import regen_suspension as rs
>>> model = rs.VehicleModel(rs.paper_vehicle())
>>> rs.natural_modes(model).frequencies_hz[:3].round(3)  # body modes [Hz]
array([1.327, 1.341, 1.568])
"""

from __future__ import annotations

from .lazy import lazy_exports
from .version import __version__

# Public name -> the module that defines it (below this package), ":attribute" where the
# module's own name for it differs.
_API = {
    # geometry: vehicles, their files
    "AntiRollBar": "vehicle",
    "Body": "vehicle",
    "Harvester": "vehicle",
    "Unit": "vehicle",
    "Vehicle": "vehicle",
    "VehicleFileError": "vehicle",
    "load_vehicle": "vehicle",
    "parse_vehicle": "vehicle",
    "paper_vehicle": "vehicle",
    "vehicle_to_toml": "vehicle",
    # runtime model
    "VehicleModel": "model",
    "batch_matrices": "model.batch",
    "vehicle_state_space": "model.state_space",
    # linear analyses
    "natural_modes": "linear.modes",
    "steady_state": "linear.harmonic",
    "simulate": "linear.simulation",
    "compute_spectra": "linear.spectra",
    "time_ledger": "linear.energy",
    # full vehicle
    "static_state": "full_vehicle.static",
    "simulate_nonlinear": "full_vehicle.nonlinear",
    # roads and time-domain runs
    "RoadOptions": "roads.options",
    "RoadSpec": "random_road.spec",
    "build_road": "time_domain.runs",
    "run_road": "time_domain.runs",
    "drive": "time_domain.drive",
    "SpeedProfile": "time_domain.drive",
    "EnvelopedProfile": "roads.envelope",
    # random road
    "random_road_response": "random_road.metrics",
    "batch_random_road": "random_road.batch",
    # control
    "LqrWeights": "ride_control.active",
    "design_lqr": "ride_control.active",
    "compare_lqr": "ride_control.active",
    "compare_semi_active": "ride_control.semi_active",
    # design
    "optimal_load": "design.load_resistance",
    "load_sweep_spec": "design.sweep.spec:load_spec",
    "run_sweep": "design.sweep.execute",
    "load_optimize_spec": "design.optimize.spec:load_spec",
    "optimize": "design.optimize",
    # exports
    "export_c": "export.c_code",
    "export_fmu": "export.fmu",
    # errors
    "InputError": "errors",
    "IllConditionedError": "errors",
}

__getattr__, __dir__, _names = lazy_exports(__name__, _API)
__all__ = ["__version__", *_names]

"""Linear analyses of the vehicle about its static equilibrium: natural modes, harmonic
response, spectra, time-domain simulation and the energy ledger."""

from ..lazy import lazy_exports

# Public name -> defining module (imported on first use: regen_suspension.lazy).
_API = {
    "Modes": "modes",
    "natural_modes": "modes",
    "HarmonicResponse": "harmonic",
    "steady_state": "harmonic",
    "sinusoid": "harmonic",
    "TimeResponse": "simulation",
    "simulate": "simulation",
    "Spectra": "spectra",
    "compute_spectra": "spectra",
    "frequency_grid": "spectra",
    "Ledger": "energy",
    "time_ledger": "energy",
    "HarmonicPowers": "energy",
    "harmonic_powers": "energy",
}
__getattr__, __dir__, __all__ = lazy_exports(__name__, _API)

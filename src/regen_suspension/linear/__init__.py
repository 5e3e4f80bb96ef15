"""Linear analyses of the vehicle about its static equilibrium: natural modes, harmonic
response, spectra, time-domain simulation and the energy ledger."""

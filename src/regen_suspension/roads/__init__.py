"""Roads: deterministic profiles and ISO 8608 random roads, OpenCRG surfaces, spectra of
measured profiles, and exact road inputs for time stepping."""

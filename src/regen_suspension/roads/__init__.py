"""Roads: deterministic profiles and ISO 8608 random roads, OpenCRG surfaces, spectra of
measured profiles, and exact road inputs for time stepping."""

from ..lazy import lazy_exports

# Public name -> defining module (imported on first use: regen_suspension.lazy).
_API = {
    "RoadProfile": "profiles",
    "Flat": "profiles",
    "Sinusoid": "profiles",
    "HalfSineBump": "profiles",
    "SampledProfile": "profiles",
    "iso8608_psd": "profiles",
    "iso8608_profile": "profiles",
    "iso8608_tracks": "profiles",
    "iso8608_lines": "profiles",
    "isotropic_coherency": "profiles",
    "road_velocity_intensity": "profiles",
    "road_input": "profiles",
    "RoadInput": "profiles",
    "CrgSurface": "crg",
    "CrgTrack": "crg",
    "CrgError": "crg",
    "crg_tracks": "crg",
    "TrackSpectrum": "spectrum",
    "track_spectrum": "spectrum",
    "iso8608_class": "spectrum",
    "road_response": "exact",
    "RoadOptions": "options",
    "TRACKS": "options",
}
__getattr__, __dir__, __all__ = lazy_exports(__name__, _API)

"""Stationary random-road response from one Lyapunov solution (ISO 8608 or measured spectra).

Modules: :mod:`.spec` (``RoadSpec``), :mod:`.road_model` (white noise -> road velocities and
heights), :mod:`.covariance` (one Lyapunov solution, covariance of every output),
:mod:`.metrics` (the results of ``regen-suspension random-road``) and :mod:`.batch` (the same
metrics for a stack of designs at once, used by sweeps).

Conventions (derived in ``docs/random-road.md``):

- With waviness w = 2 the temporal road velocity dh/dt of every track is white. Its one-sided
  PSD is (2 pi n0)^2 G_d(n0) V [m^2/s^2 per Hz] (``roads.road_velocity_intensity``); the
  white noises w_j driving the road model have the two-sided intensity q = half of that
  [m^2/s]: E[w_j(t) w_k(t')] = q delta_jk delta(t - t').
- The road model (:func:`road_system`) is a stable LTI system from w to the per-unit road
  velocities hdot_l and to the bounded part of the road heights; the unbounded part of h is a
  random walk, h = Gamma int w dt + h_bounded, with ``random_walk`` = Gamma.
- The vehicle is the quasi-static realisation of :mod:`regen_suspension.model.state_space` (inputs
  hdot_l, and h_l in the outputs only). Road, vehicle and the ISO 2631-1 Wk filter (in series
  on heave acceleration) form one asymptotically stable system x' = A x + B w, y = C x + D w;
  its covariance P solves A P + P A^T + q B B^T = 0 (``control.lyap``), and every metric is a
  quadratic form of C P C^T.
- An output is unbounded (variance infinite) when it has white feedthrough (D row != 0, e.g.
  unsprung acceleration or tire damping force with c > 0) or follows the random-walk road
  height statically (its h coefficient times Gamma != 0, e.g. suspension travel under the warp
  pattern of independent tracks). Such values are reported as unbounded, never as numbers.

Track models (``tracks``): "independent" (each lateral line its own white noise), "identical"
(all units on one profile) and "coherent" (every pair of lateral lines with the isotropic
coherency of ``roads.isotropic_coherency`` at its own separation, approximated by the
rational model of :func:`coherence_model`: its closed form for two lines, the spectral factor
:func:`coherence_factor` for any other number; units on one line share a track exactly).

Spectra (``RoadSpec.road_psd``): with waviness w != 2 or a measured table, each white noise
passes first through the spectrum's fitted shaping filter (``roads.shaping``), whose PSD
error the result reports; w = 2 is the white road velocity itself, no filter.

Without ``wheelbase_delay`` units at different x see independent
draws of the track model; with it, one draw, unit l delayed by (x_front - x_l)/V (Pade in
state space, :func:`~regen_suspension.model.state_space.pade_delay`). ``band`` = (n1, n2) cycles/m
band-limits the road velocity by Butterworth filters (second-order high-pass at n1 V and
low-pass at n2 V) so every quantity becomes finite.
"""

from ..lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(
    __name__,
    {
        "COHERENCE_XC": "road_model",
        "FIT_BAND_HZ": "spec",
        "PER_UNIT_RMS": "metrics",
        "TRACKS": "spec",
        "WEIGHTED": "covariance",
        "OutputCovariance": "covariance",
        "RandomRoadResult": "metrics",
        "RoadModel": "road_model",
        "RoadOptions": "spec",
        "RoadSpec": "spec",
        "band_filter": "road_model",
        "coherence_factor": "road_model",
        "coherence_model": "road_model",
        "output_covariance": "covariance",
        "random_road_response": "metrics",
        "ride_fields": "metrics",
        "ride_metrics": "metrics",
        "road_description": "metrics",
        "road_power_metrics": "metrics",
        "road_system": "road_model",
        "unbounded_reasons": "metrics",
    },
)

"""Frequency-domain reference for the random-road tests (exact delays and coherence).

Independent of the Lyapunov solution and of the road model's rational approximations: the
exact cross-spectral matrix of the unit road velocities integrated against the vehicle's
frequency response. Only the tests use it (it is a cross-check, not a result).
"""

from __future__ import annotations

import math

import numpy as np

from regen_suspension.model import VehicleModel
from regen_suspension.model.state_space import road_response
from regen_suspension.random_road import RoadSpec, band_filter
from regen_suspension.random_road.road_model import position_groups
from regen_suspension.roads.profiles import isotropic_coherency


def velocity_cross_spectrum(model: VehicleModel, spec: RoadSpec, f_hz) -> np.ndarray:
    """One-sided cross-spectral matrix of the unit road velocities, (nf, N, N) [m^2/s^2/Hz].

    Exact in the frequency domain: S_ij = G_v rho_ij(f) e^(-j 2 pi f (tau_i - tau_j))
    |F_b|^2 for units on the same draw (all units with wheelbase delay, else the same axle),
    0 otherwise; rho_ij = 1 on the same line, else 0 (independent), 1 (identical) or
    ``roads.isotropic_coherency`` at the pair's lateral separation (coherent).
    G_v = (2 pi n0)^2 G_d(n0) V T(f / V), T the spectrum's exact slope shape
    (``RoadSpectrum.slope_shape``; 1 for w = 2).
    """
    f = np.asarray(f_hz, dtype=float)
    units = model.vehicle.units
    x = np.array([u.x for u in units])
    y = np.array([u.y for u in units])
    N = len(units)
    lines = np.zeros(N, dtype=int) if spec.tracks == "identical" else position_groups(y)
    same_line = lines[:, None] == lines[None, :]
    same_draw = (
        np.ones((N, N), dtype=bool)
        if spec.wheelbase_delay
        else (position_groups(x)[:, None] == position_groups(x)[None, :])
    )
    rho = np.broadcast_to(same_line.astype(float), (f.size, N, N)).copy()
    if spec.tracks == "coherent":  # each pair at its own lateral separation
        for i, j in zip(*np.nonzero(~same_line), strict=True):
            rho[:, i, j] = isotropic_coherency(f / spec.speed, abs(y[i] - y[j]))
    tau = (x.max() - x) / spec.speed if spec.wheelbase_delay else np.zeros(N)
    phase = np.exp(-2j * np.pi * f[:, None, None] * (tau[:, None] - tau[None, :]))
    S = spec.intensity.one_sided_hz * rho * same_draw * phase
    if not spec.spectrum.white_velocity:  # the exact spectrum, not its shaping filter
        S = S * spec.spectrum.slope_shape(f / spec.speed)[:, None, None]
    band = band_filter(spec)
    if band is not None:
        S = S * (np.abs(np.ravel(band.horner(2j * np.pi * f))) ** 2)[:, None, None]
    return S


def spectral_covariance(
    model: VehicleModel,
    spec: RoadSpec,
    outputs: list[str],
    *,
    kind: str = "damper",
    f_hz=None,
    f_range: tuple[float, float] | None = None,
) -> np.ndarray:
    """E[y_a y_b] for the named outputs by frequency-domain integration (a cross-check).

    Integrates Re(H S H^*) over f_hz (default 1e-4 .. 1e4 Hz, 8000 points per decade,
    trapezoidal) plus the [0, f_min] rectangle and an f^-2 tail above f_max; with
    ``f_range`` = (f1, f2) [Hz] only over that band (log grid, no end corrections). H is the
    response of the absolute-coordinate vehicle to the unit road velocities,
    H = G_h / (j omega) + G_hdot, and S is :func:`velocity_cross_spectrum` (exact delays, exact
    coherency). An output name may end in ``_Wk`` (or ``_Wd``, ``_We``) for that ISO 2631-1
    weighting in series. Only meaningful for bounded outputs: the integral of an unbounded one
    grows with the frequency range instead of converging.
    """
    if f_range is not None:
        f = np.geomspace(*f_range, 8000 * max(1, math.ceil(math.log10(f_range[1] / f_range[0]))))
    elif f_hz is None:
        f = np.geomspace(1e-4, 1e4, 64001)
    else:
        f = np.asarray(f_hz, dtype=float)
    s = 2j * np.pi * f
    G = road_response(model, outputs, s, kind=kind)  # (nf, ny, 2N): per h_l, then hdot_l
    N = model.n_units
    H = G[:, :, :N] / s[:, None, None] + G[:, :, N:]
    S = velocity_cross_spectrum(model, spec, f)
    integrand = (H @ S @ np.conj(np.swapaxes(H, 1, 2))).real
    total = np.trapezoid(integrand, f, axis=0)
    if f_range is None:  # below f_min the integrand is taken constant, above f_max ~ f^-2
        total = total + f[0] * integrand[0] + f[-1] * integrand[-1]
    return total

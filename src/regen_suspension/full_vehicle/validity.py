"""Where a linear result stops being valid: tire lift-off, stop contact, travel, g.

The linear model is the small-amplitude limit of the full vehicle about its static
equilibrium (:mod:`regen_suspension.full_vehicle.static`). It holds while every tire still pushes
on the
road (static load plus dynamic load > 0), no suspension reaches a stop, and nothing else of
the full model switches. These functions measure that for a time history, a harmonic steady
state or a Gaussian random response, and put it in plain sentences.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import special

from ..model import STANDARD_GRAVITY, VehicleModel
from .static import StaticState


@dataclass(frozen=True)
class TimeValidity:
    """How far a time history stays inside the linear model's range of validity.

    Attributes
    ----------
    min_tire_load_n : numpy.ndarray, shape (N,)
        Least total tire load, static + dynamic [N] (< 0: the linear tire pulled).
    airborne_time_s : numpy.ndarray, shape (N,)
        Time with tire load <= 0 [s].
    max_suspension_compression_m, max_suspension_extension_m : numpy.ndarray, shape (N,)
        From the static position, at the wheel [m].
    peak_body_acceleration_m_s2 : float
        Peak heave acceleration [m/s^2].
    """

    min_tire_load_n: np.ndarray
    airborne_time_s: np.ndarray
    max_suspension_compression_m: np.ndarray
    max_suspension_extension_m: np.ndarray
    peak_body_acceleration_m_s2: float

    def fields(self) -> dict:
        """The JSON fields of ``simulate --json``."""
        return {
            "min_tire_load_n": self.min_tire_load_n,
            "airborne_time_s": self.airborne_time_s,
            "max_suspension_compression_m": self.max_suspension_compression_m,
            "max_suspension_extension_m": self.max_suspension_extension_m,
        }


def linear_tire_load(model: VehicleModel, static: StaticState, q, v, h, h_dot) -> np.ndarray:
    """Total tire load (nt, N) [N] the linear model implies: F_static + k (h - z) + c (h' - z')
    (the generated ``tire_load`` output); q, v (nt, 3+N) from the static equilibrium."""
    x = np.hstack([np.atleast_2d(q), np.atleast_2d(v)])
    return static.tire_load + model.linear_output("tire_load", x, h, h_dot)


def time_validity(
    model: VehicleModel, t: np.ndarray, q: np.ndarray, tire_load: np.ndarray, a: np.ndarray
) -> TimeValidity:
    """Validity measures of a time history.

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.
    t : numpy.ndarray, shape (nt,)
        Sample times [s].
    q : numpy.ndarray, shape (nt, 3+N)
        Displacements from the static equilibrium [m, rad].
    tire_load : numpy.ndarray, shape (nt, N)
        Total tire loads [N].
    a : numpy.ndarray, shape (nt, 3+N)
        Accelerations [m/s^2, rad/s^2].

    Returns
    -------
    TimeValidity
        Least tire loads, airborne times, travel extremes and peak body acceleration.
    """
    travel = q @ model.deflection_matrix.T  # extension at the wheel, from static
    # Time in the air: the sample intervals whose both ends carry no load, plus half of those
    # where one end does (trapezoidal measure of {load <= 0}).
    off = (tire_load <= 0.0).astype(float)
    airborne = (0.5 * (off[1:] + off[:-1]) * np.diff(t)[:, None]).sum(axis=0)
    return TimeValidity(
        min_tire_load_n=tire_load.min(axis=0),
        airborne_time_s=airborne,
        max_suspension_compression_m=(-travel).max(axis=0),
        max_suspension_extension_m=travel.max(axis=0),
        peak_body_acceleration_m_s2=float(np.abs(a[:, 0]).max()),
    )


def _unit(model: VehicleModel, i: int) -> str:
    return f'unit {i + 1} ("{model.vehicle.units[i].name}")'


def time_warnings(
    model: VehicleModel, static: StaticState, validity: TimeValidity, *, linear: bool
) -> list[str]:
    """Plain sentences on where a time history leaves the linear model's range."""
    out = []
    for i in np.flatnonzero(validity.min_tire_load_n <= 0.0):
        pulled = -validity.min_tire_load_n[i]
        if linear:
            out.append(
                f"{_unit(model, i)}: the linear tire pulls the wheel onto the road with up to "
                f"{pulled / 1e3:.3g} kN (static load {static.tire_load[i] / 1e3:.3g} kN) for "
                f"{validity.airborne_time_s[i]:.3g} s in all; a real wheel leaves the road, so "
                "this linear result is outside its range of validity (rerun with --model "
                "nonlinear)."
            )
        else:
            out.append(
                f"{_unit(model, i)}: the wheel leaves the road for "
                f"{validity.airborne_time_s[i]:.3g} s in all."
            )
    for i, u in enumerate(model.vehicle.units):
        if not u.has_stops:
            continue
        hits = []
        if validity.max_suspension_compression_m[i] > u.jounce_travel:
            hits.append(f"the bump stop ({u.jounce_travel:g} m of jounce)")
        if validity.max_suspension_extension_m[i] > u.rebound_travel:
            hits.append(f"the rebound stop ({u.rebound_travel:g} m of rebound)")
        if hits:
            tail = (
                "; the linear model has no stops, so this result is outside its range"
                if linear
                else ""
            )
            out.append(f"{_unit(model, i)}: the suspension reaches {' and '.join(hits)}{tail}.")
    peak = validity.peak_body_acceleration_m_s2
    if peak > STANDARD_GRAVITY:  # the body leaves its springs
        out.append(
            f"the body's heave acceleration reaches {peak:.3g} m/s^2, more than g: a severe "
            "event, far beyond ride comfort."
        )
    out += model_warnings(model, linear=linear)
    return out


def model_warnings(model: VehicleModel, *, linear: bool) -> list[str]:
    """What the chosen model leaves out for this vehicle."""
    units = model.vehicle.units
    out = []
    rectified = [i for i, u in enumerate(units) if u.harvester and u.harvester.has_rectifier]
    if linear and rectified:
        names = ", ".join(str(i + 1) for i in rectified)
        out.append(
            f"the linear model ignores the rectifier (diode drop, battery voltage) of units "
            f"{names}: it harvests as if they were plain resistive loads (use --model nonlinear)."
        )
    if not linear and model.has_circuit:
        out.append(
            "the nonlinear model neglects the coil inductances (the damper reduction "
            "C = Bl^2/(R + r) of each harvester, with its rectifier)."
        )
    return out


def harmonic_min_tire_load(static: StaticState, tire_load_amplitude: np.ndarray) -> np.ndarray:
    """Least total tire load of a harmonic steady state [N]: static minus dynamic amplitude."""
    return static.tire_load - np.abs(tire_load_amplitude)


def contact_amplitude(static: StaticState, tire_load_per_m: np.ndarray) -> np.ndarray:
    """Largest road amplitude [m] per frequency at which every tire keeps contact.

    Parameters
    ----------
    static : StaticState
        The static equilibrium (its ``tire_load`` (N,) [N]).
    tire_load_per_m : ndarray
        Complex dynamic tire-load amplitudes per metre of road height (nw, N) [N/m].

    Returns
    -------
    ndarray
        (nw,) [m]: min over units of static load / |dynamic load per m|; a linear spectrum
        holds for road amplitudes below it (inf where no tire load varies).
    """
    magnitude = np.abs(tire_load_per_m)
    with np.errstate(divide="ignore", invalid="ignore"):  # masked by the where
        ratio = np.where(magnitude > 0.0, static.tire_load / magnitude, np.inf)
    return ratio.min(axis=1)


def lift_off_probability(static_load: np.ndarray, rms_dynamic_load) -> list[float | None]:
    """P(dynamic load < -static load) of a zero-mean Gaussian dynamic tire load, per unit;
    None where the RMS is unbounded (inf or None)."""
    out: list[float | None] = []
    for f, sigma in zip(static_load, rms_dynamic_load, strict=True):
        if sigma is None or not math.isfinite(sigma):
            out.append(None)
        elif sigma == 0.0:
            out.append(0.0)
        else:
            out.append(float(special.ndtr(-f / sigma)))
    return out


def harmonic_warnings(model: VehicleModel, min_tire_load: np.ndarray) -> list[str]:
    out = []
    for i in np.flatnonzero(min_tire_load <= 0.0):
        out.append(
            f"{_unit(model, i)}: in this steady state the linear tire pulls on the road "
            f"(least tire load {min_tire_load[i] / 1e3:.3g} kN); a real wheel would leave the "
            "road, so this linear result is outside its range of validity."
        )
    return out + model_warnings(model, linear=True)

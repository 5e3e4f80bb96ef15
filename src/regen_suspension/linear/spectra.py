"""Frequency spectra of the paper's quantities for a sinusoidal road (paper Figs. 3-9, Eq. 22).

A sinusoid h = H sin(beta s) (H [m], beta [rad/m]) on the units of a pattern (all, one side or
a list) is met at speed V = omega / beta; every unit sees it delayed by its position
(``roads.harmonic_road_phasors``), the others see an even road. For each road frequency omega
[rad/s] the steady state is solved (mode summation by default, as the paper; or the direct
solve) and reported as real amplitudes (the magnitude of each complex amplitude, since the
physical signal is Im{Q e^{j omega t}}):

- body heave z [m], roll theta_X and pitch theta_Y [rad], with rates and accelerations;
- per unit l: unsprung mass z_l, body point above it Z_l = z + y_l theta_X - x_l theta_Y and
  their difference Z_l - z_l (suspension deflection), each with rate and acceleration;
- the vibration isolation factor vectors of Eq. 22, alpha_d = |[z, Z_1 .. Z_N]| and the same
  for velocities (alpha_v) and accelerations (alpha_a);
- time-averaged powers [W]: road input per wheel (the paper's split, Eq. 10), harvested
  (collected in the load) per unit, and the collection ratio <P_harvested> / <P_input>.

Responses scale with H and powers with H^2; the paper plots unit height (H = 1 m).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from .. import errors
from ..errors import InputError
from ..model import VehicleModel
from ..roads import profiles as roads
from ..tables import write_csv
from ..vehicle import Vehicle
from . import harmonic
from .energy import HarmonicPowers, harmonic_powers
from .modes import natural_modes

METHODS = ("modal", "direct")
# Column-name suffixes per derivative order (displacement, rate, acceleration).
LINEAR_SUFFIXES = ("m", "rate_m_s", "acc_m_s2")
ANGULAR_SUFFIXES = ("rad", "rate_rad_s", "acc_rad_s2")
KINDS = ("displacement", "velocity", "acceleration")


def frequency_grid(
    model: VehicleModel,
    omega_max: float = 100.0,
    *,
    step: float = 0.1,
    fine_step: float = 0.01,
    band: float = 0.08,
) -> np.ndarray:
    """Road frequencies from ``step`` to ``omega_max``, refined near every resonance.

    A uniform grid of spacing ``step`` plus spacing ``fine_step`` within +-``band`` (relative)
    of each undamped natural frequency of ``model``, so lightly damped peaks are resolved.

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model (its natural frequencies).
    omega_max : float
        Highest frequency [rad/s].
    step : float
        Uniform spacing [rad/s].
    fine_step : float
        Spacing near resonances [rad/s].
    band : float
        Relative half-width of the refined band around each natural frequency [1].

    Returns
    -------
    numpy.ndarray
        Sorted angular frequencies [rad/s].
    """
    if not (omega_max > step > 0 and step >= fine_step > 0 and band > 0):
        raise InputError("need omega_max > step >= fine_step > 0 and band > 0 [rad/s]")
    coarse = np.arange(1, int(omega_max / step + 0.5) + 1) * step
    # The fine points lie on one lattice, so overlapping bands share them.
    fine = np.arange(1, int(omega_max / fine_step + 0.5) + 1) * fine_step
    near = np.zeros(fine.size, dtype=bool)
    for w in natural_modes(model).omega:
        near |= np.abs(fine - w) <= band * w
    return np.unique(np.round(np.concatenate([coarse, fine[near]]), 9))


@dataclass(frozen=True)
class Spectra:
    """Steady-state spectra of one vehicle, road pattern and damping scale.

    Attributes
    ----------
    model : VehicleModel
        The (damping-scaled) vehicle model.
    units_hit : tuple of int
        1-based unit numbers under the sinusoid.
    wavenumber : float
        Road wavenumber beta [rad/m].
    height : float
        Road amplitude H [m].
    damping_scale : float
        Multiplies every harvester damping [1].
    response : HarmonicResponse
        The complex amplitudes over ``omega`` [rad/s].
    powers : HarmonicPowers
        The time-averaged powers [W] (:func:`~regen_suspension.linear.energy.harmonic_powers`).
    """

    model: VehicleModel
    units_hit: tuple[int, ...]
    wavenumber: float
    height: float
    damping_scale: float
    response: harmonic.HarmonicResponse
    powers: HarmonicPowers

    @property
    def omega(self) -> np.ndarray:
        return self.response.omega

    @property
    def speed(self) -> np.ndarray:
        """Vehicle speed V = omega / beta [m/s] at which the road gives each frequency."""
        return self.omega / self.wavenumber

    @property
    def n_units(self) -> int:
        return self.model.n_units

    def _derivatives(self, amplitude: np.ndarray) -> tuple[np.ndarray, ...]:
        """|x|, |x'|, |x''| for complex amplitudes x of shape (nw, ...)."""
        jw = 1j * self.omega.reshape((-1,) + (1,) * (amplitude.ndim - 1))
        return tuple(np.abs(amplitude * jw**k) for k in range(3))

    @cached_property
    def body_points(self) -> np.ndarray:
        """Complex amplitudes Z_l of the body points above the units (nw, N) [m]."""
        return self.response.q @ self.model.body_point_matrix.T

    @cached_property
    def deflections(self) -> np.ndarray:
        """Complex amplitudes Z_l - z_l (nw, N) [m]."""
        return self.response.q @ self.model.deflection_matrix.T

    @cached_property
    def isolation_factors(self) -> dict[str, np.ndarray]:
        """Eq. 22 per unit road height: kind -> (nw, 1+N) amplitudes of [z, Z_1 .. Z_N].

        Kinds "displacement" (alpha_d, m/m), "velocity" (alpha_v, (m/s)/m), "acceleration"
        (alpha_a, (m/s^2)/m).
        """
        points = np.hstack([self.response.q[:, :1], self.body_points]) / self.height
        return dict(zip(KINDS, self._derivatives(points), strict=True))

    @property
    def input_power_total(self) -> np.ndarray:
        """Mean road input power, all wheels (paper split) [W]."""
        return self.powers.input_power_w.sum(axis=1)

    @property
    def harvested_power_total(self) -> np.ndarray:
        """Mean power collected in the loads, all units [W]."""
        return self.powers.harvested_power_w.sum(axis=1)

    def columns(self) -> dict[str, np.ndarray]:
        """The spectra as named real columns (SI unit in each name), one row per omega."""
        return dict(self._columns)

    @cached_property
    def _columns(self) -> dict[str, np.ndarray]:
        cols = {"omega_rad_s": self.omega, "speed_m_s": self.speed}
        q = self.response.q
        for i, name in enumerate(("heave", "roll", "pitch")):
            suffixes = LINEAR_SUFFIXES if i == 0 else ANGULAR_SUFFIXES
            for suffix, values in zip(suffixes, self._derivatives(q[:, i]), strict=True):
                cols[f"{name}_{suffix}"] = values
        groups = {
            "unsprung": q[:, 3:],
            "body_point": self.body_points,
            "deflection": self.deflections,
        }
        for i in range(self.n_units):
            for name, amplitude in groups.items():
                derivs = self._derivatives(amplitude[:, i])
                for suffix, values in zip(LINEAR_SUFFIXES, derivs, strict=True):
                    cols[f"{name}_{i + 1}_{suffix}"] = values
        p = self.powers
        for i in range(self.n_units):
            cols[f"input_power_{i + 1}_w"] = p.input_power_w[:, i]
            cols[f"harvested_power_{i + 1}_w"] = p.harvested_power_w[:, i]
        cols["input_power_total_w"] = self.input_power_total
        cols["harvested_power_total_w"] = self.harvested_power_total
        cols["collection_ratio"] = p.collection_ratio
        cols["energy_residual_w"] = p.residual_w
        return cols

    def to_csv(self, path: str | Path) -> Path:
        return write_csv(path, self.columns())


def compute_spectra(
    vehicle: Vehicle,
    omega: ArrayLike,
    which: Literal["all", "right", "left"] | Iterable[int] = "all",
    *,
    damping_scale: float = 1.0,
    wavenumber: float = 1.0,
    height: float = 1.0,
    method: str = "modal",
) -> Spectra:
    """Harmonic spectra for the road H sin(beta s) on the units ``which`` selects.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    omega : array_like
        Angular frequencies [rad/s] (>= 0); at speed V, omega = beta V.
    which : {"all", "right", "left"} or iterable of int
        The units the road meets (1-based numbers, or a side).
    damping_scale : float
        Multiplies every harvester damping (the paper's cases 0.25, 0.5, 0.75, 1).
    wavenumber : float
        Road wavenumber beta [rad/m].
    height : float
        Road amplitude H [m].
    method : str
        "modal" (mode summation with the coupled modal damping, Eqs. 29-36) or "direct".

    Returns
    -------
    Spectra
        Amplitudes, harvested powers [W] and collection ratios per frequency.

    Raises
    ------
    InputError
        Bad frequencies, units or method.
    """
    if method not in METHODS:
        raise InputError(f"method must be one of {METHODS}, got {method!r}")
    errors.road_height("height", height)
    model = VehicleModel(vehicle.with_damping_scale(damping_scale))
    units = vehicle.units
    hit = roads.hit_units([u.y for u in units], which)
    road = height * roads.harmonic_road_phasors([u.x for u in units], hit, wavenumber)
    solve = harmonic.modal if method == "modal" else harmonic.direct
    response = solve(model, omega, road)
    return Spectra(
        model=model,
        units_hit=hit,
        wavenumber=float(wavenumber),
        height=float(height),
        damping_scale=float(damping_scale),
        response=response,
        powers=harmonic_powers(model, response),
    )

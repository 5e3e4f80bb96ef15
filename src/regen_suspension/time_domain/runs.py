"""Time histories of the paper's quantities on a road (paper Figs. 10-15), with the ledger.

:func:`run_road` samples a per-unit road input (``roads.RoadInput``) at t_k = k dt for
0 <= t <= duration, integrates the vehicle (``simulation.simulate``: Newmark as the paper, or
the exact first-order-hold reference) from rest at the static equilibrium, and keeps what the
figures and reports need: body points Z_l, instantaneous powers per unit and the energy ledger
(``energy.time_ledger``).

Roads for the paper's runs start at the front-most unit at t = 0 and are even before (s < 0),
so a rear unit meets the road (x_front - x_l) / V later, as the paper's Eq. 21 states.
:func:`sine_from_start` is the sinusoid in that form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from .. import errors
from ..errors import InputError
from ..full_vehicle.nonlinear import (
    DEFAULT_RTOL,
    NonlinearLedger,
    NonlinearResponse,
    simulate_nonlinear,
)
from ..full_vehicle.static import StaticState, static_state
from ..full_vehicle.validity import TimeValidity, linear_tire_load, time_validity, time_warnings
from ..linear.energy import Ledger, energy_terms, time_ledger
from ..linear.simulation import PAPER_DT, TimeResponse, simulate
from ..model import VehicleModel
from ..model.state_space import quasi_static_gain
from ..roads import crg as crg_road
from ..roads import profiles as roads
from ..roads.envelope import tire_profiles
from ..roads.options import DEFAULTS
from ..roads.profiles import HalfSineBump, RoadInput
from ..tables import write_csv
from ..vehicle import Vehicle
from .storage import StorageResult, run_storage

# Paper's time-domain runs: 1.5 s at the Newmark step 0.0005 s.
PAPER_DURATION = 1.5
STEP_AHEAD = 1.0  # m, the kerb's distance ahead of the front-most unit at t = 0
ROAD_KINDS = ("ramp", "sine", "step", "iso8608", "crg")


def sine_from_start(height: float, wavenumber: float, distance: float) -> HalfSineBump:
    """h = H sin(beta s) for 0 <= s <= L, even road elsewhere, L >= ``distance`` [m].

    L is the smallest whole number of half waves pi/beta covering ``distance``, so the road is
    continuous where the sine ends. height H [m], wavenumber beta [rad/m].
    """
    errors.positive("distance", distance, "m")
    half_wave = math.pi / wavenumber
    return HalfSineBump(height, wavenumber, length=math.ceil(distance / half_wave) * half_wave)


def build_road(
    vehicle: Vehicle,
    kind: str,
    speed: float,
    duration: float,
    *,
    height: float = 0.2,
    wavenumber: float = 1.0,
    units="all",
    road_class: str = "C",
    seed: int = 0,
    tracks: str = DEFAULTS.tracks,
    waviness: float = DEFAULTS.waviness,
    surface: crg_road.CrgSurface | None = None,
    crg_start: float | None = None,
    crg_offset: float = 0.0,
    tire: str = "point",
) -> RoadInput:
    """Per-unit road input for a time-domain run at ``speed`` over ``duration``.

    A feature at s = 0 reaches the front-most unit at t = 0; units the road does not meet see
    an even road.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (unit positions).
    kind : str
        "ramp": one half-sine bump H sin(beta s), 0 <= s <= pi/beta (H < 0: a dip); "sine":
        H sin(beta s) from s = 0 on; "iso8608": a seeded random ISO 8608 profile, the units'
        lateral lines related by ``tracks`` (two lines at opposite sides:
        ``roads.iso8608_tracks`` with their distance as the track width; any other set:
        ``roads.iso8608_lines``, every pair at its own separation; ``height`` unused); "crg":
        the OpenCRG ``surface``; "step": a kerb of height H at s = ``STEP_AHEAD`` (0 before,
        so that every tire, point or envelope, starts on the even road).
    speed : float
        Speed V [m/s].
    duration : float
        Duration of the run [s].
    height : float
        Bump or sinusoid amplitude H [m].
    wavenumber : float
        Wavenumber beta [rad/m].
    units : str or sequence of int
        "all", "right", "left" or 1-based unit numbers that meet the road.
    road_class : str
        ISO 8608 class "A".."H" ("iso8608").
    seed : int
        Seed of the random profile ("iso8608").
    tracks : str
        "independent", "identical" or "coherent" lateral lines ("iso8608").
    waviness : float
        Waviness w of the ISO 8608 law, 1 < w <= 4 ("iso8608").
    surface : CrgSurface, optional
        The OpenCRG surface ("crg").
    crg_start : float, optional
        u of the front unit at s = 0 [m] ("crg"); None: the rear-most unit starts on the first
        cross section.
    crg_offset : float
        Lateral offset v of the vehicle's centre line [m] ("crg").
    tire : str
        "point" (the paper) or "envelope": each unit feels the rigid-ring envelope of its
        profile at its ``tire_radius`` (``roads.envelope``).

    Returns
    -------
    RoadInput
        Heights and rates per unit as functions of time.

    Raises
    ------
    InputError
        A bad kind, class, speed, duration or units.
    CrgError
        A unit would leave the OpenCRG surface.
    """
    if kind not in ROAD_KINDS:
        raise InputError(f"road must be one of {ROAD_KINDS}, got {kind!r}")
    x = [u.x for u in vehicle.units]
    y = [u.y for u in vehicle.units]
    hit = set(roads.hit_units(y, units))
    if kind == "iso8608":
        wheelbase = max(x) - min(x)
        length = max(speed * duration + wheelbase, 1.0 / roads.ISO8608_BAND[0]) + 1.0
        lines = np.unique(y)
        if lines.size == 2 and lines[0] < 0.0 < lines[1]:  # left and right: today's tracks
            left, right = roads.iso8608_tracks(
                road_class,
                length,
                track_width=float(lines[1] - lines[0]),
                tracks=tracks,
                seed=seed,
                waviness=waviness,
            )
            profiles = [left if yl > 0 else right for yl in y]
        else:  # every pair of lateral lines at its own separation
            per_line = roads.iso8608_lines(
                road_class, length, lines, tracks=tracks, seed=seed, waviness=waviness
            )
            profiles = [per_line[int(np.searchsorted(lines, yl))] for yl in y]
    elif kind == "crg":
        if surface is None:
            raise InputError("a crg road needs a surface (crg_road.CrgSurface.open(path))")
        profiles = crg_road.crg_tracks(
            surface, x, y, speed, duration, start=crg_start, offset=crg_offset
        )
    elif kind == "ramp":
        profiles = [roads.HalfSineBump(height, wavenumber)] * len(x)
    elif kind == "step":
        profiles = [roads.Step(height, at=STEP_AHEAD)] * len(x)
    else:
        profiles = [sine_from_start(height, wavenumber, speed * duration)] * len(x)
    profiles = [p if i + 1 in hit else roads.Flat() for i, p in enumerate(profiles)]
    return roads.road_input(x, speed, tire_profiles(vehicle, profiles, tire))


def time_grid(duration: float, dt: float) -> np.ndarray:
    """t_k = k dt [s] for k = 0 .. round(duration / dt); duration must be a multiple of dt."""
    return np.arange(n_steps(duration, dt) + 1) * dt


def n_steps(duration: float, dt: float) -> int:
    """round(duration / dt), checked: dt > 0, duration >= dt a whole number of steps [s]."""
    dt = errors.positive("dt", dt, "s")
    if not (math.isfinite(duration) and duration >= dt):
        raise InputError(f"duration must be finite and >= dt = {dt} s, got {duration}")
    steps = round(duration / dt)
    if not math.isclose(steps * dt, duration, rel_tol=1e-9):
        raise InputError(f"duration {duration} s is not a whole number of steps dt = {dt} s")
    return steps


@dataclass(frozen=True)
class _Run:
    """What every time-domain run offers: the response, its road speed V [m/s], body points,
    powers, validity measures and the columns of its CSV file."""

    model: VehicleModel
    speed: float
    response: TimeResponse | NonlinearResponse
    label: str = ""
    # The surface under each wheel centre (nt, N) [m] where the tire feels another profile
    # (its envelope); None: the road heights themselves.
    surface_heights: np.ndarray | None = None
    linear = True  # the model the run integrated (for its warnings)

    @property
    def t(self) -> np.ndarray:
        return self.response.t

    @cached_property
    def body_points(self) -> np.ndarray:
        """Z_l(t) [m], (nt, N)."""
        return self.response.q @ self.model.body_point_matrix.T

    @property
    def peak_body_acceleration(self) -> float:
        """max |z''| of the heave at the mass centre [m/s^2]."""
        return float(np.max(np.abs(self.response.a[:, 0])))

    @cached_property
    def storage(self) -> StorageResult | None:
        """The converter's store over the run (:mod:`.storage`), None without [electronics]."""
        return run_storage(self)

    @cached_property
    def validity(self) -> TimeValidity:
        r = self.response
        return time_validity(self.model, r.t, r.q, self.tire_load, r.a)

    @cached_property
    def warnings(self) -> list[str]:
        return time_warnings(self.model, self.static, self.validity, linear=self.linear)

    def columns(self) -> dict[str, np.ndarray]:
        """The time histories as named columns (SI unit in each name), one row per sample."""
        r = self.response
        cols = {"time_s": r.t}
        n = self.model.n_units
        for i in range(n):
            cols[f"road_{i + 1}_m"] = r.h[:, i]
            cols[f"road_rate_{i + 1}_m_s"] = r.h_dot[:, i]
        cols |= {"heave_m": r.q[:, 0], "roll_rad": r.q[:, 1], "pitch_rad": r.q[:, 2]}
        cols |= {"heave_acc_m_s2": r.a[:, 0]}
        for i in range(n):
            cols[f"unsprung_{i + 1}_m"] = r.q[:, 3 + i]
            cols[f"body_point_{i + 1}_m"] = self.body_points[:, i]
        for i in range(n):
            cols[f"input_power_{i + 1}_w"] = self.input_power_w[:, i]
            cols[f"harvested_power_{i + 1}_w"] = self.harvested_power_w[:, i]
            cols[f"tire_load_{i + 1}_n"] = self.tire_load[:, i]
        cols["input_power_total_w"] = self.input_power_w.sum(axis=1)
        cols["harvested_power_total_w"] = self.harvested_power_w.sum(axis=1)
        surface = r.h if self.surface_heights is None else self.surface_heights
        for i in range(n):
            cols[f"profile_{i + 1}_m"] = surface[:, i]
        if self.storage is not None:
            cols[self.storage.level_column] = self.storage.level
        return cols

    def to_csv(self, path: str | Path) -> Path:
        return write_csv(path, self.columns())


@dataclass(frozen=True)
class TimeRun(_Run):
    """A run of the linear model on a road, with its energy ledger.

    Attributes
    ----------
    model : VehicleModel
        The vehicle's model.
    speed : float
        Speed [m/s].
    response : TimeResponse
        The time history.
    label : str
        Name of the run in tables and figures.
    surface_heights : numpy.ndarray or None
        The surface under each wheel centre (nt, N) [m] where the tire feels another profile
        (its envelope); None where the tire feels the road heights themselves.
    """

    response: TimeResponse

    @cached_property
    def ledger(self) -> Ledger:
        return time_ledger(self.model, self.response)

    @cached_property
    def _powers(self) -> dict[str, np.ndarray]:
        r = self.response
        return energy_terms(self.model, r.state, r.h, r.h_dot, r.current)

    @property
    def input_power_w(self) -> np.ndarray:
        """Road input power per wheel, paper split z_l' (k_l h_l + c_l h_l') [W], (nt, N)."""
        return self._powers["input_power_paper"]

    @property
    def harvested_power_w(self) -> np.ndarray:
        """Power collected in each unit's load [W], (nt, N)."""
        return self._powers["harvested_power"]

    @cached_property
    def static(self) -> StaticState:
        return static_state(self.model)

    @cached_property
    def tire_load(self) -> np.ndarray:
        """Total tire load the linear model implies (static + dynamic, may be < 0) [N]."""
        r = self.response
        return linear_tire_load(self.model, self.static, r.q, r.v, r.h, r.h_dot)


@dataclass(frozen=True)
class NonlinearRun(_Run):
    """A run of the full vehicle on a road (:mod:`regen_suspension.full_vehicle.nonlinear`).

    Attributes
    ----------
    model : VehicleModel
        The vehicle's model.
    speed : float
        Speed [m/s].
    response : NonlinearResponse
        The time history.
    label : str
        Name of the run in tables and figures.
    surface_heights : numpy.ndarray or None
        The surface under each wheel centre (nt, N) [m] where the tire feels another profile
        (its envelope); None where the tire feels the road heights themselves.
    """

    response: NonlinearResponse
    linear = False

    @property
    def ledger(self) -> NonlinearLedger:
        return self.response.ledger

    @property
    def static(self) -> StaticState:
        return self.response.static

    @property
    def input_power_w(self) -> np.ndarray:
        """Work rate of the road on each tire, T_l h_l' [W] (nt, N)."""
        return self.response.terms["road_power"]

    @property
    def harvested_power_w(self) -> np.ndarray:
        return self.response.harvested_power_w

    @property
    def tire_load(self) -> np.ndarray:
        """Contact force of each tire (>= 0) [N], (nt, N)."""
        return self.response.tire_load

    def columns(self) -> dict[str, np.ndarray]:
        """The time histories; with motion rectifiers also, per rectifier unit, the flywheel
        speed w and the input speed n |MR s'| [rad/s] and the clutch phase (1 engaged)."""
        cols = super().columns()
        history = self.response.rectifier
        for i in self.model.vehicle.rectifier_units:
            cols[f"flywheel_speed_{i}_rad_s"] = history.flywheel_speed[:, i - 1]
            cols[f"input_speed_{i}_rad_s"] = history.input_speed[:, i - 1]
            cols[f"engaged_{i}"] = history.engaged[:, i - 1].astype(float)
        return cols

    def rectifier_fields(self) -> dict:
        """The run's motion-rectifier fields of the CLI's JSON (``simulate``, ``drive``).

        Returns
        -------
        dict
            ``engaged_fraction`` [1] and ``flywheel_energy_end_j`` [J] per unit (None for
            units without a motion rectifier), and ``clutch_events`` (count) when any unit
            has one.
        """
        n = self.model.n_units
        history = self.response.rectifier
        fields = {"engaged_fraction": [None] * n, "flywheel_energy_end_j": [None] * n}
        for i in self.model.vehicle.rectifier_units:
            fields["engaged_fraction"][i - 1] = float(history.engaged_fraction[i - 1])
            fields["flywheel_energy_end_j"][i - 1] = float(history.flywheel_energy_end_j[i - 1])
        if history is not None:
            fields["clutch_events"] = int(history.switches.sum())
        return fields


MODELS = ("linear", "nonlinear")


def run_road(
    model: VehicleModel,
    road: RoadInput,
    duration: float = PAPER_DURATION,
    *,
    dt: float = PAPER_DT,
    method: str = "newmark",
    label: str = "",
    kind: str = "linear",
    rtol: float = DEFAULT_RTOL,
) -> TimeRun | NonlinearRun:
    """Simulate ``model`` on ``road`` from rest in equilibrium on the road's initial heights.

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.
    road : RoadInput
        Per-unit road input (:func:`build_road`).
    duration : float
        Simulated time [s].
    dt : float
        Time step (and output step) [s].
    method : str
        Linear runs: "newmark" or "exact".
    label : str
        Name of the run in tables and figures.
    kind : str
        "linear" or "nonlinear" (the full vehicle,
        :func:`~regen_suspension.full_vehicle.nonlinear.simulate_nonlinear`).
    rtol : float
        Relative tolerance of the nonlinear solver.

    Returns
    -------
    TimeRun or NonlinearRun
        The response with its ledger, validity warnings and CSV columns.

    Raises
    ------
    InputError
        A bad duration, step, method or kind.
    """
    if road.n_units != model.n_units:
        raise InputError(f"road has {road.n_units} units, vehicle has {model.n_units}")
    if kind not in MODELS:
        raise InputError(f"model must be one of {MODELS}, got {kind!r}")
    samples = n_steps(duration, dt) + 1
    # Measured: ~4 arrays of the state (+ currents) and ~12 per-unit signals per sample.
    width = 4 * (2 * model.n_dofs + model.n_units) + 12 * model.n_units
    errors.check_memory(
        8.0 * samples * width,
        f"a time history of {samples:.3g} samples ({duration:g} s at dt = {dt:g} s)",
        "use a larger time step or a shorter duration",
    )
    t = time_grid(duration, dt)
    h, h_dot = road.heights(t).T, road.rates(t).T
    # At rest in equilibrium on the initial road heights: K q0 = K_road h(0).
    q0 = quasi_static_gain(model) @ h[0] if np.any(h[0]) else None
    surface = road.surface_heights(t).T
    if kind == "nonlinear":
        response = simulate_nonlinear(model, t, h, h_dot, q0=q0, rtol=rtol)
        return NonlinearRun(model, road.speed, response, label, surface)
    response = simulate(model, h, h_dot, dt=dt, method=method, q0=q0)
    return TimeRun(model, road.speed, response, label, surface)

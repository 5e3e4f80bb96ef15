"""A car driven at varying speed: drive cycles, roads sampled in space, the run's energy per km.

A drive is a speed profile V(t) [m/s] (piecewise linear between its samples, so the distance
s(t) = int V dt [m] is piecewise quadratic and exact) over roads given along the distance. Unit
l, at body x-position x_l [m], is d_l = x_front - x_l behind the front-most unit, so it sees its
track at s(t) - d_l: every wheel meets the same surface whatever the speed, and a rear wheel
meets the front's track when the car has moved on by the wheelbase (a delay that follows the
speed profile). The road height is h_l(t) = p_l(s(t) - d_l) [m], its rate
dh_l/dt = V(t) p_l'(s(t) - d_l) [m/s].

The sample times follow the speed: one wherever the car has moved on by the road's sample
spacing ds [m], and at least every ``dt_max`` [s] (so stops and slow crawling are sampled
too). The full (nonlinear) vehicle is integrated by CVODES on that grid (its road the cubic
Hermite interpolant in time through the samples); the linear one by the exact first-order-hold
discretisation at the uniform step ds / V_max.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from functools import cached_property
from importlib import resources
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike
from threadpoolctl import threadpool_limits

from .. import errors
from ..errors import InputError
from ..full_vehicle.nonlinear import simulate_nonlinear
from ..full_vehicle.static import checked_static_state
from ..linear.simulation import simulate
from ..model import VehicleModel
from ..model.state_space import quasi_static_gain
from ..numerics.comfort import weighting_realisation
from ..numerics.integrators import exact_foh
from ..roads import crg as crg_road
from ..roads import profiles as roads
from ..roads.envelope import TIRE_MODELS, tire_profiles
from ..roads.iso8608 import ISO8608_WAVINESS
from ..roads.options import TRACKS
from ..roads.profiles import RoadProfile
from ..tables import write_csv
from ..vehicle import Vehicle
from .runs import MODELS, NonlinearRun, TimeRun

MPH = 0.44704  # m/s per mile per hour (exact)
CYCLES = ("udds", "hwfet")
"""The built-in US EPA dynamometer schedules (package data ``data/drive_cycles``)."""
ROAD_DX = 0.05  # m, spacing of the generated ISO 8608 roads and of the drive's samples
DT_MAX = 0.05  # s, the longest sample interval (at rest and while crawling)
# The nonlinear drive's solver tolerance, and the ledger residual it must reach: a long drive
# takes millions of solver steps, so the ledger closes to about 1e-4 of the energy moved.
DRIVE_RTOL = 1e-6
DRIVE_LEDGER_TOL = 2e-3
PROGRESS_SECONDS = 20.0  # s of simulated time per solver piece (one progress-bar update)
_CSV_HEADER = ("time_s", "speed_m_s")


@dataclass(frozen=True)
class SpeedProfile:
    """Speed V(t) [m/s] through samples (time [s], speed [m/s]), linear in between.

    Parameters
    ----------
    time_s : array_like, shape (n,)
        Sample times [s], strictly increasing from 0; at least two samples.
    speed_m_s : array_like, shape (n,)
        Speeds at the samples [m/s], finite, >= 0 and not all 0.
    name : str
        The profile's name for messages and reports ("udds", "hwfet", a file name).

    Raises
    ------
    InputError
        Samples that break the rules above.
    """

    time_s: np.ndarray
    speed_m_s: np.ndarray
    name: str = "custom"

    def __post_init__(self):
        t = np.array(self.time_s, dtype=float)
        v = np.array(self.speed_m_s, dtype=float)
        if t.ndim != 1 or v.shape != t.shape or t.size < 2:
            raise InputError(f"a speed profile needs >= 2 (time, speed) samples, got {t.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise InputError("speed profile times and speeds must be finite")
        if t[0] != 0.0 or np.any(np.diff(t) <= 0.0):
            raise InputError("speed profile times must start at 0 s and increase strictly")
        if np.any(v < 0.0) or v.max() > errors.MAX_SPEED_M_S:
            raise InputError(
                f"speeds must be in 0 .. {errors.MAX_SPEED_M_S:g} m/s, got {v.min()} .. {v.max()}"
            )
        if v.max() == 0.0:
            raise InputError("the speed profile never moves (all speeds are 0)")
        for a in (t, v):
            a.flags.writeable = False
        object.__setattr__(self, "time_s", t)
        object.__setattr__(self, "speed_m_s", v)

    @classmethod
    def constant(cls, speed: float, duration: float) -> SpeedProfile:
        """V [m/s] for ``duration`` [s]."""
        speed = errors.speed("speed", speed)
        return cls([0.0, errors.positive("duration", duration, "s")], [speed, speed], "constant")

    @classmethod
    def from_csv(cls, path: str | Path) -> SpeedProfile:
        """Read a CSV with header ``time_s,speed_m_s`` (one sample per row)."""
        path = Path(path)
        rows = _read_table(path, _CSV_HEADER)
        return cls(rows[:, 0], rows[:, 1], path.stem)

    @classmethod
    def standard(cls, name: str) -> SpeedProfile:
        """A built-in cycle of ``CYCLES`` (US EPA, public domain; source in the data README)."""
        key = str(name).strip().lower()
        if key not in CYCLES:
            raise InputError(f"unknown drive cycle {name!r}; use one of {', '.join(CYCLES)}")
        source = resources.files("regen_suspension") / "data" / "drive_cycles" / f"{key}.csv"
        with resources.as_file(source) as path:
            rows = _read_table(path, ("time_s", "speed_mph"))
        return cls(rows[:, 0], rows[:, 1] * MPH, key)

    @property
    def duration(self) -> float:
        """[s]"""
        return float(self.time_s[-1])

    @cached_property
    def _cumulative(self) -> np.ndarray:
        """s at the samples [m] (trapezoidal: exact for the piecewise linear speed)."""
        steps = np.diff(self.time_s) * 0.5 * (self.speed_m_s[1:] + self.speed_m_s[:-1])
        return np.r_[0.0, np.cumsum(steps)]

    @property
    def total_distance(self) -> float:
        """[m]"""
        return float(self._cumulative[-1])

    def _piece(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Sample index k of the piece holding t, t - t_k, and the piece's acceleration."""
        k = np.clip(np.searchsorted(self.time_s, t, side="right") - 1, 0, self.time_s.size - 2)
        slope = np.diff(self.speed_m_s) / np.diff(self.time_s)
        return k, t - self.time_s[k], slope[k]

    def speed(self, t) -> np.ndarray:
        """V(t) [m/s] at times t [s] in [0, duration]."""
        return np.interp(np.asarray(t, dtype=float), self.time_s, self.speed_m_s)

    def distance(self, t) -> np.ndarray:
        """s(t) [m], exact for the piecewise linear speed."""
        k, tau, acc = self._piece(np.asarray(t, dtype=float))
        return self._cumulative[k] + tau * (self.speed_m_s[k] + 0.5 * acc * tau)

    def time_at(self, s) -> np.ndarray:
        """The first time [s] the car has covered distance s [m] (0 <= s <= total_distance)."""
        s = np.asarray(s, dtype=float)
        k = np.clip(np.searchsorted(self._cumulative, s, side="left") - 1, 0, self.time_s.size - 2)
        d = s - self._cumulative[k]
        v0 = self.speed_m_s[k]
        acc = np.diff(self.speed_m_s)[k] / np.diff(self.time_s)[k]
        # d = v0 tau + acc tau^2 / 2 solved in the form that has no cancellation.
        root = np.sqrt(np.maximum(v0**2 + 2.0 * acc * d, 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            tau = np.where(d > 0.0, 2.0 * d / (v0 + root), 0.0)
        return self.time_s[k] + tau

    def sample_times(self, ds: float = ROAD_DX, dt_max: float = DT_MAX) -> np.ndarray:
        """Times [s] where the car has moved on by a multiple of ds [m], with at most dt_max
        [s] between samples; 0 and the duration included.

        Where the car crawls, a gap between space samples longer than dt_max is divided into
        equal parts, so no sample lands next to another: the shortest interval is ds over the
        top speed or dt_max / 2, and the solver's step cap (it follows the shortest interval,
        ``full_vehicle.nonlinear.max_step``) stays at what the road needs.
        """
        ds = errors.positive("ds", ds, "m")
        dt_max = errors.positive("dt_max", dt_max, "s")
        in_space = self.time_at(np.arange(1, math.floor(self.total_distance / ds) + 1) * ds)
        knots = np.unique(np.r_[0.0, in_space, self.duration])
        # A last space sample closer to the end than half the interval before it is merged
        # with the end (a sliver of an interval would set the step cap).
        if knots.size > 2 and knots[-1] - knots[-2] < 0.5 * (knots[-2] - knots[-3]):
            knots = np.delete(knots, -2)
        parts = np.maximum(np.ceil(np.diff(knots) / dt_max - 1e-9), 1).astype(int)
        start = np.repeat(knots[:-1], parts)
        step = np.repeat(np.diff(knots) / parts, parts)
        within = np.arange(parts.sum()) - np.repeat(np.cumsum(parts) - parts, parts)
        return np.r_[start + within * step, knots[-1]]


def _read_table(path: Path, header: tuple[str, str]) -> np.ndarray:
    """Rows of a two-column numeric CSV with ``header`` (n, 2); InputError naming the line."""
    try:
        with path.open(newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            first = next(reader, None)
            if first is None or tuple(c.strip() for c in first) != header:
                raise InputError(f"{path}, line 1: expected header {','.join(header)!r}")
            rows = []
            for row in reader:
                if not row:
                    continue
                try:
                    rows.append([float(c) for c in row])
                except ValueError:
                    raise InputError(f"{path}, line {reader.line_num}: not a number") from None
                if len(row) != 2:
                    raise InputError(f"{path}, line {reader.line_num}: expected 2 fields")
    except OSError as err:
        raise InputError(f"cannot read {path}: {err.strerror}") from None
    if len(rows) < 2:
        raise InputError(f"{path}: needs at least 2 rows")
    return np.array(rows)


def cycle(name_or_path: str) -> SpeedProfile:
    """A built-in cycle by name (``CYCLES``) or a ``time_s,speed_m_s`` CSV file."""
    if str(name_or_path).strip().lower() in CYCLES:
        return SpeedProfile.standard(name_or_path)
    return SpeedProfile.from_csv(name_or_path)


# --------------------------------------------------------------------------------------------
# Roads along the distance
# --------------------------------------------------------------------------------------------


def road_length(vehicle: Vehicle, distance: float) -> float:
    """Length of road [m] the drive needs: the distance plus the wheelbase, and at least the
    ISO 8608 band's longest wavelength."""
    x = [u.x for u in vehicle.units]
    return max(distance + max(x) - min(x), 1.0 / roads.ISO8608_BAND[0]) + 1.0


def iso8608_unit_profiles(
    vehicle: Vehicle,
    length: float,
    road_class: str,
    *,
    waviness: float = ISO8608_WAVINESS,
    tracks: str = "coherent",
    seed: int = 0,
) -> list[RoadProfile]:
    """The ISO 8608 track (left for y > 0, right for y < 0) under each unit, ``length`` [m]."""
    if tracks not in TRACKS:
        raise InputError(f"tracks must be one of {TRACKS}, got {tracks!r}")
    y = [u.y for u in vehicle.units]
    if any(yl == 0.0 for yl in y):
        raise InputError("a unit with y = 0 is on neither wheel track of an ISO 8608 road")
    left, right = roads.iso8608_tracks(
        road_class,
        length,
        track_width=max(y) - min(y),
        tracks=tracks,
        seed=seed,
        waviness=errors.positive("waviness", waviness, maximum=4.0),
        dx=ROAD_DX,
    )
    return [left if yl > 0 else right for yl in y]


def crg_unit_profiles(
    vehicle: Vehicle,
    surface: crg_road.CrgSurface,
    length: float,
    *,
    start: float | None = None,
    offset: float = 0.0,
) -> list[RoadProfile]:
    """The OpenCRG surface's track under each unit over ``length`` [m] of driving."""
    x = [u.x for u in vehicle.units]
    y = [u.y for u in vehicle.units]
    # crg_tracks checks the surface's extent for a run of speed x duration: 1 m/s x length.
    return crg_road.crg_tracks(surface, x, y, 1.0, length, start=start, offset=offset)


JOINT_M = 1.0  # m, length over which one road segment blends into the next


class SegmentedProfile:
    """Road segments end to end along one track: segment i holds ``profiles[i]`` in its own
    distance s - starts[i] [m] from starts[i] to the next start. Over the first ``joint`` [m]
    of each segment the previous one blends into it (weight w = (1 - cos(pi u)) / 2, u the
    fraction of the joint covered), so the surface and its slope stay continuous."""

    def __init__(self, starts, profiles: list[RoadProfile], joint: float = JOINT_M):
        self.starts = np.asarray(starts, dtype=float)
        if self.starts.size != len(profiles) or np.any(np.diff(self.starts) <= joint):
            raise InputError(f"road segments must be longer than the {joint:g} m joint")
        self.profiles = list(profiles)
        self.joint = float(joint)

    def _parts(self, s: np.ndarray):
        """Per segment index i: the mask of s in it, and the blend weight and its slope."""
        index = np.clip(np.searchsorted(self.starts, s, side="right") - 1, 0, None)
        u = np.clip((s - self.starts[index]) / self.joint, 0.0, 1.0)
        weight = 0.5 * (1.0 - np.cos(np.pi * u))
        rate = np.where((u > 0) & (u < 1), 0.5 * np.pi / self.joint * np.sin(np.pi * u), 0.0)
        return index, np.where(index > 0, weight, 1.0), np.where(index > 0, rate, 0.0)

    def _evaluate(self, s: ArrayLike, with_slope: bool) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        index, weight, rate = self._parts(s)
        out = np.zeros_like(s)
        for i, profile in enumerate(self.profiles):
            here = index == i
            if not np.any(here):
                continue
            local = s[here] - self.starts[i]
            out[here] = profile.slope(local) if with_slope else profile.height(local)
            joint = here & (weight < 1.0)
            if i == 0 or not np.any(joint):
                continue
            # In the joint: (1 - w) old + w new, and its slope with w' (new - old).
            before = self.profiles[i - 1]
            local, old_local = s[joint] - self.starts[i], s[joint] - self.starts[i - 1]
            new_h, old_h = profile.height(local), before.height(old_local)
            w = weight[joint]
            if with_slope:
                out[joint] = (
                    (1 - w) * before.slope(old_local)
                    + w * profile.slope(local)
                    + rate[joint] * (new_h - old_h)
                )
            else:
                out[joint] = (1 - w) * old_h + w * new_h
        return out

    def height(self, s: ArrayLike) -> np.ndarray:
        return self._evaluate(s, with_slope=False)

    def slope(self, s: ArrayLike) -> np.ndarray:
        return self._evaluate(s, with_slope=True)


@dataclass(frozen=True)
class Segment:
    """One piece of a segmented road: ``length_m`` [m] of an ISO 8608 ``road_class`` or of
    the OpenCRG file ``crg_file``."""

    length_m: float
    road_class: str | None = None
    crg_file: Path | None = None


def read_segments(path: str | Path) -> list[Segment]:
    """A CSV with header ``length_m,road``: per row a length [m] and an ISO 8608 class (A-H)
    or an OpenCRG file (relative paths from the CSV's folder)."""
    path = Path(path)
    try:
        with path.open(newline="", encoding="utf-8") as f:
            rows = [row for row in csv.reader(f) if row]
    except OSError as err:
        raise InputError(f"cannot read {path}: {err.strerror}") from None
    if not rows or tuple(c.strip() for c in rows[0]) != ("length_m", "road"):
        raise InputError(f"{path}, line 1: expected header 'length_m,road'")
    segments = []
    for line, row in enumerate(rows[1:], 2):
        if len(row) != 2:
            raise InputError(f"{path}, line {line}: expected 2 fields, got {len(row)}")
        try:
            length = errors.positive("length_m", float(row[0]), "m")
        except ValueError:
            raise InputError(f"{path}, line {line}: length {row[0]!r} is not a number") from None
        road = row[1].strip()
        if road.upper() in roads.ISO8608_CLASSES:
            segments.append(Segment(length, road_class=road.upper()))
        else:
            segments.append(Segment(length, crg_file=path.parent / road))
    if not segments:
        raise InputError(f"{path}: no segments")
    return segments


def segmented_unit_profiles(
    vehicle: Vehicle,
    segments: list[Segment],
    surfaces: dict[Path, crg_road.CrgSurface],
    length: float,
    *,
    waviness: float = ISO8608_WAVINESS,
    tracks: str = "coherent",
    seed: int = 0,
) -> list[RoadProfile]:
    """The segmented road under each unit; ``surfaces`` the open CRG files by path. The
    segments must cover ``length`` [m] (``road_length``); segment i's ISO road has seed
    ``seed + i``."""
    covered = sum(seg.length_m for seg in segments)
    if covered < length:
        raise InputError(
            f"the road segments cover {covered:g} m, the drive needs {length:g} m (its "
            "distance plus the wheelbase): add or lengthen segments"
        )
    per_segment = []
    for i, seg in enumerate(segments):
        span = seg.length_m + JOINT_M  # the next segment's joint reads on into this one
        if seg.road_class is not None:
            per_segment.append(
                iso8608_unit_profiles(
                    vehicle,
                    road_length(vehicle, span),
                    seg.road_class,
                    waviness=waviness,
                    tracks=tracks,
                    seed=seed + i,
                )
            )
        else:
            # Each unit starts the segment on the surface's first cross section (the rear
            # units are still on the segment before while the front ones enter it).
            surface = surfaces[seg.crg_file]
            y = [u.y for u in vehicle.units]
            per_segment.append(
                crg_road.crg_tracks(surface, [0.0] * len(y), y, 1.0, span, start=surface.u_range[0])
            )
    starts = np.r_[0.0, np.cumsum([seg.length_m for seg in segments])[:-1]]
    return [
        SegmentedProfile(starts, [p[unit] for p in per_segment]) for unit in range(vehicle.n_units)
    ]


class DrivenRoad:
    """Per-unit road heights and rates on a drive: unit l sees ``profiles[l]`` at
    s(t) - d_l, with d_l = x_front - x_l [m] and s(t) the cycle's distance."""

    def __init__(self, vehicle: Vehicle, profiles: list[RoadProfile], speed: SpeedProfile):
        x = np.array([u.x for u in vehicle.units])
        if len(profiles) != x.size:
            raise InputError(f"{len(profiles)} profiles for {x.size} units")
        self.profiles = list(profiles)
        self.offsets_m = x.max() - x
        self.speed = speed

    def distances(self, t) -> np.ndarray:
        """s(t) - d_l [m], (N, nt)."""
        return self.speed.distance(t)[None, :] - self.offsets_m[:, None]

    def heights(self, t) -> np.ndarray:
        """h_l(t) [m], (N, nt)."""
        s = self.distances(t)
        return np.stack([p.height(sl) for p, sl in zip(self.profiles, s, strict=True)])

    def rates(self, t) -> np.ndarray:
        """dh_l/dt = V(t) p_l'(s(t) - d_l) [m/s], (N, nt)."""
        s = self.distances(t)
        slopes = np.stack([p.slope(sl) for p, sl in zip(self.profiles, s, strict=True)])
        return self.speed.speed(t)[None, :] * slopes


# --------------------------------------------------------------------------------------------
# The run
# --------------------------------------------------------------------------------------------


def weighted_rms(t: np.ndarray, acceleration: np.ndarray, weighting: str = "Wk") -> float:
    """ISO 2631-1 weighted r.m.s. [m/s^2] of an acceleration history [m/s^2] at times t [s].

    The history is resampled (linearly) at a uniform step of at most 2.5 ms, filtered exactly
    (first-order hold) through the weighting's state space, and averaged over the whole run.
    """
    steps = max(1, math.ceil((t[-1] - t[0]) / 2.5e-3))
    uniform = np.linspace(t[0], t[-1], steps + 1)
    a = np.interp(uniform, t, acceleration)
    A, B, C, D = weighting_realisation(weighting)
    _, x = exact_foh(A, B, a[:, None], float(uniform[1] - uniform[0]))
    a_w = x @ C.T[:, 0] + D[0, 0] * a
    return float(np.sqrt(np.mean(a_w**2)))


@dataclass(frozen=True)
class DriveRun:
    """A drive: a run on the driven road and the speed profile it followed.

    Parameters
    ----------
    run : TimeRun or NonlinearRun
        The time-domain run, with the surface under each wheel centre as its
        ``surface_heights`` [m].
    speed : SpeedProfile
        The speed profile driven [m/s over s].
    road : DrivenRoad
        The road sampled in space along the distance travelled.
    tire : {"point", "envelope"}
        The tire model the run used.
    """

    run: TimeRun | NonlinearRun
    speed: SpeedProfile
    road: DrivenRoad
    tire: str = "point"

    @property
    def t(self) -> np.ndarray:
        return self.run.t

    @property
    def distance_m(self) -> float:
        return float(self.speed.distance(self.t[-1]))

    @cached_property
    def harvested_energy_j(self) -> np.ndarray:
        """Energy collected per unit over the drive [J] (the run's ledger)."""
        return np.asarray(self.run.ledger.harvested_energy_j, dtype=float)

    @cached_property
    def rms_weighted_acceleration(self) -> float:
        """Wk-weighted r.m.s. heave acceleration at the mass centre over the drive [m/s^2]."""
        return weighted_rms(self.t, self.run.response.a[:, 0])

    def summary(self) -> dict:
        """The ``drive --json`` fields, with the store's where the vehicle has electronics and
        the clutches' (``engaged_fraction``, ``flywheel_energy_end_j``, ``clutch_events``) on
        the full vehicle."""
        total = float(self.harvested_energy_j.sum())
        km = self.distance_m / 1000.0
        validity = self.run.validity
        storage = {} if self.run.storage is None else self.run.storage.fields()
        if isinstance(self.run, NonlinearRun):
            storage |= self.run.rectifier_fields()
        return storage | {
            "distance_km": km,
            "duration_s": float(self.t[-1] - self.t[0]),
            "harvested_energy_j": self.harvested_energy_j,
            "harvested_energy_total_j": total,
            "energy_per_km_wh": total / 3600.0 / km,
            "mean_harvested_power_w": total / float(self.t[-1] - self.t[0]),
            "rms_weighted_acceleration_m_s2": self.rms_weighted_acceleration,
            "min_tire_load_n": validity.min_tire_load_n,
            "airborne_time_s": validity.airborne_time_s,
            "energy_residual_j": float(self.run.ledger.residual_j),
            "relative_energy_residual": float(self.run.ledger.relative_residual),
            "warnings": self.run.warnings,
        }

    def columns(self) -> dict[str, np.ndarray]:
        """time_s, speed_m_s, distance_m, then the run's columns (``runs``)."""
        cols = {
            "time_s": self.t,
            "speed_m_s": self.speed.speed(self.t),
            "distance_m": self.speed.distance(self.t),
        }
        run_columns = self.run.columns()
        del run_columns["time_s"]
        return cols | run_columns

    def to_csv(self, path: str | Path) -> Path:
        return write_csv(path, self.columns())


def drive(
    model: VehicleModel,
    speed: SpeedProfile,
    profiles: list[RoadProfile],
    *,
    kind: str = "linear",
    tire: str = "point",
    rtol: float = DRIVE_RTOL,
    progress: bool | None = None,
) -> DriveRun:
    """Drive ``model`` through the speed profile on ``profiles`` (one per unit, in space).

    Parameters
    ----------
    model : VehicleModel
        The vehicle (its units' ``tire_radius`` [m] for ``tire="envelope"``).
    speed : SpeedProfile
        V(t) [m/s].
    profiles : list of RoadProfile
        The surface along each unit's track [m]; it must cover the distance plus wheelbase.
    kind : {"linear", "nonlinear"}
        The model: exact first-order hold at the step ds / V_max, or the full vehicle (CVODES
        on the samples that follow the speed, relative tolerance ``rtol``).
    tire : {"point", "envelope"}
        Point contact, or the rigid-ring envelope of each profile (``roads.envelope``).
    rtol : float
        Relative tolerance of the nonlinear integration (default ``DRIVE_RTOL`` = 1e-6).
    progress : bool or None
        Show a tqdm bar on stderr (None: only on a terminal).

    Returns
    -------
    DriveRun

    Raises
    ------
    InputError
        On bad arguments, a failed integration, or a ledger that does not close.
    """
    from tqdm import tqdm

    if kind not in MODELS:
        raise InputError(f"model must be one of {MODELS}, got {kind!r}")
    if tire not in TIRE_MODELS:
        raise InputError(f"tire must be one of {TIRE_MODELS}, got {tire!r}")
    vehicle = model.vehicle
    seen = DrivenRoad(vehicle, tire_profiles(vehicle, profiles, tire), speed)
    surface = DrivenRoad(vehicle, profiles, speed)
    if kind == "nonlinear":
        t = speed.sample_times()
    else:
        dt = ROAD_DX / float(speed.speed_m_s.max())
        t = np.linspace(0.0, speed.duration, math.ceil(speed.duration / dt) + 1)
    width = 4 * (2 * model.n_dofs + model.n_units) + 14 * model.n_units
    errors.check_memory(
        8.0 * t.size * width,
        f"a drive of {t.size:.3g} samples ({speed.duration:g} s)",
        "drive a shorter cycle",
    )
    h, h_dot = seen.heights(t).T, seen.rates(t).T
    bar = tqdm(
        total=round(speed.duration),
        unit=" s",
        desc=f"drive {speed.name} ({kind})",
        disable=None if progress is None else not progress,
        dynamic_ncols=True,
    )
    # At rest in equilibrium on the initial road heights, as ``runs.run_road``.
    q0 = quasi_static_gain(model) @ h[0] if np.any(h[0]) else None
    under_wheels = surface.heights(t).T
    top_speed = float(speed.speed_m_s.max())
    simulated = [0.0]

    def advance(seconds: float) -> None:  # the bar counts whole seconds of the cycle
        simulated[0] += seconds
        bar.update(round(simulated[0]) - bar.n)

    # The run's matrix products are small: BLAS threads only wait on each other (measured: 16 %
    # less CPU time single-threaded on a 200 s piece of the UDDS).
    with bar, threadpool_limits(1):
        if kind == "nonlinear":
            static = checked_static_state(model)
            response = simulate_nonlinear(
                model,
                t,
                h,
                h_dot,
                q0=q0,
                rtol=rtol,
                static=static,
                ledger_tol=DRIVE_LEDGER_TOL,
                chunks=math.ceil(speed.duration / PROGRESS_SECONDS),
                progress=advance,
            )
            run = NonlinearRun(model, top_speed, response, speed.name, under_wheels)
        else:
            response = simulate(model, h, h_dot, dt=float(t[1] - t[0]), method="exact", q0=q0)
            run = TimeRun(model, top_speed, response, speed.name, under_wheels)
            advance(speed.duration)
    return DriveRun(run, speed, seen, tire)

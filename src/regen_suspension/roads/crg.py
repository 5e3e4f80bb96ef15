"""OpenCRG road surfaces as road inputs, evaluated by the OpenCRG C API (``pycrg`` bindings).

Road co-ordinates are the OpenCRG ones: u [m] along the reference line and v [m] across it,
positive to the left (like y in ISO 8855). A vehicle drives along the reference line at speed
V [m/s] with its mass centre at the lateral offset V0 [m]; unit l (body position x_l, y_l)
is at

    u_l(t) = U0 + V (t - tau_l),   v_l = V0 + y_l,   tau_l = (x_front - x_l) / V,

so the front-most unit is at U0 at t = 0 and s = u - U0 is the distance of ``roads``.

Heights come from the OpenCRG evaluator (bilinear in the elevation grid, plus the reference
line's elevation and banking), after the file's own modifiers. By default the reference line's
slope and banking are removed, so that a ride input is the surface, not the hill:

    h(u, v) = z(u, v) - [z_ref(u, v) - z_ref(u_min, 0)],

with z_ref the same file evaluated with its grid scaled to zero (the OpenCRG modifier
``scale_z_grid = 0``): only the grid relative to the reference line remains, at the height the
file's modifiers give the start of the reference line (OpenCRG's default modifiers put the
surface there at z = 0). ``keep_reference=True`` uses z(u, v) as it is.

Rates: along a track the evaluator is linear in u between two cross sections (bilinear grid,
linearly interpolated reference line and banking), so dh/ds is the slope of the chord over the
cross-section interval that contains u, the derivative of exactly the interpolation used. Every
evaluation checks that linearity; the file options that break it (smoothing zones
``border_smooth_ubeg``/``uend``, the step of ``border_mode_u = 1`` at the surface's end) are
refused with a message.

Border modes: those the file declares in ``$ROAD_CRG_OPTS`` (``border_mode_u``,
``border_mode_v``). In a direction for which the file declares none, positions outside the
surface are errors, not OpenCRG's default of keeping the border value.
"""

from __future__ import annotations

import math
import weakref
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InputError
from .profiles import unit_delays

# Largest |height| [m] accepted from a surface: above any road on Earth, far below the
# ~1e38 that a damaged single-precision binary file gives.
MAX_HEIGHT_M = 1.0e4
# Largest |height| [m] of the grid about its reference line, and largest slope between
# neighbouring grid points: a measured road (kerbs, potholes, Belgian blocks: slopes up to ~3
# at 1 cm) stays far inside both; a damaged value (a 9999 m spike) does not.
MAX_RELIEF_M = 10.0
MAX_SLOPE = 50.0
# Tolerance [m] of positions at the surface's edges, and relative tolerance of the check that
# the evaluator is linear along u between cross sections (rounding only: it is exact).
_EDGE_TOL = 1e-9
_LINEAR_RTOL = 1e-9


class CrgError(InputError):
    """A CRG file or a road on it that cannot be used; the message names the file."""


def _pycrg():
    try:
        import pycrg
    except ImportError:
        raise CrgError(
            "OpenCRG roads need the pycrg bindings: pip install 'regen-suspension[crg]'"
        ) from None
    return pycrg


class CrgSurface:
    """An OpenCRG file opened for evaluation: ``heights(u, v)`` [m] at road co-ordinates [m].

    Open it with :meth:`open` (preferably in a ``with`` block); ``close`` releases the OpenCRG
    data. ``u_range``, ``v_range`` [m] are the grid's extent, ``du`` [m] its cross-section
    spacing, ``border_u``/``border_v`` whether the file declares a border mode in that
    direction (then positions outside the surface follow it).

    Parameters
    ----------
    path : pathlib.Path
        The CRG file.
    full, reference : pycrg data set
        The surface with and without its reference line's heights (reference None: not kept
        apart).
    keep_reference : bool
        Heights include the reference line's elevation (else relative to it).
    border : dict
        The file's border-mode options.
    """

    def __init__(self, path: Path, full, reference, keep_reference: bool, border: dict):
        self.path = path
        self.keep_reference = keep_reference
        self._datasets = tuple(d for d in (full, reference) if d is not None)
        self._full = full.create_contact_point()
        self._reference = None if reference is None else reference.create_contact_point()
        self.u_range = tuple(float(x) for x in full.u_range())
        self.v_range = tuple(float(x) for x in full.v_range())
        self.du = float(full.increments()[0])
        self.long_sections = full.grid().v
        pycrg = _pycrg()
        for cp in (self._full, self._reference):
            if cp is None:
                continue
            for option, mode in border.items():
                cp.option_set_int(option, pycrg.BORDER_MODE_NONE if mode is None else mode)
        self.border_u = border[pycrg.CP_OPTION_BORDER_MODE_U] is not None
        self.border_v = border[pycrg.CP_OPTION_BORDER_MODE_V] is not None
        # z_ref(u_min, 0): the reference line's elevation at its start.
        self._reference_start = 0.0 if reference is None else float(reference.grid().ref_z[0])
        self._finalizer = weakref.finalize(self, _close, self._datasets)

    @classmethod
    def open(cls, path: str | Path, *, keep_reference: bool = False) -> CrgSurface:
        """Load ``path`` with its modifiers; raise CrgError if OpenCRG cannot use it."""
        pycrg = _pycrg()
        path = Path(path)
        if not path.is_file():
            raise CrgError(f"{path}: no such CRG file")
        unusable = (pycrg.OpenCRGError, ValueError, UnicodeDecodeError)
        try:
            header = pycrg.read_header(path)
        except unusable as err:
            raise CrgError(f"{path}: not a usable OpenCRG file: {err}") from None
        options = header.options or {}
        for key in ("border_smooth_ubeg", "border_smooth_uend"):
            if key in options:
                raise CrgError(
                    f"{path}: option {key} smooths the surface's ends non-linearly in u; "
                    "remove it (road rates follow the evaluator's linear interpolation)"
                )
        border = {
            pycrg.CP_OPTION_BORDER_MODE_U: _border_mode(path, options, "border_mode_u"),
            pycrg.CP_OPTION_BORDER_MODE_V: _border_mode(path, options, "border_mode_v"),
        }
        if border[pycrg.CP_OPTION_BORDER_MODE_U] == pycrg.BORDER_MODE_EX_ZERO:
            raise CrgError(
                f"{path}: border_mode_u = 1 (zero beyond the ends) puts a step in the road "
                "where it ends; use another border mode"
            )
        _check_formatted_numbers(path)
        datasets = []
        try:
            datasets.append(pycrg.DataSet.open(path))
            if not keep_reference:
                datasets.append(pycrg.DataSet.open(path))
                datasets[1].modifier_set_double(pycrg.MOD_SCALE_Z, 0.0)
                datasets[1].modifiers_apply()
        except unusable as err:
            _close(datasets)
            raise CrgError(f"{path}: not a usable OpenCRG file: {err}") from None
        full, reference = datasets[0], (datasets[1] if len(datasets) > 1 else None)
        du = float(full.increments()[0])
        (u0, u1) = (float(x) for x in full.u_range())
        if not (math.isfinite(du) and du > 0.0 and u1 > u0):
            _close(datasets)
            raise CrgError(
                f"{path}: REFERENCE_LINE_INCREMENT must be > 0 m and the surface longer than "
                f"one cross section, got an increment of {du:g} m over u in [{u0:g}, {u1:g}] m"
            )
        try:
            _check_plausible(path, full.grid())
        except CrgError:
            _close(datasets)
            raise
        return cls(path, full, reference, keep_reference, border)

    def close(self) -> None:
        self._finalizer()

    def __enter__(self) -> CrgSurface:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _evaluate(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        z = self._full.uv_to_z_many(u, v)
        if self._reference is not None:
            z = z - (self._reference.uv_to_z_many(u, v) - self._reference_start)
        return z

    def heights(self, u: ArrayLike, v: ArrayLike) -> np.ndarray:
        """h(u, v) [m] (see the module docstring), checked: finite and |h| <= MAX_HEIGHT_M."""
        u, v = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(v, dtype=float))
        z = self._evaluate(u, v)
        bad = ~(np.abs(z) <= MAX_HEIGHT_M)
        if np.any(bad):
            i = np.flatnonzero(bad.ravel())[0]
            ui, vi, zi = u.ravel()[i], v.ravel()[i], z.ravel()[i]
            where = f"{self.path}: at (u, v) = ({ui:.6g}, {vi:.6g}) m"
            if not self._inside(ui, vi):
                raise CrgError(f"{where} is outside the surface {self._extent()}")
            if math.isnan(zi):
                raise CrgError(f"{where} the surface has no height (NaN in the grid)")
            raise CrgError(f"{where} the height is {zi:.6g} m, which no road has (a damaged file?)")
        return z

    def _inside(self, u: float, v: float) -> bool:
        (u0, u1), (v0, v1) = self.u_range, self.v_range
        in_u = self.border_u or u0 - _EDGE_TOL <= u <= u1 + _EDGE_TOL
        return in_u and (self.border_v or v0 - _EDGE_TOL <= v <= v1 + _EDGE_TOL)

    def _extent(self) -> str:
        (u0, u1), (v0, v1) = self.u_range, self.v_range
        return f"u in [{u0:g}, {u1:g}] m, v in [{v0:g}, {v1:g}] m"

    def cross_sections(self) -> np.ndarray:
        """u [m] of the grid's cross sections."""
        (u0, u1), du = self.u_range, self.du
        return u0 + du * np.arange(round((u1 - u0) / du) + 1)

    def track(self, u_start: float, v: float) -> CrgTrack:
        """The road profile along the line v = const, distance s measured from u = u_start."""
        return CrgTrack(self, u_start, v)


# Field widths of the formatted (text) data formats; the binary ones (KRBI, KDBI) are not text.
_FORMATTED_WIDTHS = {"LRFI": 10, "LDFI": 20}


def _check_formatted_numbers(path: Path) -> None:
    """Name the first token of a text data block that is not a number (OpenCRG reads such a
    token silently as a missing height); NaN placeholders start with ``*``."""
    with open(path, "rb") as f:
        raw = f.read()
    head, sep, data = raw.partition(b"\n$$$$")
    format_line = next((ln for ln in head.splitlines() if ln.startswith(b"#:")), b"#:KRBI")
    width = _FORMATTED_WIDTHS.get(format_line[2:6].decode("latin-1").upper())
    if width is None or not sep:
        return
    first_line = head.count(b"\n") + 2  # the separator line, then the data
    for number, record in enumerate(data.split(b"\n")[1:], first_line + 1):
        record = record.rstrip(b"\r")
        for start in range(0, len(record), width):
            token = record[start : start + width].strip()
            if not token or token.startswith(b"*"):
                continue
            try:
                float(token)
            except ValueError:
                shown = token.decode("latin-1")
                raise CrgError(
                    f"{path}, line {number}: {shown!r} in the data block is not a number "
                    f"(a missing height is written with a leading '*')"
                ) from None


def _check_plausible(path: Path, grid) -> None:
    """Refuse a grid whose height about the reference line or whose slope between neighbouring
    points no road has (MAX_RELIEF_M, MAX_SLOPE), naming the position."""
    z = np.asarray(grid.elevation, dtype=float)  # (cross sections, long sections)
    u, v = np.asarray(grid.u, dtype=float), np.asarray(grid.v, dtype=float)
    relief = np.where(np.isnan(z), 0.0, np.abs(z))
    i, j = np.unravel_index(np.argmax(relief), z.shape)
    if relief[i, j] > MAX_RELIEF_M:
        raise CrgError(
            f"{path}: at (u, v) = ({u[i]:.6g}, {v[j]:.6g}) m the height is {z[i, j]:.6g} m about "
            f"the reference line, which no road has (limit {MAX_RELIEF_M:g} m; a damaged file?)"
        )
    for axis, positions, name in ((0, u, "u"), (1, v, "v")):
        if z.shape[axis] < 2:
            continue
        spacing = np.diff(positions)
        shape = [1, 1]
        shape[axis] = spacing.size
        slope = np.abs(np.diff(z, axis=axis)) / np.abs(spacing).reshape(shape)
        slope = np.where(np.isnan(slope), 0.0, slope)
        i, j = np.unravel_index(np.argmax(slope), slope.shape)
        if slope[i, j] > MAX_SLOPE:
            raise CrgError(
                f"{path}: at (u, v) = ({u[i]:.6g}, {v[j]:.6g}) m the slope to the next grid "
                f"point along {name} is {slope[i, j]:.3g}, which no road has (limit "
                f"{MAX_SLOPE:g}; a damaged file?)"
            )


def _close(datasets) -> None:
    for dataset in datasets:
        dataset.close()


def _border_mode(path: Path, options: dict, key: str) -> int | None:
    """The file's border mode (an OpenCRG BORDER_MODE_* value), None if it declares none."""
    if key not in options:
        return None
    value = options[key]
    if not (isinstance(value, float) and value.is_integer() and 0 <= value <= 4):
        raise CrgError(f"{path}: {key} = {value!r} is not an OpenCRG border mode (0..4)")
    return None if value == 0 else int(value)


class CrgTrack:
    """Road profile along v = const of an OpenCRG surface: s [m] -> u = u_start + s.

    ``height`` is the surface's height [m]; ``slope`` [1] the chord slope over the
    cross-section interval containing u (the evaluator is linear there; checked).

    Parameters
    ----------
    surface : CrgSurface
        The open surface.
    u_start : float
        u at s = 0 [m].
    v : float
        Lateral co-ordinate of the track [m].
    """

    def __init__(self, surface: CrgSurface, u_start: float, v: float):
        self.surface = surface
        self.u_start = float(u_start)
        self.v = float(v)

    def _cell(self, s: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """u, and the heights at the two cross sections bracketing it."""
        surface = self.surface
        u = self.u_start + np.asarray(s, dtype=float)
        first = surface.u_range[0] + surface.du * np.floor((u - surface.u_range[0]) / surface.du)
        ends = surface.heights(np.stack([first, first + surface.du]), self.v)
        return u, first, ends

    def height(self, s: ArrayLike) -> np.ndarray:
        u, first, (h0, h1) = self._cell(s)
        h = self.surface.heights(u, self.v)
        chord = h0 + (u - first) * ((h1 - h0) / self.surface.du)
        off = np.abs(h - chord) > _LINEAR_RTOL * np.maximum(1.0, np.abs(h))
        if np.any(off):
            i = np.flatnonzero(off.ravel())[0]
            raise CrgError(
                f"{self.surface.path}: at (u, v) = ({u.ravel()[i]:.6g}, {self.v:.6g}) m the "
                "evaluated surface is not linear between cross sections, so its rate is "
                "undefined (a step where a border mode repeats or reflects a surface whose "
                "ends differ?)"
            )
        return h

    def slope(self, s: ArrayLike) -> np.ndarray:
        _, _, (h0, h1) = self._cell(s)
        return (h1 - h0) / self.surface.du


def default_start(surface: CrgSurface, x_positions: ArrayLike) -> float:
    """U0 [m] that puts the rear-most unit on the surface's first cross section at t = 0."""
    x = np.asarray(x_positions, dtype=float)
    return surface.u_range[0] + float(x.max() - x.min())


def crg_tracks(
    surface: CrgSurface,
    x_positions: ArrayLike,
    y_positions: ArrayLike,
    speed: float,
    duration: float,
    *,
    start: float | None = None,
    offset: float = 0.0,
) -> list[CrgTrack]:
    """The profile under each unit of a vehicle on an OpenCRG surface: unit l at (U0 + s, V0 + y_l).

    Parameters
    ----------
    surface : CrgSurface
        The open surface.
    x_positions, y_positions : array_like, shape (N,)
        Unit positions in body axes [m].
    speed : float
        Speed V [m/s].
    duration : float
        Duration T of the run [s] (0 <= t <= T).
    start : float, optional
        U0 [m]; default :func:`default_start`.
    offset : float
        V0 [m].

    Returns
    -------
    list of CrgTrack
        One track per unit (met with the delays of the unit positions).

    Raises
    ------
    CrgError
        Saying what to change, if a unit would leave the surface in a direction the file
        declares no border mode for.
    """
    x = np.asarray(x_positions, dtype=float)
    y = np.asarray(y_positions, dtype=float)
    if start is None:
        start = default_start(surface, x)
    for name, value in (("--crg-start", start), ("--crg-offset", offset)):
        if not math.isfinite(value):
            raise CrgError(f"{name} must be finite, got {value}")
    delays = unit_delays(x, speed)
    (u_min, u_max), (v_min, v_max) = surface.u_range, surface.v_range
    path = surface.path
    if not surface.border_u:
        rear = start - speed * delays.max()
        if rear < u_min - _EDGE_TOL:
            raise CrgError(
                f"{path}: at t = 0 the rear-most unit is at u = {rear:.6g} m, before the "
                f"surface starts (u = {u_min:g} m); use --crg-start >= "
                f"{default_start(surface, x):.6g}"
            )
        front = start + speed * duration
        if front > u_max + _EDGE_TOL:
            raise CrgError(
                f"{path}: the front-most unit reaches the end of the surface (u = {u_max:g} "
                f"m) at t = {(u_max - start) / speed:.6g} s, before the run ends at "
                f"{duration:g} s; shorten --duration, lower --speed or start earlier"
            )
    v = offset + y
    if not surface.border_v:
        for i, vl in enumerate(v, 1):
            if not v_min - _EDGE_TOL <= vl <= v_max + _EDGE_TOL:
                raise CrgError(
                    f"{path}: unit {i} runs at v = {vl:.6g} m, outside the surface's width "
                    f"[{v_min:g}, {v_max:g}] m, and the file declares no border_mode_v; "
                    "change --crg-offset"
                )
    return [surface.track(start, vl) for vl in v]

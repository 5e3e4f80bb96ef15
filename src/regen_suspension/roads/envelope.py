"""The tire as a rigid ring: the geometric envelope of a road profile.

A point-contact tire follows the surface h(x) [m] under the wheel centre. A rigid ring of
radius R [m] rolling on the surface rests on its highest point within reach, so its centre is
at height z_e(x_c) + R with

    z_e(x_c) = max over |x - x_c| <= R of [h(x) + sqrt(R^2 - (x - x_c)^2)] - R,

the profile the tire spring then feels (first-order enveloping: a real tire also deflects
over the obstacle, which a tandem-cam or flexible-ring model would capture, so this envelope
is stiffer than a real tire's). Its slope is exact: with x* the contact point,
dz_e/dx_c = (x* - x_c) / sqrt(R^2 - (x* - x_c)^2) (Danskin's theorem), which is h'(x*) on a
smooth surface. On a road whose wavelengths are long against R, x* is close to x_c and
z_e = h + O(R h'^2): the point-contact result comes back.

Computation: for each centre, the best of a grid of candidate contact points across the
window, then a golden-section search on the bracket around it (to 1e-12 m), on the profile's
own ``height``. That search needs a value that is unimodal on the bracket: true at kinks,
not at a jump, so a profile with jumps lists them (``edges`` [m]) and each edge within reach
is a candidate too, from either side.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .. import errors
from ..errors import InputError
from .profiles import Flat, RoadProfile, SampledProfile

TIRE_MODELS = ("point", "envelope")
"""``point``: the surface under the wheel centre (the paper); ``envelope``: the rigid ring."""
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
_TOLERANCE = 1e-12  # m, width of the final bracket on the contact point
_RECENT = 4  # queries remembered


class EnvelopedProfile:
    """The rigid-ring envelope z_e (``height``) and its exact slope of ``surface`` [m].

    Parameters
    ----------
    surface : RoadProfile
        The road h(x) [m] along the track.
    radius : float
        The ring's (tire's) radius R [m], > 0.
    grid : int
        Candidate contact points across the window 2R (default: a sample spacing of at most
        a quarter of a sampled profile's, and at least 64).
    """

    def __init__(self, surface: RoadProfile, radius: float, grid: int | None = None):
        self.surface = surface
        self.radius = errors.positive("tire_radius", radius, "m")
        if grid is None:
            grid = 64
            if isinstance(surface, SampledProfile):
                spacing = float(np.min(np.diff(surface.distance)))
                grid = max(grid, math.ceil(8.0 * self.radius / spacing))
        self._offsets = np.linspace(-self.radius, self.radius, int(grid) + 1)
        # The last few queries (heights and then rates ask for the same centres; units on
        # the same track ask in turn).
        self._recent: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    def centre_height(self, s: ArrayLike) -> np.ndarray:
        """The surface under the wheel centre, h(s) [m] (what a point contact would feel)."""
        return self.surface.height(s)

    def _ring(self, x: np.ndarray, centre: np.ndarray) -> np.ndarray:
        """h(x) + sqrt(R^2 - (x - x_c)^2): the centre height the point x would hold [m]."""
        r = self.radius
        return self.surface.height(x) + np.sqrt(np.maximum(r * r - (x - centre) ** 2, 0.0))

    def contact(self, s: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(x*, z_e + R) per centre s [m]: the contact point and the ring centre's height."""
        s = np.asarray(s, dtype=float)
        for query, x_star, top in self._recent:
            if query.shape == s.shape and np.array_equal(query, s):
                return x_star, top
        flat = s.ravel()
        best_x = np.empty_like(flat)
        best = np.empty_like(flat)
        # Blocks keep the candidate table (centres x grid) to a few MB.
        block = max(1, 2**18 // self._offsets.size)
        for start in range(0, flat.size, block):
            part = slice(start, start + block)
            best_x[part], best[part] = self._refine(flat[part])
        x_star, top = best_x.reshape(s.shape), best.reshape(s.shape)
        self._recent = [*self._recent[-(_RECENT - 1) :], (s.copy(), x_star, top)]
        return x_star, top

    def _refine(self, centre: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        candidates = centre[:, None] + self._offsets[None, :]
        values = self._ring(candidates, centre[:, None])
        j = np.argmax(values, axis=1)
        step = self._offsets[1] - self._offsets[0]
        lower = np.maximum(centre + self._offsets[j] - step, centre - self.radius)
        upper = np.minimum(centre + self._offsets[j] + step, centre + self.radius)
        # Golden-section search for the largest value on [lower, upper] (unimodal there).
        c = upper - _GOLDEN * (upper - lower)
        d = lower + _GOLDEN * (upper - lower)
        fc, fd = self._ring(c, centre), self._ring(d, centre)
        width = float(np.max(upper - lower))
        for _ in range(max(1, math.ceil(math.log(width / _TOLERANCE) / -math.log(_GOLDEN)))):
            left = fc >= fd  # the maximum is in [lower, d]
            upper = np.where(left, d, upper)
            lower = np.where(left, lower, c)
            reach = _GOLDEN * (upper - lower)
            new = np.where(left, upper - reach, lower + reach)
            f_new = self._ring(new, centre)
            c, d, fc, fd = (
                np.where(left, new, d),
                np.where(left, c, new),
                np.where(left, f_new, fd),
                np.where(left, fc, f_new),
            )
        # The best of the searched point, the grid's best and the edges (both sides of each).
        best_x = np.where(fc >= fd, c, d)
        best = np.maximum(fc, fd)
        candidates = [(centre + self._offsets[j], values[np.arange(centre.size), j])]
        for edge in getattr(self.surface, "edges", ()):
            for x in (edge, np.nextafter(edge, -np.inf)):
                at = np.full_like(centre, x)
                reach = np.abs(at - centre) <= self.radius
                candidates.append((at, np.where(reach, self._ring(at, centre), -np.inf)))
        for x, value in candidates:
            better = value > best
            best_x, best = np.where(better, x, best_x), np.where(better, value, best)
        return best_x, best

    def height(self, s: ArrayLike) -> np.ndarray:
        """z_e(s) [m]."""
        return self.contact(s)[1] - self.radius

    def slope(self, s: ArrayLike) -> np.ndarray:
        """dz_e/ds [1] = (x* - s) / sqrt(R^2 - (x* - s)^2).

        Raises
        ------
        InputError
            Where the contact point is at the end of the window (a rise of R or more).
        """
        s = np.asarray(s, dtype=float)
        x_star, _ = self.contact(s)
        gap = x_star - s
        r = self.radius
        below = np.sqrt(np.maximum(r * r - gap**2, 0.0))
        # A contact at the window's end (slope beyond 1e6) is a wall, not a road.
        if np.any(below <= 1e-6 * r):
            where = float(np.ravel(s)[np.argmin(np.ravel(below))])
            raise InputError(
                f"at s = {where:.6g} m the tire (radius {r:g} m) meets a rise as high as its "
                "radius: its envelope climbs vertically; the rigid-ring model does not apply"
            )
        return gap / below


def tire_profiles(vehicle, profiles: list[RoadProfile], tire: str) -> list[RoadProfile]:
    """The profile each unit's tire feels: ``profiles`` (point) or their rigid-ring envelope
    at each unit's ``tire_radius`` [m] (envelope). An even road stays even."""
    if tire not in TIRE_MODELS:
        raise InputError(f"tire must be one of {TIRE_MODELS}, got {tire!r}")
    if tire == "point":
        return list(profiles)
    seen: dict[tuple[int, float], RoadProfile] = {}
    out = []
    for unit, profile in zip(vehicle.units, profiles, strict=True):
        if unit.tire_radius is None:
            raise InputError(
                f'--tire envelope needs tire_radius for every unit; unit "{unit.name}" has none '
                "(add tire_radius = R in metres to its [[unit]] table)"
            )
        if isinstance(profile, Flat):
            out.append(profile)
            continue
        key = (id(profile), unit.tire_radius)
        if key not in seen:
            seen[key] = EnvelopedProfile(profile, unit.tire_radius)
        out.append(seen[key])
    return out

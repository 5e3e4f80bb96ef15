"""The designs of a sweep: parameter values for any block of design ids.

Design ids are 0..n_designs-1 and stable: the same spec gives the same design for the same id
whichever chunk or machine evaluates it.

- grid: every combination of the parameters' levels, in C order over the parameters in file
  order (the last parameter varies fastest). A range/scale gives ``points`` evenly spaced
  levels, both ends included.
- lhs / sobol: ``samples`` points of a scrambled Latin hypercube / Sobol sequence in [0, 1)^d
  (``scipy.stats.qmc``, seeded), one dimension per parameter in file order. A range/scale
  maps u to low + u (high - low); a list takes level floor(u * n_levels), so each of its
  levels gets an equal share.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.stats import qmc

from ...errors import InputError
from .spec import Parameter, SweepSpec, _grid_size


@lru_cache(maxsize=4)
def _unit_cube(method: str, d: int, n: int, seed: int) -> np.ndarray:
    """(n, d) points in [0, 1)^d, read-only (cached: a sweep asks for many blocks of it)."""
    engine = {"lhs": qmc.LatinHypercube, "sobol": qmc.Sobol}[method](d, rng=seed)
    points = engine.random(n)
    points.flags.writeable = False
    return points


def _grid_values(p: Parameter, index: np.ndarray) -> np.ndarray:
    """Levels ``index`` of the parameter's grid, without building all of them (a grid may
    have 10^9 points): bitwise ``np.linspace(lo, hi, points)[index]`` for range/scale."""
    if not p.continuous:
        return np.asarray(p.levels)[index]
    lo, hi = p.bounds
    if p.points == 1:
        return np.full(index.shape, lo, dtype=float)
    values = index.astype(float) * ((hi - lo) / (p.points - 1)) + lo  # as np.linspace
    values[index == p.points - 1] = hi
    return values


def _from_unit(p: Parameter, u: np.ndarray) -> np.ndarray:
    if p.continuous:
        lo, hi = p.bounds
        return lo + u * (hi - lo)
    levels = np.asarray(p.levels)
    index = np.minimum((u * len(levels)).astype(np.int64), len(levels) - 1)
    return levels[index]


def design_columns(spec: SweepSpec, ids: range) -> dict[str, np.ndarray]:
    """Parameter name -> values (float64, or str for road_class) of designs ``ids``."""
    if ids.step != 1 or ids.start < 0 or ids.stop > spec.n_designs:
        raise InputError(f"design ids must be a contiguous block of 0..{spec.n_designs - 1}")
    params = spec.parameters
    if spec.sampling.method == "grid":
        shape = [_grid_size(p) for p in params]
        index = np.unravel_index(np.arange(ids.start, ids.stop), shape)
        return {p.name: _grid_values(p, i) for p, i in zip(params, index, strict=True)}
    s = spec.sampling
    cube = _unit_cube(s.method, len(params), s.samples, s.seed)[ids.start : ids.stop]
    return {p.name: _from_unit(p, cube[:, j]) for j, p in enumerate(params)}

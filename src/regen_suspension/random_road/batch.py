"""Random-road metrics of many designs at once: :mod:`regen_suspension.random_road`, batched.

The per-design reference (``random_road.random_road_response``) builds python-control
systems and calls ``control.lyap`` on road -> vehicle -> Wk in series: a few ms per design.
A sweep needs the same numbers for 10^5 designs, so this module solves the same Lyapunov
equation for a stack of designs with numpy, from the same pieces: the generated matrices
(``batch.batch_matrices``, ``batch.batch_state_space``), the quasi-static vehicle realisation of
:mod:`regen_suspension.model.state_space`, the road model of ``random_road.road_system`` and the
ISO 2631-1 Wk filter of ``comfort.iso2631_weighting``.

The series system is block lower-triangular in the state order [road, vehicle, filter]; only
the vehicle block changes from design to design. The road model depends on the speed only
through its time scale (band corners n V, coherence corner x_c V / B), so one
``road_system`` call at 1 m/s serves every speed: at V it is (V A, V B, C, D). The series
system's eigenvectors follow from the blocks' own: a mode (s, v) of one block extends into
the blocks it drives through their resolvents (s I - A_j)^-1 (coupling), each a diagonal
scaling in that block's eigenbasis. With A = V diag(lambda) V^-1 and G = V^-1 B, the
covariance is P = V X V^H with X_ij = -q (G G^H)_ij / (lambda_i + conj(lambda_j)), and each
output variance is Re(y X y^H), y = c V. Cost per design: one 2(3+N) eigendecomposition and
a few small products. Every operation acts on each design separately (stacked LAPACK/BLAS
calls, elementwise arithmetic), so a design's numbers do not depend on the other designs in
the batch.

The modal form is accurate to about cond(V) * eps. Designs whose vehicle eigenvector matrix is
ill-conditioned (cond_1 > ``tolerances.MAX_CONDITION``, e.g. a nearly critically damped mode)
or whose modes nearly coincide with a road or filter mode, whole road models whose own
eigenvectors are ill-conditioned, and the cases the fast path does not cover
(``wheelbase_delay``: its Pade order depends on the speed; RL-circuit harvesters) are computed
by the per-design reference instead, so no design gets a number of lower accuracy.

Outputs follow ``random_road.random_road_response`` (damper harvesters): per-unit mean
harvester dissipation C_l E[(Z_l' - z_l')^2] [W] and harvested power (times R/(R + r)),
their total, RMS body heave/roll/pitch acceleration, Wk-weighted RMS heave acceleration at
the mass centre, RMS suspension travel and RMS elastic dynamic tire load per unit; inf where
the reference reports the quantity as unbounded (e.g. travel under the warp of independent
tracks with an unbanded ISO 8608 road).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..errors import IllConditionedError, InputError
from ..model import VehicleModel
from ..model.batch import (
    DesignBatch,
    batch_matrices,
    batch_output_matrices,
    batch_state_space,
    unit_column,
)
from ..numerics.comfort import iso2631_weighting
from ..vehicle import Vehicle
from . import tolerances
from .covariance import exact_zero_product
from .metrics import random_road_response
from .road_model import road_system
from .spec import FIT_BAND_HZ, RoadOptions, RoadSpec
from .tolerances import MIN_GAP, STATIC_RTOL

__all__ = ["FIELDS", "RoadOptions", "batch_random_road", "random_road_metrics"]

FIELDS = (
    "harvested_power_w",
    "harvested_power_total_w",
    "harvester_dissipation_w",
    "rms_body_acceleration_m_s2",
    "rms_weighted_acceleration_m_s2",
    "rms_suspension_travel_m",
    "rms_tire_load_n",
)
"""Keys of the dict :func:`random_road_metrics` returns."""


@dataclass(frozen=True)
class _Modal:
    """Eigendecomposition of a fixed block: eigenvalues, V, V^-1, real (A, B, C, D)."""

    lam: np.ndarray
    V: np.ndarray
    Vinv: np.ndarray
    ok: bool

    @classmethod
    def of(cls, A: np.ndarray) -> _Modal:
        if A.shape[0] == 0:
            empty = np.zeros((0, 0), dtype=complex)
            return cls(np.zeros(0, dtype=complex), empty, empty, True)
        lam, V = np.linalg.eig(A)
        V = V.astype(complex)
        Vinv = np.linalg.inv(V)
        return cls(lam.astype(complex), V, Vinv, _cond1(V, Vinv) <= tolerances.MAX_CONDITION)


def _cond1(V: np.ndarray, Vinv: np.ndarray) -> np.ndarray:
    """1-norm condition number of each matrix of a stack (or one matrix)."""
    return np.abs(V).sum(axis=-2).max(axis=-1) * np.abs(Vinv).sum(axis=-2).max(axis=-1)


@lru_cache(maxsize=1)
def _weighting() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, _Modal]:
    W = iso2631_weighting("Wk")
    Aw, Bw, Cw, Dw = (np.asarray(m, dtype=float) for m in (W.A, W.B, W.C, W.D))
    if np.any(Dw != 0.0):
        raise AssertionError("the Wk realisation is expected to be strictly proper")
    return Aw, Bw, Cw, Dw, _Modal.of(Aw)


# Generated linear outputs of the batched metrics, in the order of the variances.
_OUTPUTS = ("travel_rate", "travel", "tire_spring_load")


def _vehicle_blocks(batch: DesignBatch, rows: np.ndarray) -> dict[str, np.ndarray]:
    """Quasi-static vehicle realisation (statespace, coordinates="quasi_static"), stacked.

    Returns A (n, 2d, 2d) and B_hd (n, 2d, N) (road velocities in), and for the outputs
    [heave_acc, roll_acc, pitch_acc, travel_rate_1..N, travel_1..N, tire_load_1..N]:
    C (n, 3 + 3N, 2d) on the state deviation, D_h (n, 3 + 3N, N) on road heights and D_hd
    (n, 3 + 3N, N) on road velocities. Only the body accelerations can have road-velocity
    feedthrough: an inertance couples the body to the unsprung masses, on which the tire
    damping acts (travel rates and travel are states; the tire load is its elastic part
    k_l (h_l - z_l)).
    """
    N = batch.base.n_units
    d = 3 + N
    p = batch.p[rows]
    mats = batch_matrices(N, p, names=("K", "K_road"))
    A, B = batch_state_space(N, p)
    G = np.linalg.solve(mats["K"], mats["K_road"])  # static response to road heights
    E = np.concatenate([G, np.zeros_like(G)], axis=1)
    out = batch_output_matrices(N, p, names=_OUTPUTS)
    C = np.concatenate([A[:, d : d + 3, :], *(out[name][0] for name in _OUTPUTS)], axis=1)
    # Feedthrough of road heights (columns :N) and road velocities (N:): accelerations from
    # the rows of B, the rest from the generated outputs (no velocity feedthrough there).
    D_direct = np.concatenate([B[:, d : d + 3, :N], *(out[k][1][:, :, :N] for k in _OUTPUTS)], 1)
    D_h = C @ E + D_direct
    scale = np.abs(C) @ np.abs(E) + np.abs(D_direct)
    D_h[np.abs(D_h) <= STATIC_RTOL * scale] = 0.0  # exact cancellations (A E = -B_h)
    D_hd = np.concatenate([B[:, d : d + 3, N:], *(out[k][1][:, :, N:] for k in _OUTPUTS)], 1)
    return {"A": A, "B_hd": B[:, :, N:] - E, "C": C, "D_h": D_h, "D_hd": D_hd}


def _resolvent(V, Vinv, lam, s, X):
    """(s_j I - A)^-1 X[:, :, j] for each column j, A = V diag(lam) V^-1 (stacks broadcast)."""
    return V @ ((Vinv @ X) / (s[..., None, :] - lam[..., :, None]))


def _apart(s: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """Per design: every s_j is relatively farther than MIN_GAP from every lam_i."""
    s, lam = s[..., None, :], lam[..., :, None]
    size = np.maximum(np.abs(s), np.abs(lam))
    return np.all(np.abs(s - lam) > MIN_GAP * size, axis=(-2, -1))


@dataclass(frozen=True)
class _Group:
    """Variances of the outputs of _vehicle_blocks plus heave_acc_Wk, and which are usable."""

    variance: np.ndarray  # (n, 4 + 3N); inf where unbounded
    ok: np.ndarray  # (n,) False: the modal solution is not accurate enough for this design


def _group_variances(batch: DesignBatch, rows: np.ndarray, road, q: np.ndarray) -> _Group:
    """Modal Lyapunov solution for designs ``rows`` on one road model (see module doc).

    ``road`` is the road model at 1 m/s; at speed V it is the same model on a time scale
    1/V: (V A, V B, C, D), so its modes are V mu with the same eigenvectors, and the bounded
    road heights C A^-1 x scale by 1/V (the random-walk part is unchanged).
    """
    N = batch.base.n_units
    veh = _vehicle_blocks(batch, rows)
    sys = road.system
    At, Bt, Ct, Dt = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    Ctv, Cth, Dtv = Ct[:N], Ct[N:], Dt[:N]
    speed = batch.speed[rows]
    gamma = road.random_walk
    Aw, Bw, Cw, _, wk = _weighting()
    rm = _Modal.of(At)

    C_v, D_h, B_hd, D_hd = veh["C"], veh["D_h"], veh["B_hd"], veh["D_hd"]
    # Vehicle outputs on road states (through the bounded road heights and the road velocity).
    C_r = (D_h @ Cth) / speed[:, None, None] + D_hd @ Ctv
    static = np.any(exact_zero_product(D_h, gamma) != 0.0, axis=-1)  # follows a random-walk height
    D_w = exact_zero_product(D_hd, np.broadcast_to(Dtv, (D_hd.shape[0], *Dtv.shape)))
    static |= np.any(D_w != 0.0, axis=-1)  # white road velocity straight into the output

    lam, V = np.linalg.eig(veh["A"])
    V = V.astype(complex)
    Vinv = np.linalg.inv(V)
    ok = (_cond1(V, Vinv) <= tolerances.MAX_CONDITION) & _apart(wk.lam[None, :], lam)
    L_vr = B_hd @ Ctv
    L_wv = Bw[None] @ C_v[:, :1, :]  # Wk is driven by heave_acc (row 0)
    L_wr = Bw[None] @ C_r[:, :1, :]

    nt, nv, nf = At.shape[0], lam.shape[1], Aw.shape[0]
    n = len(rows)
    lam_r = speed[:, None] * rm.lam  # road modes at each design's speed
    Vr_v = _resolvent(V, Vinv, lam, lam_r, L_vr @ rm.V)
    ok &= _apart(lam_r, lam) & _apart(lam_r, np.broadcast_to(wk.lam, (n, nf)))
    Vr_w = _resolvent(wk.V, wk.Vinv, wk.lam, lam_r, L_wr @ rm.V + L_wv @ Vr_v)
    Vv_w = _resolvent(wk.V, wk.Vinv, wk.lam, lam, L_wv @ V)

    lam_aug = np.concatenate([lam_r, lam, np.broadcast_to(wk.lam, (n, nf))], axis=1)
    # G = V_aug^-1 B by block forward substitution; V_aug is block lower-triangular,
    # [[U_r, 0, 0], [Vr_v, V, 0], [Vr_w, Vv_w, U_w]] (the filter is driven by states only).
    g_r = speed[:, None, None] * (rm.Vinv @ Bt)
    g_v = Vinv @ (B_hd @ Dtv - Vr_v @ g_r)
    g_w = wk.Vinv @ (Bw[None] @ D_w[:, :1, :] - Vr_w @ g_r - Vv_w @ g_v)
    Gm = np.concatenate([g_r, g_v, g_w], axis=1)
    X = -q[:, None, None] * (Gm @ np.conj(np.swapaxes(Gm, 1, 2)))
    X /= lam_aug[:, :, None] + np.conj(lam_aug[:, None, :])

    # Outputs in modal coordinates, y = c V_aug: the vehicle outputs see the road and vehicle
    # modes only, the weighted acceleration (state Cw x_w) every mode.
    Y = np.concatenate([C_r @ rm.V + C_v @ Vr_v, C_v @ V], axis=2)
    y_w = np.concatenate(
        [Cw[0] @ Vr_w, Cw[0] @ Vv_w, np.broadcast_to(Cw[0] @ wk.V, (n, nf))], axis=1
    )
    m = nt + nv
    variance = np.empty((n, Y.shape[1] + 1))
    variance[:, :-1] = np.sum((Y @ X[:, :m, :m]) * np.conj(Y), axis=-1).real
    variance[:, -1] = np.sum((y_w[:, None, :] @ X)[:, 0] * np.conj(y_w), axis=-1).real
    np.maximum(variance, 0.0, out=variance)
    variance[:, :-1][static] = math.inf
    if not (rm.ok and wk.ok):
        ok[:] = False
    return _Group(variance, ok)


def _unit_speed_spec(options: RoadOptions, road_class: str, speed: float) -> RoadSpec:
    """The road of speed V [m/s] written at 1 m/s: the same model on the time scale 1/V (a
    shaping filter keeps the spatial band it is fitted on at V)."""
    if not options.shaped:
        return RoadSpec.on(options, road_class, 1.0)
    fit_band_hz = tuple(f / speed for f in FIT_BAND_HZ)
    return RoadSpec.on(options, road_class, 1.0, fit_band_hz=fit_band_hz)


def _reference(batch: DesignBatch, i: int, options: RoadOptions) -> dict:
    """Design i by the per-design reference, ``random_road.random_road_response``."""
    spec = RoadSpec.on(options, batch.road_class[i], batch.speed[i])
    try:
        return random_road_response(VehicleModel(batch.vehicle(i)), spec).as_dict()
    except IllConditionedError as err:  # name the design: it is one of many
        raise IllConditionedError(f"design in row {i} of the batch: {err}") from None


def _empty(n: int, N: int) -> dict[str, np.ndarray]:
    shapes = {
        "harvested_power_w": (n, N),
        "harvested_power_total_w": (n,),
        "harvester_dissipation_w": (n, N),
        "rms_body_acceleration_m_s2": (n, 3),
        "rms_weighted_acceleration_m_s2": (n,),
        "rms_suspension_travel_m": (n, N),
        "rms_tire_load_n": (n, N),
    }
    return {k: np.full(shape, np.nan) for k, shape in shapes.items()}


def _fill_modal(out: dict, rows: np.ndarray, variance: np.ndarray, batch: DesignBatch) -> None:
    N = batch.base.n_units
    rms = np.sqrt(variance)
    damping = batch.p[rows][:, [unit_column(N, j, "harvester_damping") for j in range(N)]]
    ratio = batch.p[rows][:, [unit_column(N, j, "motion_ratio") for j in range(N)]]
    dissipation = damping * ratio**2 * variance[:, 3 : 3 + N]  # C acts on the strut rate MR s'
    harvested = batch.load_share[rows] * dissipation
    out["harvester_dissipation_w"][rows] = dissipation
    out["harvested_power_w"][rows] = harvested
    out["harvested_power_total_w"][rows] = harvested.sum(axis=1)
    out["rms_body_acceleration_m_s2"][rows] = rms[:, :3]
    out["rms_suspension_travel_m"][rows] = rms[:, 3 + N : 3 + 2 * N]
    out["rms_tire_load_n"][rows] = rms[:, 3 + 2 * N : 3 + 3 * N]
    out["rms_weighted_acceleration_m_s2"][rows] = rms[:, -1]


def _fill_reference(out: dict, i: int, result: dict) -> None:
    for key in out:
        value = result[key]
        if key == "rms_body_acceleration_m_s2":
            value = [value[dof] for dof in ("heave", "roll", "pitch")]
        out[key][i] = value


def _road_groups(batch: DesignBatch, shaped: bool) -> list[np.ndarray]:
    """Designs sharing one road model at 1 m/s: the same unit positions (and, for a shaping
    filter fitted on a band of temporal frequencies, the same speed)."""
    N = batch.base.n_units
    key = batch.p[:, [unit_column(N, j, f) for j in range(N) for f in ("x", "y")]]
    if shaped:
        key = np.column_stack([key, batch.speed])
    _, index = np.unique(key, axis=0, return_inverse=True)
    index = index.ravel()
    return [np.flatnonzero(index == g) for g in range(index.max() + 1)]


def _intensity(batch: DesignBatch, options: RoadOptions) -> np.ndarray:
    """Two-sided white-noise intensity q [m^2/s] of each design's road velocity.

    q is proportional to the speed, and scaling by it is exact, so q(class, 1 m/s) * V is
    bitwise ``RoadSpec(class, V).intensity.two_sided_hz``.
    """
    q = np.empty(len(batch))
    for c in set(batch.road_class):
        on = batch.road_class == c
        q[on] = RoadSpec.on(options, c, 1.0).intensity.two_sided_hz * batch.speed[on]
    return q


def random_road_metrics(batch: DesignBatch, options: RoadOptions) -> dict[str, np.ndarray]:
    """The ``FIELDS`` of every design of ``batch`` on its own road class and speed.

    Per-unit fields have shape (n, N), rms_body_acceleration_m_s2 (n, 3) [heave m/s^2, roll,
    pitch rad/s^2], the rest (n,). Unbounded quantities are inf, as in the reference.
    """
    n, N = len(batch), batch.base.n_units
    out = _empty(n, N)
    q = _intensity(batch, options)
    circuit = any(u.harvester is not None and u.harvester.inductance for u in batch.base.units)
    for rows in _road_groups(batch, options.shaped):
        first = int(rows[0])
        if circuit or options.wheelbase_delay:
            fallback = rows
        else:
            unit_speed = _unit_speed_spec(options, batch.road_class[first], batch.speed[first])
            road = road_system(VehicleModel(batch.vehicle(first)), unit_speed)
            group = _group_variances(batch, rows, road, q[rows])
            _fill_modal(out, rows[group.ok], group.variance[group.ok], batch)
            fallback = rows[~group.ok]
        for i in fallback:
            _fill_reference(out, int(i), _reference(batch, int(i), options))
    return out


def batch_random_road(vehicles: Sequence[Vehicle], spec: RoadSpec) -> dict[str, np.ndarray]:
    """Random-road metrics of many designs on one road.

    The designs go through :func:`random_road_metrics` (one stacked eigendecomposition per
    design instead of one python-control system each, with the per-design reference where
    that would lose accuracy).

    Parameters
    ----------
    vehicles : sequence of Vehicle
        The designs, of one structure (``model.batch.DesignBatch.of_vehicles``): any harvester
        kind (damper, electrical with or without inductance, rotary), the same on each unit.
    spec : RoadSpec
        The road.

    Returns
    -------
    dict of str to numpy.ndarray
        Per-unit arrays (n_designs, N), ``rms_body_acceleration_m_s2`` (n_designs, 3) [heave
        m/s^2, roll, pitch rad/s^2], totals (n_designs,); inf where unbounded.

    Raises
    ------
    InputError
        Vehicles of different structures, or a bad road.
    """
    defaults = RoadSpec("C", spec.speed)
    if (spec.pade_f_max, spec.pade_phase_tol) != (defaults.pade_f_max, defaults.pade_phase_tol):
        raise InputError("batched random-road metrics use the default Pade settings of RoadSpec")
    if spec.fit_band_hz != defaults.fit_band_hz:
        raise InputError("batched random-road metrics use the default fit band of RoadSpec")
    batch = DesignBatch.of_vehicles(vehicles, spec.speed, spec.road_class or "")
    return random_road_metrics(batch, spec.road_options)

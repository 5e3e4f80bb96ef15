"""Named python-control state-space models of a vehicle, built from the generated matrices.

Three variants (``kind``), each from the generated CasADi functions through
:class:`~regen_suspension.model.VehicleModel`:

- ``"damper"``: harvesters as dampers C_l (generated ``state_space``), x = [q; q'].
- ``"circuit"``: harvesters as RL circuits (generated ``circuit_state_space``),
  x = [q; q'; I]; needs an inductance on every unit.
- ``"active"``: harvesters removed (C_l = 0, springs and tires stay; generated ``state_space``
  of the vehicle with zero harvester damping) and a force actuator f_l [N] per unit between
  body and unsprung mass, positive pushing them apart: generalised force D^T f with D the
  deflection matrix (q -> Z_l - z_l), so B_f = [0; M^-1 D^T] with the generated M.

Three coordinate choices (``coordinates``):

- ``"absolute"``: inputs h_l [m] and hdot_l [m/s] per unit (and f_l), states q, q'. A road
  height enters through *both* inputs: the response to a road profile h_l(t) is
  G_h(s) + s G_hdot(s) per unit (:func:`height_response`), not the ``h_l`` channel alone,
  which leaves out the tire damping's share (on the paper car the ``h_1`` channel alone is
  off by up to 3.1 %). Use :func:`height_response`, or the ``"road_velocity"`` form.
- ``"road_velocity"``: road heights are states (integrators h_l' = hdot_l), so the road
  velocities hdot_l [m/s] (and f_l) are the only inputs; the transfer function from hdot_l
  is (G_h + s G_hdot) / s, the height response per unit road velocity. States q, q'
  (currents), then ``h_1..h_N``. This is the form the random-road analysis drives with white
  road velocity; it has N integrator eigenvalues at 0 (marginally stable).
- ``"quasi_static"``: states x~ = x - E h, E = [G; 0] with G = K^-1 K_road the static response
  to road heights (q~ = q - G h is the deviation from the position the vehicle would rest in on
  the current road heights). Because A E = -B_h exactly (static equilibrium), h drops out of the
  dynamics: x~' = A x~ + (B_hdot - E) hdot (+ B_f f), and the outputs become
  y = C x~ + (C E + D_h) h + D_hdot hdot. A is Hurwitz, so this realisation is asymptotically
  stable with road *velocity* as the driving input; h_l remains an input that enters the
  outputs only (B = 0 for it). An output with a non-zero h coefficient follows road height
  statically.

Outputs (SI; roll/pitch in rad): every coordinate ``<dof>`` (``heave``, ``roll``, ``pitch``,
``unsprung_l``) and its rate ``<dof>_rate``;
``heave_acc``, ``roll_acc``, ``pitch_acc``; per unit l = 1..N: ``body_acc_l`` (vertical
acceleration of the body point above unit l), ``unsprung_acc_l``, ``travel_l`` (suspension
deflection Z_l - z_l, extension positive), ``travel_rate_l`` (harvester relative velocity
Z_l' - z_l'), ``tire_deflection_l`` (h_l - z_l, compression positive), ``tire_load_l``
(dynamic tire load, elastic part k_l (h_l - z_l) [N]), ``tire_load_total_l`` (with the tire
damping force: k_l (h_l - z_l) + c_l (hdot_l - z_l')), and ``current_l`` [A] (circuit only).

:func:`pade_delay` is the rational (Pade) approximation of a pure delay used for wheelbase
filtering in state space; :func:`pade_order` picks its order from a phase-error budget.
"""

from __future__ import annotations

import math
from functools import cache, lru_cache
from typing import TYPE_CHECKING, Literal

import numpy as np

from .. import errors
from ..errors import InputError
from ..numerics.comfort import iso2631_weighting
from . import VehicleModel

if TYPE_CHECKING:  # python-control takes seconds to import: imported where used
    import control as ct

__all__ = [
    "WEIGHTED_SUFFIXES",
    "Kind",
    "output_names",
    "pattern_response",
    "road_response",
    "height_response",
    "pade_delay",
    "pade_order",
    "pade_phase_error",
    "quasi_static_gain",
    "system_name",
    "check_response_memory",
    "vehicle_state_space",
]

Kind = Literal["damper", "circuit", "active"]
Coordinates = Literal["absolute", "quasi_static", "road_velocity"]

# A E + B_h must vanish to this relative size (it is exact algebra, so only rounding remains).
_STATIC_RTOL = 1e-9


def unit_signals(n_units: int, base: str) -> list[str]:
    """Names of a per-unit signal: ``<base>_1 .. <base>_N``."""
    return [f"{base}_{i}" for i in range(1, n_units + 1)]


def output_names(model: VehicleModel, kind: Kind = "damper") -> tuple[str, ...]:
    """Output names of :func:`vehicle_state_space` for ``model`` and ``kind``, in order."""
    dofs = list(model.dofs)
    names = dofs + [f"{d}_rate" for d in dofs] + [f"{d}_acc" for d in dofs[:3]]
    for base in (
        "body_acc",
        "unsprung_acc",
        "travel",
        "travel_rate",
        "tire_deflection",
        "tire_load",
        "tire_load_total",
    ):
        names += unit_signals(model.n_units, base)
    if kind == "circuit":
        names += unit_signals(model.n_units, "current")
    return tuple(names)


def quasi_static_gain(model: VehicleModel) -> np.ndarray:
    """G = K^-1 K_road, (3+N) x N: static displacement q per unit road height h [m/m]."""
    m = model.matrices
    with errors.solving("the static road response G = K^-1 K_road", (np.linalg.LinAlgError,)):
        return np.linalg.solve(m.K, m.K_road)


def _active_inputs(model: VehicleModel) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) with u = [h; hdot; f] for harvesters removed and actuators f_l added."""
    bare = VehicleModel(model.vehicle.with_damping_scale(0.0))
    A, B = bare.state_space
    n = model.n_dofs
    B_f = np.zeros((A.shape[0], model.n_units))
    B_f[n:] = np.linalg.solve(bare.matrices.M, model.deflection_matrix.T)
    return A, np.hstack([B, B_f])


def _absolute_dynamics(model: VehicleModel, kind: Kind) -> tuple[np.ndarray, np.ndarray]:
    if kind == "damper":
        return model.state_space
    if kind == "circuit":
        if not model.has_circuit:
            raise InputError(
                "kind='circuit' needs an electrical harvester with an inductance on every unit"
            )
        return model.circuit_state_space
    if kind == "active":
        return _active_inputs(model)
    raise InputError(f"kind must be 'damper', 'circuit' or 'active', got {kind!r}")


def _output_matrices(model: VehicleModel, kind: Kind, A: np.ndarray, B: np.ndarray):
    """(C, D) of the outputs of :func:`output_names` in absolute coordinates, u = B's columns.

    Kinematics and tire loads are the generated linear outputs (``model.output_matrices``),
    widened to this system's states (currents) and inputs (actuator forces) by zeros.
    """
    n, N = model.n_dofs, model.n_units
    nx, nu = B.shape
    eye_x = np.eye(nx)
    Sq, Sv = eye_x[:n], eye_x[n : 2 * n]
    acc_C, acc_D = A[n : 2 * n], B[n : 2 * n]
    zeros_u = np.zeros((n, nu))

    def generated(name: str) -> tuple[np.ndarray, np.ndarray]:
        C_out, D_out = model.output_matrices[name]
        C, D = np.zeros((N, nx)), np.zeros((N, nu))
        C[:, : 2 * n], D[:, : 2 * N] = C_out, D_out
        return C, D

    # The body point is kinematics, so it maps accelerations as it maps positions.
    T = model.body_point_matrix
    blocks = [
        (Sq, zeros_u),
        (Sv, zeros_u),
        (acc_C[:3], acc_D[:3]),
        (T @ acc_C, T @ acc_D),
        (acc_C[3:], acc_D[3:]),
        generated("travel"),
        generated("travel_rate"),
        generated("tire_deflection"),
        generated("tire_spring_load"),
        generated("tire_load"),
    ]
    if kind == "circuit":
        blocks.append((eye_x[2 * n :], np.zeros((N, nu))))
    return np.vstack([b[0] for b in blocks]), np.vstack([b[1] for b in blocks])


def vehicle_state_space(
    model: VehicleModel, *, kind: Kind = "damper", coordinates: Coordinates = "absolute"
) -> ct.StateSpace:
    """The vehicle as a named ``control.StateSpace`` (see the module docstring).

    Inputs, absolute: ``h_1..h_N`` [m], ``hdot_1..hdot_N`` [m/s], then ``f_1..f_N`` [N] for
    ``kind="active"``. Quasi-static: ``hdot_1..hdot_N``, (``f_1..f_N``), ``h_1..h_N`` (the last
    enter the outputs only). Road velocity: ``hdot_1..hdot_N``, (``f_1..f_N``). States:
    ``<dof>`` (absolute, road velocity) or ``<dof>_dev`` (quasi-static deviation q~),
    ``<dof>_rate``, ``current_l`` [A] for the circuit, and ``h_1..h_N`` [m] (road velocity).
    The system is built once per (model, kind, coordinates) and shared: copy it before
    changing it in place.

    In absolute coordinates a road height is two inputs (h_l and hdot_l = s h_l): the
    response to a road height is G_h + s G_hdot (:func:`height_response`), never the h_l
    channel alone.

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.
    kind : str
        "damper" (harvesters as dampers), "circuit" (RL-circuit model, coil currents as states;
        needs inductances) or "active" (actuator forces as extra inputs).
    coordinates : str
        "absolute" (displacements from the static state), "quasi_static" (deviations from the
        static road response) or "road_velocity" (road heights as integrator states, road
        velocities the only road inputs).

    Returns
    -------
    control.StateSpace
        With named inputs, states and outputs (body points, travel, tire loads, powers; SI).
    """
    return _state_space(model, kind, coordinates)


def system_name(model: VehicleModel, variant: str) -> str:
    """python-control system name for a variant of the vehicle, e.g. "paper sedan (damper)".

    Any vehicle name a file accepts must work: python-control refuses '.' in system names
    (it separates system and signal in interconnections), so it becomes '_'. Only names of
    systems change, never the vehicle's name.
    """
    return f"{model.vehicle.name} ({variant})".replace(".", "_")


@lru_cache(maxsize=32)
def _state_space(model: VehicleModel, kind: Kind, coordinates: Coordinates) -> ct.StateSpace:
    import control as ct

    if coordinates not in ("absolute", "quasi_static", "road_velocity"):
        raise InputError(
            "coordinates must be 'absolute', 'quasi_static' or 'road_velocity', got "
            f"{coordinates!r}"
        )
    A, B = _absolute_dynamics(model, kind)
    C, D = _output_matrices(model, kind, A, B)
    N, n = model.n_units, model.n_dofs
    dofs = list(model.dofs)
    h_names, hd_names = unit_signals(N, "h"), unit_signals(N, "hdot")
    f_names = unit_signals(N, "f") if kind == "active" else []
    rates = [f"{d}_rate" for d in dofs]
    currents = unit_signals(N, "current") if kind == "circuit" else []
    outputs = list(output_names(model, kind))
    name = system_name(model, kind)
    if coordinates == "absolute":
        states = dofs + rates + currents
        return ct.ss(
            A,
            B,
            C,
            D,
            inputs=h_names + hd_names + f_names,
            outputs=outputs,
            states=states,
            name=name,
        )
    if coordinates == "road_velocity":
        # x_r = [x; h], h' = hdot: the height inputs become integrator states.
        nx, nr = A.shape[0], B.shape[1] - N
        A_r = np.block([[A, B[:, :N]], [np.zeros((N, nx + N))]])
        B_rest = np.vstack([B[:, N:], np.hstack([np.eye(N), np.zeros((N, nr - N))])])
        return ct.ss(
            A_r,
            B_rest,
            np.hstack([C, D[:, :N]]),
            D[:, N:],
            inputs=hd_names + f_names,
            outputs=outputs,
            states=dofs + rates + currents + h_names,
            name=name,
        )
    E = np.zeros((A.shape[0], N))
    E[:n] = quasi_static_gain(model)
    B_h, B_rest = B[:, :N], B[:, N:]
    residual = A @ E + B_h
    # Relative to the terms that cancel (not to 1 in SI units, which flagged rounding on
    # stiff or light vehicles as an inconsistency); only rounding in K^-1 K_road breaks it.
    if not np.max(np.abs(residual)) <= _STATIC_RTOL * np.max(np.abs(A) @ np.abs(E) + np.abs(B_h)):
        raise errors.ill_conditioned("the static road response G = K^-1 K_road (A E + B_h = 0)")
    B_qs = B_rest.copy()
    B_qs[:, :N] -= E  # hdot column block: B_hdot - E
    D_h = C @ E + D[:, :N]
    # Exact cancellations (accelerations, velocities) leave rounding; make them exact zeros.
    scale = np.abs(C) @ np.abs(E) + np.abs(D[:, :N])
    D_h[np.abs(D_h) <= _STATIC_RTOL * scale] = 0.0
    states = [f"{d}_dev" for d in dofs] + rates + currents
    return ct.ss(
        A,
        np.hstack([B_qs, np.zeros((A.shape[0], N))]),
        C,
        np.hstack([D[:, N:], D_h]),
        inputs=hd_names + f_names + h_names,
        outputs=outputs,
        states=states,
        name=name,
    )


# --------------------------------------------------------------------------------------------
# Frequency responses
# --------------------------------------------------------------------------------------------

# An output name with one of these suffixes is that output through the ISO 2631-1 weighting.
WEIGHTED_SUFFIXES = ("Wk", "Wd", "We")


def modal_response(A, B, C, D, s) -> np.ndarray:
    """C (sI - A)^-1 B + D at the complex points s, shape (ns, ny, nu), by eigendecomposition.

    One eigendecomposition and a matrix product instead of a solve per frequency; raises for
    a (nearly) defective A, where the modal form is unreliable.
    """
    A, B, C, D = (np.asarray(m) for m in (A, B, C, D))
    s = np.asarray(s, dtype=complex).ravel()
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) > 1e10:
        raise InputError("state matrix is (nearly) defective; modal response is unreliable")
    Ct = C @ V
    Bt = np.linalg.solve(V, B)
    resolvent = 1.0 / (s[:, None] - lam[None, :])  # (ns, nx)
    ny, nu = C.shape[0], B.shape[1]
    terms = (Ct[:, :, None] * Bt[None, :, :]).transpose(1, 0, 2).reshape(len(lam), ny * nu)
    return (resolvent @ terms).reshape(len(s), ny, nu) + D[None]


def road_response(model: VehicleModel, outputs, s, *, kind: Kind = "damper") -> np.ndarray:
    """Response of the named outputs to each road input, (ns, ny, 2N) at the points s.

    Columns: h_1..h_N, then hdot_1..hdot_N of the absolute-coordinate system. An output
    name ``<output>_Wk`` (or ``_Wd``, ``_We``) is ``<output>`` through that ISO 2631-1
    weighting in series.
    """
    if kind == "active":
        raise InputError("road_response is for the passive variants ('damper', 'circuit')")
    sys = vehicle_state_space(model, kind=kind)
    labels = list(sys.output_labels)
    rows, weights = [], []
    for name in outputs:
        base, _, suffix = name.rpartition("_")
        weighted = name not in labels and suffix in WEIGHTED_SUFFIXES and base in labels
        if name not in labels and not weighted:
            raise InputError(f"unknown output {name!r}; outputs are {', '.join(labels)}")
        rows.append(labels.index(base if weighted else name))
        weights.append(suffix if weighted else None)
    G = modal_response(sys.A, sys.B, np.asarray(sys.C)[rows], np.asarray(sys.D)[rows], s)
    for i, w in enumerate(weights):
        if w is not None:
            W = iso2631_weighting(w)
            G[:, i] *= modal_response(W.A, W.B, W.C, W.D, s)[:, 0]
    return G


def height_response(model: VehicleModel, outputs, s, *, kind: Kind = "damper") -> np.ndarray:
    """Response of the named outputs to each unit's road *height*.

    Column l is G_h,l(s) + s G_hdot,l(s): the absolute-coordinate system's h_l and hdot_l
    channels together, since a road height h_l(t) drives both (hdot_l = s h_l). The h_l
    channel alone leaves out the tire damping's share (about c_l omega / k_l: 3.1 % at
    100 Hz on the paper car).

    Parameters
    ----------
    model : VehicleModel
        The vehicle.
    outputs : sequence of str
        Output names of :func:`output_names` (``<output>_Wk``, ``_Wd``, ``_We``: through that
        ISO 2631-1 weighting).
    s : array_like of complex
        Laplace points [rad/s], e.g. ``1j * omega``.
    kind : {"damper", "circuit"}
        The passive variant.

    Returns
    -------
    numpy.ndarray
        (ns, ny, N) complex, per metre of road height under unit l [output unit / m]; at
        s = j omega the harmonic steady state of a unit road amplitude under that unit alone.

    Raises
    ------
    InputError
        An unknown output name, or ``kind="active"``.
    """
    s = np.asarray(s, dtype=complex).ravel()
    G = road_response(model, outputs, s, kind=kind)
    N = model.n_units
    return G[:, :, :N] + s[:, None, None] * G[:, :, N:]


def pattern_response(
    model: VehicleModel,
    outputs,
    f_hz,
    *,
    units=None,
    speed: float | None = None,
    per: Literal["height", "velocity"] = "height",
    kind: Kind = "damper",
) -> np.ndarray:
    """Frequency response (ny, nf) of the outputs to one road profile met by ``units``.

    units: 1-based units on the profile (default all). With ``speed`` [m/s], unit l meets it
    tau_l = (x_front - x_l) / V later: the exact factor e^(-j omega tau_l) (wheelbase filtering);
    without, all units in phase. per="height": per metre of road height at the front-most
    unit [output unit / m]; per="velocity": per m/s of road velocity. f_hz > 0 [Hz].
    """
    f = np.asarray(f_hz, dtype=float)
    if not (np.all(np.isfinite(f)) and np.all(f > 0.0)):
        raise InputError("frequencies must be finite and > 0 Hz")
    if per not in ("height", "velocity"):
        raise InputError(f"per must be 'height' or 'velocity', got {per!r}")
    N = model.n_units
    hit = np.zeros(N, dtype=bool)
    for u in range(1, N + 1) if units is None else units:
        if not 1 <= int(u) <= N:
            raise InputError(f"unit number {u} out of range 1..{N}")
        hit[int(u) - 1] = True
    x = np.array([u.x for u in model.vehicle.units])
    if speed is None:
        tau = np.zeros(N)
    else:
        tau = (x.max() - x) / errors.speed("speed", speed)
    check_response_memory(model, len(outputs), f.size, kind)
    s = 2j * np.pi * f
    road = hit[None, :] * np.exp(-s[:, None] * tau[None, :])  # (nf, N) heights per unit
    per_height = np.einsum("fyl,fl->yf", height_response(model, outputs, s, kind=kind), road)
    return per_height if per == "height" else per_height / s[None, :]


def check_response_memory(model: VehicleModel, n_outputs: int, n_frequencies: int, kind: Kind):
    """Refuse (InputError) a frequency response too large for this machine's memory."""
    n_states = 2 * model.n_dofs + (model.n_units if kind == "circuit" else 0)
    # complex responses of the outputs and states to 2 N road inputs (measured: ~half of it)
    size = 16.0 * n_frequencies * 2 * model.n_units * (n_outputs + n_states)
    errors.check_memory(
        size,
        f"a frequency response of {n_outputs} outputs at {n_frequencies:.3g} frequencies",
        "use fewer frequencies",
    )


# --------------------------------------------------------------------------------------------
# Pade approximation of the wheelbase delay
# --------------------------------------------------------------------------------------------

# Largest order realised as one section; higher orders are a cascade of equal sections.
_MAX_SECTION_ORDER = 32
# Ceiling on the total order (states per delayed signal) that pade_order may choose.
_MAX_PADE_ORDER = 256


def _sections(order: int) -> tuple[int, int]:
    """(number of sections, order of each) for a total Pade order."""
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or order < 1:
        raise InputError(f"Pade order must be an integer >= 1, got {order!r}")
    count = -(-int(order) // _MAX_SECTION_ORDER)
    if order % count:
        raise InputError(
            f"Pade order {order} above {_MAX_SECTION_ORDER} must be a multiple of the "
            f"{count} equal sections it is split into"
        )
    return count, int(order) // count


def _pade_coefficients(order: int) -> np.ndarray:
    """c_k of N(s) = sum_k c_k s^k, the [n/n] Pade approximant of e^-s being N(-s)/N(s)."""
    n = order
    return np.array(
        [
            math.factorial(2 * n - k)
            * math.factorial(n)
            / (math.factorial(2 * n) * math.factorial(k) * math.factorial(n - k))
            for k in range(n + 1)
        ]
    )


def pade_phase_error(order: int, omega_tau) -> np.ndarray:
    """|phase error| [rad] of :func:`pade_delay` of total ``order`` at omega tau (rad).

    The approximation is all-pass (unit gain exactly), so the phase is its only error.
    """
    count, sec = _sections(order)
    x = np.asarray(omega_tau, dtype=float) / count
    c = _pade_coefficients(sec)
    N = np.polyval(c[::-1], 1j * x)
    # Per section the phase is -2 arg N(j x); its error to -x, times the number of sections.
    err = np.angle(np.exp(1j * (x - 2.0 * np.angle(N))))
    return np.abs(count * err)


def pade_order(tau: float, f_max: float, phase_tol: float) -> int:
    """Smallest Pade order with phase error <= phase_tol [rad] for f <= f_max [Hz], delay tau [s].

    Orders above the single-section limit are rounded up to a whole number of equal sections.
    """
    tau = errors.positive("delay", tau, "s")
    f_max, phase_tol = float(f_max), float(phase_tol)
    if not (math.isfinite(f_max) and f_max > 0.0 and 0.0 < phase_tol < 1.0):
        raise InputError(f"need f_max > 0 Hz and 0 < phase_tol < 1 rad, got {f_max}, {phase_tol}")
    x = np.linspace(0.0, 2.0 * math.pi * f_max * tau, 512)
    order = 1
    while pade_phase_error(order, x).max() > phase_tol:
        order += 1 if order < _MAX_SECTION_ORDER else _MAX_SECTION_ORDER
        if order > _MAX_PADE_ORDER:
            raise InputError(
                f"a delay of {tau} s needs a Pade order above {_MAX_PADE_ORDER} for a phase "
                f"error <= {phase_tol} rad up to {f_max} Hz; raise phase_tol or lower f_max"
            )
    return order


@cache
def _unit_pade(order: int) -> ct.StateSpace:
    """Balanced realisation of the [n/n] Pade approximant of e^-s (delay 1 s)."""
    import control as ct

    num, den = ct.pade(1.0, order)
    sys = ct.ss(ct.tf(num, den))
    return ct.balred(sys, sys.nstates)


def pade_delay(tau: float, order: int, *, name: str = "delay") -> ct.StateSpace:
    """State-space Pade approximation of e^(-s tau), input ``u``, output ``y``.

    tau [s] > 0; ``order`` total order (states). Up to 32 one [n/n] section; above, a cascade of
    equal sections of delay tau / count (order must then split evenly). Each section is the
    balanced realisation of the 1 s approximant with time scaled by tau / count (its
    frequency response matches the rational approximant to 1e-7 at order 32; beyond, the
    realisation loses accuracy, hence the sections).
    """
    import control as ct

    tau = errors.positive("delay", tau, "s")
    count, sec = _sections(order)
    unit = _unit_pade(sec)
    scale = count / tau
    section = ct.ss(unit.A * scale, unit.B * scale, unit.C, unit.D)
    chain = section
    for _ in range(count - 1):
        chain = ct.series(chain, section)
    return ct.ss(
        chain.A,
        chain.B,
        chain.C,
        chain.D,
        inputs=["u"],
        outputs=["y"],
        states=[f"{name}_x{i}" for i in range(chain.nstates)],
        name=name,
    )

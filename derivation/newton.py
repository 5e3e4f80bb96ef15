"""Derivation 1: Newton-Euler force and moment balance, as the paper does (Eqs. 5-8).

Each unit's suspension force at the wheel F_l (tension positive) pulls the body down and the
unsprung mass up; the tire force T_l pushes the unsprung mass up. A vertical force f at body
point (x, y) has moment y f about x and -x f about y.

The strut (spring K, harvester C, inerter b, and with the RL circuit the coil force Bl I)
works on the strut extension MR s_l, s_l = Z_l - z_l being the extension at the wheel, so by
virtual work it acts at the wheel with MR times the strut force. Anti-roll bars add
k_ij (s_i - s_j) to unit i's force.

:func:`residuals` is the linear model about the static equilibrium (or, with ``gravity``, the
same linear elements in coordinates measured from the unloaded state, whose constant part is
the weight). :func:`nonlinear_residuals` is the full vehicle from the unloaded state: weight,
a tire that can push but never pull, bump and rebound stops, and a harvester behind a diode
bridge and a battery.
"""

from __future__ import annotations

import sympy as sp

from .ramp import Ramp
from .symbols import ModelSymbols


def _bar_forces(s: ModelSymbols, ext: list[sp.Expr]) -> list[sp.Expr]:
    """Force of the anti-roll bars at each wheel (tension positive), from extensions ``ext``."""
    forces = [sp.Integer(0)] * s.n
    for (i, j), k in s.bars.items():
        forces[i] += k * (ext[i] - ext[j])
        forces[j] += k * (ext[j] - ext[i])
    return forces


def strut_forces(s: ModelSymbols, damper: bool = True) -> list[sp.Expr]:
    """Linear strut force (N, tension positive) of each unit: spring, damper C, inerter b."""
    u = s.unit
    ext, rate, acc = s.extension(s.q), s.extension(s.qd), s.extension(s.qdd)
    return [
        u["K"][i] * u["MR"][i] * ext[i]
        + (u["C"][i] * u["MR"][i] * rate[i] if damper else 0)
        + u["b"][i] * u["MR"][i] * acc[i]
        for i in range(s.n)
    ]


def suspension_forces(s: ModelSymbols, with_circuit: bool = False) -> list[sp.Expr]:
    """F_l (N) at each wheel: pulls the body down and the unsprung mass up (tension positive)."""
    strut = strut_forces(s)
    if with_circuit:
        # Electromagnetic force Bl I at the strut resists the relative motion (Eq. 13).
        strut = [f + Bl * i for f, Bl, i in zip(strut, s.circuit["Bl"], s.current, strict=True)]
    bars = _bar_forces(s, s.extension(s.q))
    return [mr * f + fb for mr, f, fb in zip(s.unit["MR"], strut, bars, strict=True)]


def tire_deflections(s: ModelSymbols) -> list[sp.Expr]:
    """Tire compression at each wheel (m): h - z, positive when the tire is squeezed."""
    return [h - z for h, z in zip(s.h, s.unsprung(s.q), strict=True)]


def tire_spring_forces(s: ModelSymbols) -> list[sp.Expr]:
    """Elastic part of the tire force (N): k (h - z)."""
    return [k * d for k, d in zip(s.unit["k"], tire_deflections(s), strict=True)]


def linear_tire_forces(s: ModelSymbols) -> list[sp.Expr]:
    """Tire force pushing each wheel up (N): k (h - z) + c (h' - z'), pulling when negative."""
    u = s.unit
    return [f + u["c"][i] * (s.hd[i] - s.qd[3 + i]) for i, f in enumerate(tire_spring_forces(s))]


def _assemble(s: ModelSymbols, F: list[sp.Expr], T: list[sp.Expr], gravity: bool) -> sp.Matrix:
    """Rows M q'' + (wheel forces F, tire forces T, weight) = 0, one per DOF."""
    M, J_X, J_Y = s.body
    g = s.gravity if gravity else 0
    rows = [
        M * s.qdd[0] + sum(F) + M * g,
        J_X * s.qdd[1] + sum(y * f for y, f in zip(s.unit["y"], F, strict=True)),
        J_Y * s.qdd[2] - sum(x * f for x, f in zip(s.unit["x"], F, strict=True)),
    ]
    for i in range(s.n):
        m = s.unit["m"][i]
        rows.append(m * s.qdd[3 + i] - F[i] - T[i] + m * g)
    return sp.Matrix(rows)


def residuals(s: ModelSymbols, with_circuit: bool = False, gravity: bool = False) -> sp.Matrix:
    """Linear equations of motion as residual(q, q', q'', h, h') = 0, one row per DOF.

    Without ``gravity``, q is measured from the static equilibrium (the weight and the static
    preloads cancel); with it, from the unloaded state, and the residual's constant part is the
    weight, which fixes the static equilibrium K q_s = -(weight terms).
    """
    return _assemble(s, suspension_forces(s, with_circuit), linear_tire_forces(s), gravity)


def circuit_residuals(s: ModelSymbols) -> sp.Matrix:
    """Coil circuits (Eq. 15 without capacitor): L I' + (R + r) I - Bl MR s' = 0."""
    rate = s.extension(s.qd)
    c, mr = s.circuit, s.unit["MR"]
    return sp.Matrix(
        [
            c["L"][i] * s.current_rate[i]
            + (c["R"][i] + c["r"][i]) * s.current[i]
            - c["Bl"][i] * mr[i] * rate[i]
            for i in range(s.n)
        ]
    )


# --- the nonlinear vehicle --------------------------------------------------------------------


def rectified_currents(s: ModelSymbols) -> list[sp.Expr]:
    """Current through each harvester's bridge (A, sign of the EMF), inductance neglected.

    The EMF Bl MR s' drives the coil r, two diodes of drop V_d, the load R and the battery
    V_b in series: no current while |EMF| <= 2 V_d + V_b, else (|EMF| - 2 V_d - V_b)/(R + r).
    """
    rate = s.extension(s.qd)
    c, mr = s.circuit, s.unit["MR"]
    out = []
    for i in range(s.n):
        emf = c["Bl"][i] * mr[i] * rate[i]
        threshold = 2 * c["V_d"][i] + c["V_b"][i]
        conducting = Ramp(emf - threshold) - Ramp(-emf - threshold)
        out.append(conducting / (c["R"][i] + c["r"][i]))
    return out


def stop_forces(s: ModelSymbols) -> list[sp.Expr]:
    """Bump/rebound stop force at each wheel (N, tension positive), clearances from static."""
    u = s.unit
    ext, ext_static = s.extension(s.q), s.extension(s.q_static)
    out = []
    for i in range(s.n):
        travel = ext[i] - ext_static[i]
        rebound = Ramp(travel - u["s_r"][i])
        jounce = Ramp(-travel - u["s_j"][i])
        out.append(u["k_s"][i] * (rebound - jounce))
    return out


def contact_tire_forces(s: ModelSymbols) -> list[sp.Expr]:
    """Unilateral tire force (N): max(0, k (h - z) + c (h' - z')), z from the unloaded state."""
    return [Ramp(f) for f in linear_tire_forces(s)]


def rectifier_damping(s: ModelSymbols) -> list[sp.Expr]:
    """Electrical damping of each motion rectifier's shaft, c_e = k_t^2 / (R + r) (N m s/rad)."""
    mr = s.rectifier
    return [k * k / (R + r) for k, R, r in zip(mr["k_mr"], mr["R_mr"], mr["r_mr"], strict=True)]


def rectifier_strut_forces(s: ModelSymbols) -> list[sp.Expr]:
    """Strut force of each motion rectifier (N, tension positive).

    Engaged, the flywheel turns at n |MR s'|, so the unit is the rotary harvester: inerter
    J n^2 and damper c_e n^2 at the strut (the torque J w' + c_e w through the screw).
    Disengaged, the clutch transmits nothing.
    """
    mr = s.rectifier
    rate = [m * v for m, v in zip(s.unit["MR"], s.extension(s.qd), strict=True)]
    acc = [m * a for m, a in zip(s.unit["MR"], s.extension(s.qdd), strict=True)]
    c_e = rectifier_damping(s)
    return [
        s.engaged[i] * mr["n_mr"][i] ** 2 * (mr["J_mr"][i] * acc[i] + c_e[i] * rate[i])
        for i in range(s.n)
    ]


def flywheel_residuals(s: ModelSymbols, flywheel_rate: sp.Matrix) -> sp.Matrix:
    """Coasting flywheels: J w' + c_e w = 0 while disengaged; w is held (w' = 0) while
    engaged, where the flywheel speed is n |MR s'| and not a state."""
    c_e = rectifier_damping(s)
    return sp.Matrix(
        [
            s.rectifier["J_mr"][i] * flywheel_rate[i]
            + (1 - s.engaged[i]) * c_e[i] * s.flywheel_speed[i]
            for i in range(s.n)
        ]
    )


def nonlinear_residuals(s: ModelSymbols, rectifier: bool = False) -> sp.Matrix:
    """The full vehicle, q from the unloaded state: weight, contact tire, stops, rectifier.

    C_l stays a mechanical damper in parallel with the rectified harvester (set C_l = 0 and
    the circuit parameters for an electrical harvester, Bl = 0 for a plain damper). With
    ``rectifier`` the motion rectifiers' strut forces are added (:func:`rectifier_strut_forces`).
    """
    strut = [
        f + Bl * i
        for f, Bl, i in zip(strut_forces(s), s.circuit["Bl"], rectified_currents(s), strict=True)
    ]
    if rectifier:
        strut = [f + g for f, g in zip(strut, rectifier_strut_forces(s), strict=True)]
    bars = _bar_forces(s, s.extension(s.q))
    stops = stop_forces(s)
    F = [mr * f + fb + fs for mr, f, fb, fs in zip(s.unit["MR"], strut, bars, stops, strict=True)]
    return _assemble(s, F, contact_tire_forces(s), gravity=True)

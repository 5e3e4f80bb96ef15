"""Derivation 2: Lagrange's equations from kinetic energy T, potential V and Rayleigh's
dissipation function R, with the coordinates as functions of time.

d/dt(dT/dq') - dT/dq + dV/dq + dR/dq' = 0, for the linear elements: springs, dampers and
inerters on the strut (at motion ratio MR), anti-roll bars, tires, and optionally the weight
(coordinates then measured from the unloaded state). Independent of :mod:`newton`: it never
forms a force or a moment.
"""

from __future__ import annotations

import sympy as sp

from .symbols import ModelSymbols


def energy_functions(s: ModelSymbols, gravity: bool = False) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """(T, V, R) in terms of the plain symbols q, q', h, h' (J, J, W/2)."""
    M, J_X, J_Y = s.body
    u = s.unit
    ext, rate = s.extension(s.q), s.extension(s.qd)
    z, zd = s.unsprung(s.q), s.unsprung(s.qd)
    # The inerter stores kinetic energy b (MR s')^2 / 2 of the relative strut motion.
    T = (M * s.qd[0] ** 2 + J_X * s.qd[1] ** 2 + J_Y * s.qd[2] ** 2) / 2 + sum(
        m * v**2 for m, v in zip(u["m"], zd, strict=True)
    ) / 2
    T += sum(b * (mr * v) ** 2 for b, mr, v in zip(u["b"], u["MR"], rate, strict=True)) / 2
    V = (
        sum(K * (mr * e) ** 2 for K, mr, e in zip(u["K"], u["MR"], ext, strict=True)) / 2
        + sum(k * (a - b) ** 2 for k, a, b in zip(u["k"], z, s.h, strict=True)) / 2
        + sum(k * (ext[i] - ext[j]) ** 2 for (i, j), k in s.bars.items()) / 2
    )
    if gravity:
        V += s.gravity * (M * s.q[0] + sum(m * zl for m, zl in zip(u["m"], z, strict=True)))
    R = (
        sum(C * (mr * v) ** 2 for C, mr, v in zip(u["C"], u["MR"], rate, strict=True)) / 2
        + sum(c * (a - b) ** 2 for c, a, b in zip(u["c"], zd, s.hd, strict=True)) / 2
    )
    return T, V, R


def residuals(s: ModelSymbols, gravity: bool = False) -> sp.Matrix:
    """Lagrange's equations, one row per DOF, as residual(q, q', q'', h, h') = 0."""
    t = sp.Symbol("t", real=True)
    q_t = [sp.Function(f"Q{i}", real=True)(t) for i in range(len(s.q))]
    h_t = [sp.Function(f"H{i}", real=True)(t) for i in range(s.n)]
    # Express T, V, R with time functions so that d/dt is a true time derivative.
    to_time = {**dict(zip(s.q, q_t, strict=True)), **dict(zip(s.h, h_t, strict=True))}
    to_time |= {qd: qt.diff(t) for qd, qt in zip(s.qd, q_t, strict=True)}
    to_time |= {hd: ht.diff(t) for hd, ht in zip(s.hd, h_t, strict=True)}
    T, V, R = (e.xreplace(to_time) for e in energy_functions(s, gravity))
    rows = [
        (T.diff(qt.diff(t)).diff(t) - T.diff(qt) + V.diff(qt) + R.diff(qt.diff(t))) for qt in q_t
    ]
    # Back to plain symbols; second derivatives first so they are not eaten by first ones.
    back = {qt.diff(t, 2): qdd for qt, qdd in zip(q_t, s.qdd, strict=True)}
    back |= {qt.diff(t): qd for qt, qd in zip(q_t, s.qd, strict=True)}
    back |= {ht.diff(t): hd for ht, hd in zip(h_t, s.hd, strict=True)}
    back |= {**dict(zip(q_t, s.q, strict=True)), **dict(zip(h_t, s.h, strict=True))}
    return sp.Matrix([sp.expand(r.subs(back)) for r in rows])

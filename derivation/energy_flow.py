"""Symbolic proof of the energy-flow identity along solutions of the derived equations.

    dE/dt + D - P = 0,   E = T + Pi (+ W_mag),   D >= 0 dissipation,   P power in,

for the two splits of MODEL.md and for the RL-circuit model, built from exactly the energy
terms the code generator emits (``DerivedModel.energy`` and ``circuit_energy``):

- ``"paper"`` (Eq. 10): Pi = q^T K q / 2, P = sum z_l' (k_l h_l + c_l h_l'),
  D = sum C_l (Z_l' - z_l')^2 + c_l z_l'^2;
- ``"physical"``: Pi = sum K_l (Z_l - z_l)^2 / 2 + k_l (z_l - h_l)^2 / 2,
  P = sum h_l' (k_l (h_l - z_l) + c_l (h_l' - z_l')), D = sum C_l (Z_l' - z_l')^2
  + c_l (z_l' - h_l')^2;
- ``circuit=True``: the equations with the coil force Bl_l I_l at the strut and the circuit
  L_l I_l' + (R_l + r_l) I_l = Bl_l MR_l s_l', with W_mag = sum L_l I_l^2 / 2 in E and
  the Joule losses r_l I_l^2 (coil) and R_l I_l^2 (load) in D; C_l stays as a mechanical
  damper in parallel, so the proof covers both harvester forms at once.

Time derivatives are taken by the chain rule on plain symbols: a function of (q, q', h, I)
has d/dt = grad . (q', q'', h', I') with q'' and I' left free. The identity is then shown in
multiplier form: dE/dt + D - P - q'^T res - I^T res_circuit expands to exactly 0, where res
are the equations of motion (and the circuit equations) written as residuals. Along solutions
res = 0, so dE/dt + D - P = 0 for all parameter values, whatever the mass matrix (inerters
make it non-diagonal, so nothing is solved for). Nothing is simplified: after ``expand``
every term cancels. The proofs here check it term by term on the emitted expressions for a
given N.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import sympy as sp

from . import newton
from .equations import DerivedModel
from .symbols import ModelSymbols

SPLITS = ("paper", "physical")


@dataclass(frozen=True)
class EnergyBalance:
    """The three parts of dE/dt + D - P = 0: stored energy E [J], dissipation D and inflow P
    [W], as SymPy expressions in q, q', h, h' (and I)."""

    stored: sp.Expr
    dissipation: sp.Expr
    inflow: sp.Expr


def multiplied_residuals(s: ModelSymbols, circuit: bool = False) -> sp.Expr:
    """q'^T res (+ I^T res_circuit): the power of the equations of motion (W), zero along
    solutions; its expansion is what dE/dt + D - P must equal term by term."""
    res = newton.residuals(s, with_circuit=circuit)
    total = (s.qd.T * res)[0]
    if circuit:
        total += (s.current.T * newton.circuit_residuals(s))[0]
    return total


def time_derivative(expr: sp.Expr, s: ModelSymbols) -> sp.Expr:
    """d/dt of ``expr``: chain rule over q, q', h and I, with q'' and I' as free symbols."""
    if expr.free_symbols & set(s.hd):
        raise ValueError("d/dt of a term in the road rate h' would need the road acceleration")
    chains = [
        *zip(s.q, s.qd, strict=True),
        *zip(s.qd, s.qdd, strict=True),
        *zip(s.h, s.hd, strict=True),
        *zip(s.current, s.current_rate, strict=True),
    ]
    return sp.sympify(sum(expr.diff(v) * rate for v, rate in chains if v in expr.free_symbols))


def balance(model: DerivedModel, split: str = "paper", circuit: bool = False) -> EnergyBalance:
    """Stored energy, dissipation and inflow of ``split`` from the emitted energy terms."""
    if split not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
    e = model.energy
    paper = split == "paper"
    stored = e["kinetic"][0] + (e["potential_paper"] if paper else e["potential_physical"])[0]
    # The harvester's load and coil shares must add back up to its dissipation.
    dissipation = sum(e["harvested_power"]) + sum(e["coil_loss"])
    dissipation += sum(e["tire_dissipation_paper"] if paper else e["tire_loss_physical"])
    if circuit:
        c = model.circuit_energy
        stored += sum(c["magnetic"])
        dissipation += sum(c["coil_loss"]) + sum(c["harvested_power"])
    inflow = sum(e["input_power_paper"] if paper else e["road_power_physical"])
    return EnergyBalance(stored, dissipation, inflow)


@cache
def _derived(n: int) -> DerivedModel:
    """One derivation per unit count (its symbolic terms are cached on the instance)."""
    return DerivedModel(n)


def identity_residual(n: int, split: str = "paper", circuit: bool = False) -> sp.Expr:
    """dE/dt + D - P - q'^T res (- I^T res_circuit), expanded: zero exactly when the
    identity holds along solutions."""
    model = _derived(n)
    s = model.symbols
    b = balance(model, split, circuit)
    power = multiplied_residuals(s, circuit)
    return sp.expand(time_derivative(b.stored, s) + b.dissipation - b.inflow - power)


def two_port_residual(n: int) -> sp.Expr:
    """Electrical side of each harvester, summed: the mechanical power Bl I MR s' it absorbs
    equals d(L I^2/2)/dt + r I^2 + R I^2 along the circuit equation (zero if so)."""
    model = _derived(n)
    s = model.symbols
    c = model.circuit_energy
    stored = time_derivative(sum(c["magnetic"]), s)
    losses = sum(c["coil_loss"]) + sum(c["harvested_power"])
    circuit = (s.current.T * newton.circuit_residuals(s))[0]
    return sp.expand(sum(c["absorbed_power"]) - stored - losses + circuit)


def prove(n: int, split: str = "paper", circuit: bool = False) -> bool:
    """True if the energy identity of ``split`` (with/without the RL circuit) holds for n units."""
    return identity_residual(n, split, circuit) == 0

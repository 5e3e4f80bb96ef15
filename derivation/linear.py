"""Coefficients of expressions that are linear in chosen variables, without differentiation.

``Matrix.jacobian`` differentiates every entry by every variable, which dominates derivation
time and grows with the square of the unit count. For expressions known to be linear, one
expansion and one pass over the terms gives the same coefficients; anything non-linear in the
variables (a product of two of them, a power, a variable inside a function) raises.
"""

from __future__ import annotations

import sympy as sp


def linear_coefficients(
    exprs: sp.Matrix, variables: list[sp.Symbol]
) -> tuple[sp.Matrix, sp.Matrix]:
    """(A, b) with exprs == A * variables + b exactly; b collects variable-free terms.

    Every entry is expanded (so entries that cancel are exact zeros); raises for anything
    not linear in the variables, as :func:`affine_split` does.
    """
    A, b = affine_split(exprs, variables)
    return A.applyfunc(sp.expand_mul), b.applyfunc(sp.expand_mul)


def affine_split(exprs: sp.Matrix, variables: list[sp.Symbol]) -> tuple[sp.Matrix, sp.Matrix]:
    """(A, b) with exprs == A * variables + b, for expressions affine in the variables.

    Unlike :func:`linear_coefficients` nothing is expanded: one pass over the expression tree
    splits each sum and takes the one factor of each product that holds a variable, so terms
    free of the variables (e.g. inside ramps) stay as they are in ``b``. Raises where a
    variable sits in a product with another, in a power or inside a function.
    """
    index = {v: i for i, v in enumerate(variables)}
    memo: dict[sp.Basic, tuple[dict[int, sp.Expr], sp.Expr]] = {}

    def walk(e: sp.Basic) -> tuple[dict[int, sp.Expr], sp.Expr]:
        if e in memo:
            return memo[e]
        if e in index:
            out = ({index[e]: sp.Integer(1)}, sp.Integer(0))
        elif e.is_Atom:
            out = ({}, e)
        elif e.is_Add:
            parts = [walk(a) for a in e.args]
            columns: dict[int, list[sp.Expr]] = {}
            for coefficients, _ in parts:
                for j, c in coefficients.items():
                    columns.setdefault(j, []).append(c)
            free = all(not c for c, _ in parts)
            rest = e if free else sp.Add(*(r for _, r in parts))
            out = ({j: sp.Add(*cs) for j, cs in columns.items()}, rest)
        elif e.is_Mul:
            parts = [walk(a) for a in e.args]
            holding = [i for i, (c, _) in enumerate(parts) if c]
            if len(holding) > 1:
                raise ValueError(f"{e} is not affine in the variables (a product of two)")
            if not holding:
                out = ({}, e)
            else:
                i = holding[0]
                other = sp.Mul(*(a for k, a in enumerate(e.args) if k != i))
                coefficients, rest = parts[i]
                out = ({j: other * c for j, c in coefficients.items()}, other * rest)
        else:
            if any(walk(a)[0] for a in e.args):
                raise ValueError(f"{e} is not affine in the variables")
            out = ({}, e)
        memo[e] = out
        return out

    A = sp.zeros(len(exprs), len(variables))
    b = sp.zeros(len(exprs), 1)
    for row, expr in enumerate(exprs):
        coefficients, b[row] = walk(expr)
        for j, c in coefficients.items():
            A[row, j] = c
    return A, b

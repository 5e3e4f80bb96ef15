"""The ramp max(0, x) as an unevaluated SymPy function.

``sympy.Max(0, x)`` decides on construction whether it can drop an argument, which asks the
assumptions system about every argument; every rebuild (``xreplace``, ``expand``) repeats
that, and it dominated the derivation of the nonlinear vehicle. :class:`Ramp` is the same
function with nothing decided on construction: it is emitted as ``ca.fmax(0, x)`` and
lambdified as ``numpy.maximum(0, x)``.
"""

from __future__ import annotations

import sympy as sp


class Ramp(sp.Function):
    """max(0, x) of a real x, left unevaluated (see the module docstring)."""

    nargs = 1
    is_real = True
    is_extended_nonnegative = True

    @classmethod
    def eval(cls, x):
        if x.is_Number:
            return sp.Max(0, x)
        return None

    def fdiff(self, argindex: int = 1) -> sp.Expr:
        return sp.Heaviside(self.args[0])

    def _eval_rewrite_as_Max(self, x, **kwargs) -> sp.Expr:
        return sp.Max(0, x)

    def _numpycode(self, printer) -> str:
        return f"numpy.maximum(0, {printer._print(self.args[0])})"

    _lambdacode = _numpycode

"""SymPy -> CasADi Python source: a small memoised walker over the expression DAG.

Why not ``lambdify``: its string printer has no CasADi mapping for Piecewise, sign, Max and
friends and silently produces NumPy calls. Here every node type is mapped explicitly and an
unknown node raises ``TypeError``. Nodes referenced more than once become temporaries, so
shared subexpressions are computed once. Output is deterministic: traversal follows SymPy's
canonical argument order and temporaries are numbered in emission order.
"""

from __future__ import annotations

from collections import Counter

import sympy as sp

from .ramp import Ramp

_FUNCTIONS = {
    sp.sin: "ca.sin",
    sp.cos: "ca.cos",
    sp.tan: "ca.tan",
    sp.exp: "ca.exp",
    sp.log: "ca.log",
    sp.tanh: "ca.tanh",
    sp.Abs: "ca.fabs",
    sp.sign: "ca.sign",
}
_RELATIONS = {
    sp.StrictLessThan: "<",
    sp.LessThan: "<=",
    sp.StrictGreaterThan: ">",
    sp.GreaterThan: ">=",
}
_ATOMIC = (sp.Symbol, sp.Number)


class CasadiSourceWriter:
    """Turn SymPy expressions into CasADi SX source lines sharing common subexpressions.

    ``names`` maps every free symbol to the Python identifier that holds it in the generated
    function. Call :meth:`count` on every expression that will be emitted, then :meth:`emit`.
    """

    def __init__(self, names: dict[sp.Symbol, str], temp_prefix: str = "_t") -> None:
        self._names = dict(names)
        self._prefix = temp_prefix
        self._refs: Counter[sp.Basic] = Counter()
        self._done: dict[sp.Basic, str] = {}
        self.lines: list[str] = []

    @property
    def temporaries(self) -> int:
        return sum(1 for line in self.lines if line.startswith(self._prefix))

    def count(self, expr: sp.Basic) -> None:
        """Record one reference to ``expr``; children are counted once per distinct node."""
        stack = [expr]
        while stack:
            node = stack.pop()
            self._refs[node] += 1
            if self._refs[node] == 1 and not isinstance(node, _ATOMIC):
                stack.extend(reversed(node.args))

    def emit(self, expr: sp.Basic) -> str:
        """Source text for ``expr``; appends temporaries to :attr:`lines` as needed."""
        if expr in self._done:
            return self._done[expr]
        text = self._translate(expr)
        if self._refs[expr] > 1 and not isinstance(expr, _ATOMIC):
            name = f"{self._prefix}{self.temporaries}"
            self.lines.append(f"{name} = {text}")
            text = name
        self._done[expr] = text
        return text

    # --- node translations ---------------------------------------------------------------------
    def _translate(self, e: sp.Basic) -> str:
        if isinstance(e, sp.Symbol):
            if e not in self._names:
                raise TypeError(f"symbol {e} has no input variable in the generated function")
            return self._names[e]
        if isinstance(e, sp.Integer):
            return str(int(e))
        if isinstance(e, sp.Rational):
            return f"({e.p}/{e.q})"
        if isinstance(e, sp.Float):
            return repr(float(e))
        if isinstance(e, sp.Add):
            return self._add(e)
        if isinstance(e, sp.Mul):
            return self._mul(e)
        if isinstance(e, sp.Pow):
            return self._pow(e)
        if isinstance(e, sp.Piecewise):
            return self._piecewise(e.args)
        if isinstance(e, sp.Max | sp.Min):
            op = "ca.fmax" if isinstance(e, sp.Max) else "ca.fmin"
            args = [self.emit(a) for a in e.args]
            text = args[0]
            for a in args[1:]:
                text = f"{op}({text}, {a})"
            return text
        if isinstance(e, Ramp):
            return f"ca.fmax(0, {self.emit(e.args[0])})"
        if type(e) in _RELATIONS:
            lhs, rhs = (self._operand(a) for a in e.args)
            return f"({lhs} {_RELATIONS[type(e)]} {rhs})"
        if e.func in _FUNCTIONS:
            return f"{_FUNCTIONS[e.func]}({self.emit(e.args[0])})"
        raise TypeError(f"no CasADi translation for {type(e).__name__}: {e}")

    def _operand(self, e: sp.Basic) -> str:
        """Emit ``e`` parenthesised where it could bind looser than * or **."""
        text = self.emit(e)
        if isinstance(e, _ATOMIC) and not (isinstance(e, sp.Number) and e < 0):
            return text
        if text.isidentifier() or (text.startswith("(") and text.endswith(")")):
            return text
        return f"({text})"

    def _add(self, e: sp.Add) -> str:
        parts = [self.emit(a) for a in e.args]
        text = parts[0]
        for p in parts[1:]:
            text += f" - {p[1:]}" if p.startswith("-") else f" + {p}"
        return f"({text})"

    def _mul(self, e: sp.Mul) -> str:
        coeff, rest = e.as_coeff_Mul()
        numer, denom = [], []
        for f in sp.Mul.make_args(rest):
            if isinstance(f, sp.Pow) and f.exp.is_Integer and f.exp < 0:
                denom.append(self._operand(f.base if f.exp == -1 else sp.Pow(f.base, -f.exp)))
            else:
                numer.append(self._operand(f))
        sign = ""
        if coeff == -1:
            sign = "-"
        elif coeff != 1:
            c = self._operand(abs(coeff))
            sign = "-" if coeff < 0 else ""
            numer.insert(0, c)
        text = "*".join(numer) if numer else "1"
        if denom:
            text += "/" + (denom[0] if len(denom) == 1 else "(" + "*".join(denom) + ")")
        return sign + text

    def _pow(self, e: sp.Pow) -> str:
        base, exp = e.args
        if exp == sp.Rational(1, 2):
            return f"ca.sqrt({self.emit(base)})"
        if exp == sp.Rational(-1, 2):
            return f"1/ca.sqrt({self.emit(base)})"
        if exp.is_Integer and exp < 0:
            inner = self._operand(base if exp == -1 else sp.Pow(base, -exp))
            return f"1/{inner}"
        return f"{self._operand(base)}**{self._operand(exp)}"

    def _piecewise(self, pieces: tuple) -> str:
        (value, cond), rest = pieces[0], pieces[1:]
        if cond is sp.true:
            return self.emit(value)
        if not rest:
            raise TypeError("Piecewise without a default branch has no CasADi translation")
        return f"ca.if_else({self.emit(cond)}, {self.emit(value)}, {self._piecewise(rest)})"

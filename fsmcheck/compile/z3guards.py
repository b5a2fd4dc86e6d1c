"""Guards as z3 formulas. The only module of fsmcheck that imports z3.

A :class:`GuardSolver` holds one boolean z3 variable per input signal of a machine and
one bounded integer (or boolean) per variable, and answers "which input symbol satisfies
these guards?" with a concrete, small witness.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import z3

from ..model import expr as E
from ..model.machine import Variable
from ..model.trace import Valuation

Witness = tuple[frozenset[str], Valuation]


class GuardSolver:
    """Satisfiability of guards over ``signals`` and bounded ``variables``.

    Examples
    --------
    >>> from fsmcheck.model.expr import Signal, And, Not
    >>> gs = GuardSolver(["a", "b"])
    >>> gs.find(And((Signal("a"), Not(Signal("b")))))
    (frozenset({'a'}), ())
    >>> gs.find(And((Signal("a"), Not(Signal("a"))))) is None
    True
    """

    def __init__(self, signals: Sequence[str], variables: Sequence[Variable] = ()):
        self.signals = tuple(signals)
        self.variables = tuple(variables)
        self._sig = {s: z3.Bool(f"sig!{s}") for s in self.signals}
        self._var: dict[str, Any] = {}
        self._ranges: list[Any] = []
        for v in self.variables:
            if v.is_bool:
                self._var[v.name] = z3.Bool(f"var!{v.name}")
            else:
                x = z3.Int(f"var!{v.name}")
                self._var[v.name] = x
                self._ranges.append(z3.And(x >= v.low, x <= v.high))
        self._solver = z3.Solver()
        self._solver.add(*self._ranges)

    def formula(self, e: E.Expr, fixed: Mapping[str, bool] | None = None,
                state: Mapping[str | None, str] | None = None) -> Any:
        """``e`` as a z3 term; signals in ``fixed`` are constants (e.g. outputs)."""
        fixed = fixed or {}

        def go(x: E.Expr) -> Any:
            if isinstance(x, E.Const):
                return z3.BoolVal(x.value)
            if isinstance(x, E.Signal):
                if x.name in fixed:
                    return z3.BoolVal(fixed[x.name])
                return self._sig[x.name]
            if isinstance(x, E.Var):
                return self._var[x.name]
            if isinstance(x, E.InState):
                return z3.BoolVal(state is not None and state.get(x.member) == x.state)
            if isinstance(x, E.IntLit):
                return z3.IntVal(x.value)
            if isinstance(x, E.Neg):
                return -go(x.arg)
            if isinstance(x, E.Arith):
                a, b = go(x.left), go(x.right)
                return a + b if x.op == "+" else a - b if x.op == "-" else a * b
            if isinstance(x, E.Compare):
                a, b = go(x.left), go(x.right)
                return {"==": lambda: a == b, "!=": lambda: a != b, "<": lambda: a < b,
                        "<=": lambda: a <= b, ">": lambda: a > b,
                        ">=": lambda: a >= b}[x.op]()
            if isinstance(x, E.Not):
                return z3.Not(go(x.arg))
            if isinstance(x, E.And):
                return z3.And(*[go(a) for a in x.args])
            if isinstance(x, E.Or):
                return z3.Or(*[go(a) for a in x.args])
            raise TypeError(f"not an expression: {x!r}")

        return go(e)

    def some_signal_present(self) -> Any:
        return z3.Or(*self._sig.values()) if self._sig else z3.BoolVal(False)

    def find(self, *constraints: E.Expr | Any, minimise: bool = True) -> Witness | None:
        """An input symbol (and valuation) satisfying every constraint, or None.

        Constraints are fsmcheck expressions or z3 terms. With ``minimise``, as few
        signals as possible are present (greedily), so that witnesses read well:
        ``{timeR, isCar}`` rather than every signal at once.
        """
        terms = [c if z3.is_expr(c) else self.formula(c) for c in constraints]
        s = self._solver
        s.push()
        try:
            s.add(*terms)
            if s.check() != z3.sat:
                return None
            model = s.model()
            if minimise:
                for name in self.signals:
                    var = self._sig[name]
                    if z3.is_true(model.eval(var, model_completion=True)):
                        s.push()
                        s.add(z3.Not(var))
                        if s.check() == z3.sat:
                            model = s.model()
                            s.pop()
                            s.add(z3.Not(var))  # keep it absent for the rest
                        else:
                            s.pop()
                            s.add(var)
            present = frozenset(
                n for n, v in self._sig.items()
                if z3.is_true(model.eval(v, model_completion=True))
            )
            vals: list[tuple[str, int | bool]] = []
            for v in self.variables:
                val = model.eval(self._var[v.name], model_completion=True)
                vals.append((v.name, z3.is_true(val) if v.is_bool else val.as_long()))
            return present, tuple(vals)
        finally:
            s.pop()

    def is_satisfiable(self, *constraints: E.Expr | Any) -> bool:
        return self.find(*constraints, minimise=False) is not None

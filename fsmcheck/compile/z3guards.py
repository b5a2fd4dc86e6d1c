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
from ..model.signals import groups
from ..model.trace import Valuation

Witness = tuple[frozenset[str], Valuation]
NO_LIMIT = 4294967295  # z3's "no timeout" (milliseconds)


class SolverTimeout(TimeoutError):
    """z3 gave up on a query (its time limit, see :meth:`GuardSolver.time_limit`)."""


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
        # An enumerated signal has at most one value in a reaction (model/signals.py).
        for names in groups(self.signals).values():
            if len(names) > 1:
                self._solver.add(z3.AtMost(*(self._sig[n] for n in names), 1))
        # Building terms through z3's Python API costs far more than solving them, and
        # an ``else`` guard repeats every other guard of its state: translate each
        # distinct sub-expression once.
        self._terms: dict[E.Expr, Any] = {}
        self._literals: dict[object, Any] = {}
        self._absent = {n: z3.Not(v) for n, v in self._sig.items()}
        self._some: Any = None
        self._bounds: dict[tuple[str, str, int], Any] = {}

    def formula(self, e: E.Expr, fixed: Mapping[str, bool] | None = None,
                state: Mapping[str | None, str] | None = None) -> Any:
        """``e`` as a z3 term; signals in ``fixed`` are constants (e.g. outputs)."""
        fixed = fixed or {}
        cache: dict[E.Expr, Any] = self._terms if not fixed and state is None else {}

        def go(x: E.Expr) -> Any:
            term = cache.get(x)
            if term is None:
                term = cache[x] = build(x)
            return term

        def build(x: E.Expr) -> Any:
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
        if self._some is None:
            self._some = z3.Or(*self._sig.values()) if self._sig else z3.BoolVal(False)
        return self._some

    def _literal(self, c: E.Expr | Any) -> Any:
        """A boolean constant defined (once, in the base solver) to equal ``c``.

        Queries then pass literals as assumptions to ``check``: no term is built and no
        push/pop happens per query, which is what makes a machine with hundreds of guard
        pairs fast.
        """
        is_term = z3.is_expr(c)
        key: object = ("term", c.get_id()) if is_term else c  # type: ignore[union-attr]
        known = self._literals.get(key)
        if known is not None:
            return known[0]
        lit = z3.Bool(f"g!{len(self._literals)}")
        self._solver.add(lit == (c if is_term else self.formula(c)))
        self._literals[key] = (lit, c)  # keeps c alive, so that its id is not reused
        return lit

    def find(self, *constraints: E.Expr | Any, minimise: bool = True) -> Witness | None:
        """An input symbol (and valuation) satisfying every constraint, or None.

        Constraints are fsmcheck expressions or z3 terms. With ``minimise`` the witness
        is the canonical one: signals are decided in declaration order, each absent when
        it can be (given the earlier decisions), then each variable takes its least
        possible value (``false`` before ``true``). So no present signal can be dropped
        (``{timeR, isCar}``, not every signal at once), and the answer depends only on
        the constraints, never on which model z3 happened to find first (that depends on
        everything asked before in the process).
        """
        s = self._solver
        assumed = [self._literal(c) for c in constraints]
        if not self._sat(*assumed):
            return None
        model = s.model()
        if not minimise:
            return self._read(model)
        if all(not z3.is_expr(c) for c in constraints):
            relevant = frozenset().union(*(E.signals_of(c) for c in constraints))
        else:
            relevant = frozenset(self.signals)
        present: list[str] = []
        for name in self.signals:
            var = self._sig[name]
            # A signal no constraint reads is absent in some witness: no query needed.
            # Otherwise the current model answers "can it be absent?" when it already
            # has it absent; only the remaining case needs z3.
            if name in relevant and z3.is_true(model.eval(var, model_completion=True)):
                if self._sat(*assumed, self._absent[name]):
                    model = s.model()
                else:
                    assumed.append(var)
                    present.append(name)
                    continue
            assumed.append(self._absent[name])
        vals: list[tuple[str, int | bool]] = []
        for v in self.variables:
            x = self._var[v.name]
            if v.is_bool:
                value: int | bool = z3.is_true(model.eval(x, model_completion=True))
                if value and self._sat(*assumed, self._value_is(v.name, False)):
                    model, value = s.model(), False
                assumed.append(self._value_is(v.name, value))
            else:
                low, high = v.low, model.eval(x, model_completion=True).as_long()
                while low < high:  # the least value: binary search below the model's
                    mid = (low + high) // 2
                    if self._sat(*assumed, self._bound(v.name, mid)):
                        model = s.model()
                        high = model.eval(x, model_completion=True).as_long()
                    else:
                        low = mid + 1
                value = low
                assumed.append(self._value_is(v.name, value))
            vals.append((v.name, value))
        return frozenset(present), tuple(vals)

    def time_limit(self, seconds: float | None) -> None:
        """Give every later query at most ``seconds`` (None: no limit); a query that
        runs out raises :class:`SolverTimeout`."""
        self._solver.set(timeout=NO_LIMIT if seconds is None else max(1, int(seconds * 1000)))

    def _sat(self, *assumed: Any) -> bool:
        r = self._solver.check(*assumed)
        if r == z3.unknown:
            raise SolverTimeout(self._solver.reason_unknown())
        return bool(r == z3.sat)

    def _bound(self, name: str, value: int) -> Any:
        """The literal for ``name <= value`` (kept, so that repeated queries reuse it)."""
        key = ("<=", name, value)
        if key not in self._bounds:
            self._bounds[key] = self._literal(self._var[name] <= value)
        return self._bounds[key]

    def _value_is(self, name: str, value: int | bool) -> Any:
        """The literal for ``name == value``."""
        key = ("==", name, int(value))
        if key not in self._bounds:
            x = self._var[name]
            term = (x if value else z3.Not(x)) if isinstance(value, bool) else x == value
            self._bounds[key] = self._literal(term)
        return self._bounds[key]

    def _read(self, model: Any) -> Witness:
        present = frozenset(
            n for n, v in self._sig.items() if z3.is_true(model.eval(v, model_completion=True))
        )
        vals: list[tuple[str, int | bool]] = []
        for v in self.variables:
            val = model.eval(self._var[v.name], model_completion=True)
            vals.append((v.name, z3.is_true(val) if v.is_bool else val.as_long()))
        return present, tuple(vals)

    def is_satisfiable(self, *constraints: E.Expr | Any) -> bool:
        return self.find(*constraints, minimise=False) is not None

"""Expressions rewritten for a composition: signals fixed, variables renamed, folded."""

from __future__ import annotations

from collections.abc import Mapping

from ..model import expr as E


def _literal(e: E.Expr) -> bool:
    return isinstance(e, (E.Const, E.IntLit))


def _value(e: E.Expr) -> int | bool:
    assert isinstance(e, (E.Const, E.IntLit))
    return e.value


def specialise(e: E.Expr, signals: Mapping[str, bool], variables: Mapping[str, str],
               values: Mapping[str, int | bool] | None = None) -> E.Expr:
    """``e`` with the signals in ``signals`` replaced by constants, the variables renamed
    as ``variables`` says (or replaced by their ``values``), and constants folded away.

    >>> from fsmcheck.model.expr import And, Signal, Var, Compare, IntLit, to_text
    >>> g = And((Signal("a"), Compare("==", Var("n"), IntLit(1)), Signal("b")))
    >>> to_text(specialise(g, {"a": True}, {"n": "M.n"}))
    'M.n == 1 && b'
    >>> specialise(g, {"b": False}, {})
    Const(value=False)
    >>> specialise(g, {"a": True}, {}, {"n": 1})
    Signal(name='b')
    """
    vals = values or {}
    # Integer arithmetic is folded only when evaluating (values given): written out, a
    # folded negative literal would not read back as the same tree.
    fold = values is not None

    def go(x: E.Expr) -> E.Expr:
        return specialise(x, signals, variables, vals)

    if isinstance(e, E.Signal):
        return E.Const(signals[e.name]) if e.name in signals else e
    if isinstance(e, E.Var):
        if e.name in vals:
            v = vals[e.name]
            return E.Const(v) if isinstance(v, bool) else E.IntLit(v)
        return E.Var(variables.get(e.name, e.name))
    if isinstance(e, E.Not):
        return E.negate(go(e.arg))
    if isinstance(e, E.And):
        return E.conj(*(go(a) for a in e.args))
    if isinstance(e, E.Or):
        return E.disj(*(go(a) for a in e.args))
    if isinstance(e, E.Neg):
        a = go(e.arg)
        return E.IntLit(-int(_value(a))) if fold and isinstance(a, E.IntLit) else E.Neg(a)
    if isinstance(e, E.Arith):
        left, right = go(e.left), go(e.right)
        if fold and isinstance(left, E.IntLit) and isinstance(right, E.IntLit):
            return E.IntLit(int(E.value_of(E.Arith(e.op, left, right), frozenset())))
        return E.Arith(e.op, left, right)
    if isinstance(e, E.Compare):
        left, right = go(e.left), go(e.right)
        if _literal(left) and _literal(right):
            return E.Const(E.holds(E.Compare(e.op, left, right), frozenset()))
        return E.Compare(e.op, left, right)
    return e

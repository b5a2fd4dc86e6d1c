"""Expressions rewritten for a composition: signals fixed, variables renamed, folded."""

from __future__ import annotations

from collections.abc import Mapping

from ..model import expr as E


def specialise(e: E.Expr, signals: Mapping[str, bool],
               variables: Mapping[str, str]) -> E.Expr:
    """``e`` with the signals in ``signals`` replaced by constants, the variables renamed
    as ``variables`` says, and constants folded away.

    >>> from fsmcheck.model.expr import And, Signal, Var, Compare, IntLit, to_text
    >>> g = And((Signal("a"), Compare("==", Var("n"), IntLit(1)), Signal("b")))
    >>> to_text(specialise(g, {"a": True}, {"n": "M.n"}))
    'M.n == 1 && b'
    >>> specialise(g, {"b": False}, {})
    Const(value=False)
    """
    if isinstance(e, E.Signal):
        return E.Const(signals[e.name]) if e.name in signals else e
    if isinstance(e, E.Var):
        return E.Var(variables.get(e.name, e.name))
    if isinstance(e, E.Not):
        a = specialise(e.arg, signals, variables)
        return E.negate(a)
    if isinstance(e, E.And):
        return E.conj(*(specialise(a, signals, variables) for a in e.args))
    if isinstance(e, E.Or):
        return E.disj(*(specialise(a, signals, variables) for a in e.args))
    if isinstance(e, E.Neg):
        return E.Neg(specialise(e.arg, signals, variables))
    if isinstance(e, E.Arith):
        return E.Arith(e.op, specialise(e.left, signals, variables),
                       specialise(e.right, signals, variables))
    if isinstance(e, E.Compare):
        left = specialise(e.left, signals, variables)
        right = specialise(e.right, signals, variables)
        if isinstance(left, E.Const) and isinstance(right, E.Const):
            return E.Const(E.holds(E.Compare(e.op, left, right), frozenset()))
        return E.Compare(e.op, left, right)
    return e

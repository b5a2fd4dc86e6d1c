"""LTL formulas in negation normal form: negations pushed onto the atoms, over
``&& || X U R`` only, then simplified (constants folded, redundant operators removed).

The tableau (:mod:`.ltl_tableau`) reads formulas in this form; :func:`is_cosafe` tells
the checker when a violation has a bad prefix.
"""

from __future__ import annotations

from ..lang.formula import (
    FALSE,
    TRUE,
    Always,
    And,
    Atom,
    Eventually,
    Formula,
    Iff,
    Implies,
    Next,
    Not,
    Or,
    Quantified,
    Release,
    Until,
    WeakUntil,
    to_string,
)
from ..model import expr as E


def nnf(f: Formula, negated: bool = False) -> Formula:
    """``f`` (or ``!f``) with negations on atoms only, over ``&& || X U R``.

    >>> from fsmcheck.lang.formula import parse
    >>> to_string(nnf(parse("!G (p -> F q)")))
    'true U (p && false R !q)'
    """
    if isinstance(f, Atom):
        if isinstance(f.expr, E.Const):
            return FALSE if f.expr.value == negated else TRUE
        return Not(f) if negated else f
    if isinstance(f, Not):
        return nnf(f.arg, not negated)
    if isinstance(f, And):
        a, b = nnf(f.left, negated), nnf(f.right, negated)
        return Or(a, b) if negated else And(a, b)
    if isinstance(f, Or):
        a, b = nnf(f.left, negated), nnf(f.right, negated)
        return And(a, b) if negated else Or(a, b)
    if isinstance(f, Implies):
        return nnf(Or(Not(f.left), f.right), negated)
    if isinstance(f, Iff):
        return nnf(Or(And(f.left, f.right), And(Not(f.left), Not(f.right))), negated)
    if isinstance(f, Next):
        return Next(nnf(f.arg, negated))
    if isinstance(f, Always):  # G a = false R a
        return Until(TRUE, nnf(f.arg, True)) if negated else Release(FALSE, nnf(f.arg))
    if isinstance(f, Eventually):  # F a = true U a
        return Release(FALSE, nnf(f.arg, True)) if negated else Until(TRUE, nnf(f.arg))
    if isinstance(f, Until):
        a, b = nnf(f.left, negated), nnf(f.right, negated)
        return Release(a, b) if negated else Until(a, b)
    if isinstance(f, Release):
        a, b = nnf(f.left, negated), nnf(f.right, negated)
        return Until(a, b) if negated else Release(a, b)
    if isinstance(f, WeakUntil):  # a W b = b R (a || b)
        return nnf(Release(f.right, Or(f.left, f.right)), negated)
    if isinstance(f, Quantified):
        raise ValueError(f"'{to_string(f)}' is CTL, not LTL")
    raise TypeError(f"not a formula: {f!r}")


def simplify(f: Formula) -> Formula:
    """``f`` in negation normal form, with constants folded and redundant operators
    removed (``F F a = F a``, ``G G a = G a``, ``a && a = a``, ``a && !a = false``...).

    >>> from fsmcheck.lang.formula import parse
    >>> to_string(simplify(parse("F F (p && true) || false")))
    'true U p'
    >>> to_string(simplify(parse("X (p && !p) || G true")))
    'true'
    """
    return _simplify(nnf(f))


def negation(f: Formula) -> Formula:
    """The complement of a literal (an atom or a negated atom)."""
    return f.arg if isinstance(f, Not) else Not(f)


def _simplify(f: Formula) -> Formula:
    if isinstance(f, (Atom, Not)):
        return f
    if isinstance(f, And):
        a, b = _simplify(f.left), _simplify(f.right)
        if a == FALSE or b == FALSE or a == negation(b):
            return FALSE
        if a in (TRUE, b):
            return b
        if b == TRUE:
            return a
        return And(a, b)
    if isinstance(f, Or):
        a, b = _simplify(f.left), _simplify(f.right)
        if a == TRUE or b == TRUE or a == negation(b):
            return TRUE
        if a in (FALSE, b):
            return b
        if b == FALSE:
            return a
        return Or(a, b)
    if isinstance(f, Next):
        a = _simplify(f.arg)
        return a if a in (TRUE, FALSE) else Next(a)
    if isinstance(f, Until):
        a, b = _simplify(f.left), _simplify(f.right)
        if b in (TRUE, FALSE) or a in (FALSE, b):
            return b
        if a == TRUE and isinstance(b, Until) and b.left == TRUE:
            return b  # F F x = F x
        return Until(a, b)
    if isinstance(f, Release):
        a, b = _simplify(f.left), _simplify(f.right)
        if b in (TRUE, FALSE) or a in (TRUE, b):
            return b
        if a == FALSE and isinstance(b, Release) and b.left == FALSE:
            return b  # G G x = G x
        return Release(a, b)
    raise TypeError(f"not in negation normal form: {f!r}")


def is_cosafe(f: Formula) -> bool:
    """Whether the NNF formula ``f`` uses only ``X U && ||`` (a co-safety formula: every
    run that satisfies it has a finite prefix all of whose continuations do)."""
    if isinstance(f, (Atom, Not)):
        return True
    if isinstance(f, Release):
        return False
    if isinstance(f, (And, Or, Until)):
        return is_cosafe(f.left) and is_cosafe(f.right)
    if isinstance(f, Next):
        return is_cosafe(f.arg)
    return False

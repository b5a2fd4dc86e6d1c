"""LTL formulas in negation normal form: negations pushed onto the atoms, over
``&& || X U R`` only, then simplified (constants folded, redundant operators removed).

The tableau (:mod:`.ltl_tableau`) reads formulas in this form; :func:`is_cosafe` tells
the checker when a violation has a bad prefix.
"""

from __future__ import annotations

from collections.abc import Callable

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

MAX_NORMAL_SIZE = 100_000  # operators and atoms of a formula in negation normal form


class FormulaTooLarge(ValueError):
    """A formula whose negation normal form would have more than
    :data:`MAX_NORMAL_SIZE` operators and atoms: ``a W b`` and ``a <-> b`` repeat
    their operands there, so ``a W a W ... W a`` doubles with every ``W``."""

    def __init__(self, size: int):
        super().__init__(
            f"its negation normal form has {size:,} operators and atoms (W and <-> repeat "
            f"their operands there), more than the {MAX_NORMAL_SIZE:,} fsmcheck translates")
        self.size = size


def normal_size(f: Formula, negated: bool = False) -> int:
    """How many operators and atoms :func:`nnf` gives ``f`` (or ``!f``), counted over
    the formula as written (each subformula once per polarity), without building it.

    >>> from fsmcheck.lang.formula import parse
    >>> normal_size(parse("p W q")), normal_size(parse("p W p W p W p"))
    (5, 29)
    """
    known: dict[tuple[int, bool], int] = {}

    def size(g: Formula, neg: bool) -> int:
        key = (id(g), neg)
        if key not in known:
            known[key] = _size_of(g, neg, size)
        return known[key]

    return size(f, negated)


def _size_of(f: Formula, neg: bool, size: Callable[[Formula, bool], int]) -> int:
    """One step of :func:`normal_size`, mirroring :func:`nnf`'s cases."""
    if isinstance(f, Atom):
        return 2 if neg and not isinstance(f.expr, E.Const) else 1
    if isinstance(f, Not):
        return size(f.arg, not neg)
    if isinstance(f, (And, Or, Until, Release)):
        return 1 + size(f.left, neg) + size(f.right, neg)
    if isinstance(f, Implies):
        return 1 + size(f.left, not neg) + size(f.right, neg)
    if isinstance(f, Iff):
        return 3 + sum(size(g, n) for g in (f.left, f.right) for n in (neg, not neg))
    if isinstance(f, Next):
        return 1 + size(f.arg, neg)
    if isinstance(f, (Always, Eventually)):
        return 2 + size(f.arg, neg)
    if isinstance(f, WeakUntil):  # b R (a || b)
        return 2 + size(f.left, neg) + 2 * size(f.right, neg)
    return 1


def nnf(f: Formula, negated: bool = False) -> Formula:
    """``f`` (or ``!f``) with negations on atoms only, over ``&& || X U R``.

    >>> from fsmcheck.lang.formula import parse
    >>> to_string(nnf(parse("!G (p -> F q)")))
    'true U (p && false R !q)'

    Raises
    ------
    FormulaTooLarge
        When the result would have more than :data:`MAX_NORMAL_SIZE` operators.
    """
    size = normal_size(f, negated)
    if size > MAX_NORMAL_SIZE:
        raise FormulaTooLarge(size)
    return _nnf(f, negated)


def _nnf(f: Formula, negated: bool = False) -> Formula:
    if isinstance(f, Atom):
        if isinstance(f.expr, E.Const):
            return FALSE if f.expr.value == negated else TRUE
        return Not(f) if negated else f
    if isinstance(f, Not):
        return _nnf(f.arg, not negated)
    if isinstance(f, And):
        a, b = _nnf(f.left, negated), _nnf(f.right, negated)
        return Or(a, b) if negated else And(a, b)
    if isinstance(f, Or):
        a, b = _nnf(f.left, negated), _nnf(f.right, negated)
        return And(a, b) if negated else Or(a, b)
    if isinstance(f, Implies):
        return _nnf(Or(Not(f.left), f.right), negated)
    if isinstance(f, Iff):
        return _nnf(Or(And(f.left, f.right), And(Not(f.left), Not(f.right))), negated)
    if isinstance(f, Next):
        return Next(_nnf(f.arg, negated))
    if isinstance(f, Always):  # G a = false R a
        return Until(TRUE, _nnf(f.arg, True)) if negated else Release(FALSE, _nnf(f.arg))
    if isinstance(f, Eventually):  # F a = true U a
        return Release(FALSE, _nnf(f.arg, True)) if negated else Until(TRUE, _nnf(f.arg))
    if isinstance(f, Until):
        a, b = _nnf(f.left, negated), _nnf(f.right, negated)
        return Release(a, b) if negated else Until(a, b)
    if isinstance(f, Release):
        a, b = _nnf(f.left, negated), _nnf(f.right, negated)
        return Until(a, b) if negated else Release(a, b)
    if isinstance(f, WeakUntil):  # a W b = b R (a || b)
        return _nnf(Release(f.right, Or(f.left, f.right)), negated)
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

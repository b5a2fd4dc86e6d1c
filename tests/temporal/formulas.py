"""Hypothesis strategies for temporal formulas over the atoms of random machines."""

from __future__ import annotations

from collections.abc import Sequence

from hypothesis import strategies as st

from fsmcheck.lang import formula as T
from fsmcheck.model import expr as E


def atoms(signals: Sequence[str] = ("a", "b", "x", "y"),
          states: Sequence[str] = ("s0", "s1")) -> st.SearchStrategy[T.Formula]:
    pool: list[E.Expr] = [*(E.Signal(s) for s in signals), *(E.InState(s) for s in states)]
    return st.sampled_from(pool).map(T.Atom)


def ltl_formulas(base: st.SearchStrategy[T.Formula] | None = None,
                 max_leaves: int = 8, with_next: bool = True) -> st.SearchStrategy[T.Formula]:
    leaf = base if base is not None else atoms()
    leaf = st.one_of(leaf, st.sampled_from([T.TRUE, T.FALSE]))

    def extend(sub: st.SearchStrategy[T.Formula]) -> st.SearchStrategy[T.Formula]:
        unary = st.sampled_from([T.Not, T.Always, T.Eventually, *([T.Next] if with_next
                                                                  else [])])
        binary = st.sampled_from([T.And, T.Or, T.Implies, T.Iff, T.Until, T.Release,
                                  T.WeakUntil])
        return st.one_of(st.tuples(unary, sub).map(lambda p: p[0](p[1])),
                         st.tuples(binary, sub, sub).map(lambda p: p[0](p[1], p[2])))

    return st.recursive(leaf, extend, max_leaves=max_leaves)


def ctl_formulas(max_leaves: int = 8) -> st.SearchStrategy[T.Formula]:
    leaf = st.one_of(atoms(), st.sampled_from([T.TRUE, T.FALSE]))

    def extend(sub: st.SearchStrategy[T.Formula]) -> st.SearchStrategy[T.Formula]:
        unary = st.sampled_from([T.Next, T.Always, T.Eventually])
        path = st.sampled_from(["A", "E"])
        return st.one_of(
            sub.map(T.Not),
            st.tuples(st.sampled_from([T.And, T.Or, T.Implies, T.Iff]), sub, sub)
            .map(lambda p: p[0](p[1], p[2])),
            st.tuples(path, unary, sub).map(lambda p: T.Quantified(p[0], p[1](p[2]))),
            st.tuples(path, st.sampled_from([T.Until, T.WeakUntil]), sub, sub)
            .map(lambda p: T.Quantified(p[0], p[1](p[2], p[3]))),
        )

    return st.recursive(leaf, extend, max_leaves=max_leaves)

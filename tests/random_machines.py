"""Hypothesis strategies shared by the property tests: guards, machines, input sequences.

Machines are built directly from the model (``fsmcheck.model``), not from text, so that
the analyses are tested on trees the parser might never produce; every transition gets
its own line number (``10 + index``) so that witnesses naming lines can be checked.
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import combinations

from hypothesis import strategies as st

from fsmcheck.model import expr as E
from fsmcheck.model.machine import (
    Assignment,
    Machine,
    Symbol,
    Transition,
    Variable,
    resolve_else,
)

INPUT_POOL = ("a", "b", "c", "d")
OUTPUT_POOL = ("x", "y")
FIRST_LINE = 10


def guards(inputs: Sequence[str], max_leaves: int = 6) -> st.SearchStrategy[E.Expr]:
    """Boolean formulas over ``inputs`` as raw expression trees (And/Or of 2 or 3)."""
    atoms: st.SearchStrategy[E.Expr] = st.one_of(
        st.sampled_from([E.Signal(s) for s in inputs]),
        st.sampled_from([E.TRUE, E.FALSE]),
    )

    def extend(sub: st.SearchStrategy[E.Expr]) -> st.SearchStrategy[E.Expr]:
        return st.one_of(
            sub.map(E.Not),
            st.lists(sub, min_size=2, max_size=3).map(lambda xs: E.And(tuple(xs))),
            st.lists(sub, min_size=2, max_size=3).map(lambda xs: E.Or(tuple(xs))),
        )

    return st.recursive(atoms, extend, max_leaves=max_leaves)


def int_exprs(variables: Sequence[str], max_leaves: int = 4) -> st.SearchStrategy[E.Expr]:
    """Integer expressions: variables, literals (non-negative: ``-3`` is written, and
    parsed, as negation of the literal 3), negation, ``+ - *``."""
    atoms: st.SearchStrategy[E.Expr] = st.one_of(
        st.sampled_from([E.Var(v) for v in variables]),
        st.integers(0, 20).map(E.IntLit),
    )

    def extend(sub: st.SearchStrategy[E.Expr]) -> st.SearchStrategy[E.Expr]:
        return st.one_of(
            sub.map(E.Neg),
            st.builds(E.Arith, st.sampled_from(["+", "-", "*"]), sub, sub),
        )

    return st.recursive(atoms, extend, max_leaves=max_leaves)


def extended_guards(signals: Sequence[str], int_vars: Sequence[str],
                    bool_vars: Sequence[str]) -> st.SearchStrategy[E.Expr]:
    """Guards over signals, boolean variables and comparisons of integer expressions."""
    comparisons = st.builds(E.Compare, st.sampled_from(["==", "!=", "<", "<=", ">", ">="]),
                            int_exprs(int_vars), int_exprs(int_vars))
    atoms: st.SearchStrategy[E.Expr] = st.one_of(
        st.sampled_from([E.Signal(s) for s in signals] + [E.Var(v) for v in bool_vars]),
        st.sampled_from([E.TRUE, E.FALSE]),
        comparisons,
    )

    def extend(sub: st.SearchStrategy[E.Expr]) -> st.SearchStrategy[E.Expr]:
        return st.one_of(
            sub.map(E.Not),
            st.lists(sub, min_size=2, max_size=3).map(lambda xs: E.And(tuple(xs))),
            st.lists(sub, min_size=2, max_size=3).map(lambda xs: E.Or(tuple(xs))),
        )

    return st.recursive(atoms, extend, max_leaves=6)


def _numbered(raw: list[Transition]) -> tuple[Transition, ...]:
    lines = [Transition(t.source, t.target, t.guard, t.outputs, t.is_else, (),
                        FIRST_LINE + i) for i, t in enumerate(raw)]
    return resolve_else(lines)


@st.composite
def machines(draw: st.DrawFn, max_inputs: int = 4, max_states: int = 5) -> Machine:
    """Small pure-signal machines: 1..max_inputs inputs, 1..max_states states, random
    guards, some ``else`` transitions, sometimes ``stutter``, sometimes several initial
    states; deterministic or not, receptive or not."""
    inputs = INPUT_POOL[: draw(st.integers(1, max_inputs))]
    states = [f"s{k}" for k in range(draw(st.integers(1, max_states)))]
    initial = draw(st.one_of(
        st.sampled_from(states).map(lambda s: [s]),
        st.lists(st.sampled_from(states), min_size=1, max_size=3, unique=True),
    ))
    raw: list[Transition] = []
    for s in states:
        for _ in range(draw(st.integers(0, 3))):
            raw.append(Transition(s, draw(st.sampled_from(states)), draw(guards(inputs)),
                                  draw(st.frozensets(st.sampled_from(OUTPUT_POOL)))))
        if draw(st.booleans()):
            at = draw(st.integers(0, len(raw)))  # else need not come last
            raw.insert(at, Transition(s, draw(st.sampled_from(states)), E.TRUE,
                                      draw(st.frozensets(st.sampled_from(OUTPUT_POOL))),
                                      is_else=True))
    return Machine("Random", inputs, OUTPUT_POOL, tuple(states), tuple(initial),
                   _numbered(raw), draw(st.booleans()))


@st.composite
def deterministic_machines(draw: st.DrawFn, max_inputs: int = 3,
                           max_states: int = 4) -> Machine:
    """Deterministic by construction: the guards of a state form a decision list
    (``g1``, ``!g1 && g2``, ...), then optionally ``else`` (receptive only then)."""
    inputs = INPUT_POOL[: draw(st.integers(1, max_inputs))]
    states = [f"s{k}" for k in range(draw(st.integers(1, max_states)))]
    raw: list[Transition] = []
    for s in states:
        earlier: list[E.Expr] = []
        for _ in range(draw(st.integers(0, 3))):
            g = draw(guards(inputs, max_leaves=3))
            raw.append(Transition(s, draw(st.sampled_from(states)),
                                  E.conj(*(E.Not(e) for e in earlier), g),
                                  draw(st.frozensets(st.sampled_from(OUTPUT_POOL)))))
            earlier.append(g)
        if draw(st.booleans()):
            raw.append(Transition(s, draw(st.sampled_from(states)), E.TRUE,
                                  draw(st.frozensets(st.sampled_from(OUTPUT_POOL))),
                                  is_else=True))
    return Machine("Det", inputs, OUTPUT_POOL, tuple(states), (draw(st.sampled_from(states)),),
                   _numbered(raw), draw(st.booleans()))


def _small_ints(variable: str) -> st.SearchStrategy[E.Expr]:
    """``n``, ``n + 1``, ``n - 2``, ``3``...: values near a 0..3 range, some outside."""
    atoms = st.one_of(st.just(E.Var(variable)), st.integers(0, 3).map(E.IntLit))
    return st.recursive(atoms, lambda sub: st.builds(E.Arith, st.sampled_from(["+", "-"]),
                                                      sub, sub), max_leaves=3)


def _small_guards(signals: Sequence[str], variable: str,
                  flag: str) -> st.SearchStrategy[E.Expr]:
    """Guards over ``signals``, the boolean ``flag`` and comparisons of ``variable``
    with small expressions: true on some valuations and false on others."""
    comparisons = st.builds(E.Compare, st.sampled_from(["==", "!=", "<", "<=", ">", ">="]),
                            st.just(E.Var(variable)), _small_ints(variable))
    atoms = st.one_of(st.sampled_from([E.Signal(s) for s in signals] + [E.Var(flag)]),
                      comparisons)

    def extend(sub: st.SearchStrategy[E.Expr]) -> st.SearchStrategy[E.Expr]:
        return st.one_of(
            sub.map(E.Not),
            st.lists(sub, min_size=2, max_size=2).map(lambda xs: E.And(tuple(xs))),
            st.lists(sub, min_size=2, max_size=2).map(lambda xs: E.Or(tuple(xs))),
        )

    return st.recursive(atoms, extend, max_leaves=4)


@st.composite
def machines_with_variables(draw: st.DrawFn, max_states: int = 3) -> Machine:
    """Small machines with an integer variable ``n : 0..3`` and a boolean ``f``, read by
    guards (with the inputs, pure or one enumerated ``k``) and assigned by transitions
    (both in either order, some leaving the range); ``else`` transitions, sometimes
    ``stutter``."""
    inputs = [*INPUT_POOL[: draw(st.integers(0, 2))],
              *(("k=p", "k=q") if draw(st.booleans()) else ())]
    variables = (Variable("n", 0, 3, draw(st.integers(0, 3))),
                 Variable("f", 0, 1, draw(st.booleans()), is_bool=True))
    states = [f"s{k}" for k in range(draw(st.integers(1, max_states)))]
    guard = _small_guards(inputs, "n", "f")
    assignments = st.tuples(st.builds(Assignment, st.just("n"), _small_ints("n")),
                            st.builds(Assignment, st.just("f"), guard)).flatmap(
        lambda both: st.sampled_from([(), both[:1], both[1:], both, both[::-1]]))
    raw: list[Transition] = []
    for s in states:
        for _ in range(draw(st.integers(0, 3))):
            raw.append(Transition(s, draw(st.sampled_from(states)), draw(guard),
                                  draw(st.frozensets(st.sampled_from(OUTPUT_POOL))),
                                  False, draw(assignments)))
        if draw(st.booleans()):
            raw.insert(draw(st.integers(0, len(raw))), Transition(
                s, draw(st.sampled_from(states)), E.TRUE,
                draw(st.frozensets(st.sampled_from(OUTPUT_POOL))), True, draw(assignments)))
    lines = [Transition(t.source, t.target, t.guard, t.outputs, t.is_else, t.assignments,
                        FIRST_LINE + i) for i, t in enumerate(raw)]
    return Machine("Vars", tuple(inputs), OUTPUT_POOL, tuple(states), (states[0],),
                   resolve_else(lines), draw(st.booleans()), variables)


def symbols(inputs: Sequence[str]) -> st.SearchStrategy[Symbol]:
    return st.frozensets(st.sampled_from(tuple(inputs))) if inputs else st.just(frozenset())


def input_sequences(machine: Machine, max_size: int = 6) -> st.SearchStrategy[list[Symbol]]:
    return st.lists(symbols(machine.inputs), max_size=max_size)


def all_symbols(inputs: Sequence[str]) -> list[Symbol]:
    """Every input symbol: the 2^n subsets of ``inputs``, absent first."""
    return [frozenset(c) for k in range(len(inputs) + 1) for c in combinations(inputs, k)]

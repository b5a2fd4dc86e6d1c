"""The tableau of Gerth, Peled, Vardi and Wolper (1995): an LTL formula to a generalised
Büchi automaton with literals on its nodes.

The formula is simplified in negation normal form (:mod:`.ltl_normal`) and expanded
node by node: a node holds the formulas that must hold now (``old``) and at the next
position (``next``); disjunctions, untils and releases split a node in two. The
automaton can be exponential in the formula, so its construction reports progress and
stops at the limits (:class:`TableauLimit`) as a search does.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from ..engine.limits import Budget
from ..lang.formula import (
    FALSE,
    And,
    Atom,
    Formula,
    Next,
    Not,
    Or,
    Release,
    Until,
    atoms,
)
from ..model import expr as E
from .ltl_normal import negation, simplify


@dataclass(frozen=True, slots=True)
class Buchi:
    """A generalised Büchi automaton with literals on its nodes.

    A run visits a node at each position; the position must satisfy the node's literals
    (atoms by index in ``atoms``: ``positive`` present, ``negative`` absent). It is
    accepting when, for every acceptance set ``k``, it visits infinitely often nodes
    whose ``accepting`` mask has bit ``k``. ``sinks`` are nodes after which nothing is
    required (their successors are unconstrained and accepting).
    """

    atoms: tuple[E.Expr, ...]
    positive: tuple[int, ...]  # bit masks over atoms
    negative: tuple[int, ...]
    successors: tuple[tuple[int, ...], ...]
    initial: tuple[int, ...]
    accepting: tuple[int, ...]
    sets: int
    sinks: frozenset[int]

    @property
    def size(self) -> int:
        return len(self.positive)


class TableauLimit(Exception):
    """The construction reached a limit: ``limit`` (``"max-states"``, ``"timeout"`` or
    ``"max-memory"``) after ``nodes`` nodes, with ``pending`` partial nodes to expand."""

    def __init__(self, limit: str, nodes: int, pending: int):
        self.limit, self.nodes, self.pending = limit, nodes, pending
        super().__init__(f"{limit} after {self.size}")

    @property
    def size(self) -> str:
        return f"{self.nodes:,} nodes ({self.pending:,} partial nodes still to expand)"


_INIT = -1


def to_buchi(f: Formula, extra_atoms: tuple[E.Expr, ...] = (),
             budget: Budget | None = None) -> Buchi:
    """The tableau automaton of ``f`` (an LTL formula; simplified first): it accepts
    exactly the runs that satisfy ``f``.

    ``extra_atoms`` are numbered after the formula's own (fairness guards read them).
    With ``budget``, progress is reported (as states: the nodes built) and
    :class:`TableauLimit` is raised at ``max_states`` nodes, the time limit or the
    memory limit.

    >>> from fsmcheck.lang.formula import parse
    >>> b = to_buchi(parse("F p"))
    >>> b.size, b.sets
    (3, 1)
    """
    g = simplify(f)
    atom_list = list(dict.fromkeys([*atoms(g), *extra_atoms]))
    untils = list(dict.fromkeys(h for h in _subformulas(g) if isinstance(h, Until)))
    keys: dict[tuple[frozenset[Formula], frozenset[Formula]], int] = {}
    olds: list[frozenset[Formula]] = []
    nexts: list[frozenset[Formula]] = []
    incoming: list[set[int]] = []
    # (incoming, formulas still to process, old, next), processed depth first
    stack: list[tuple[frozenset[int], tuple[Formula, ...], frozenset[Formula],
                      tuple[Formula, ...]]] = [(frozenset({_INIT}), (g,), frozenset(), ())]
    while stack:
        if budget is not None and budget.check(len(olds)) is not None:
            raise TableauLimit(str(budget.reached), len(olds), len(stack))
        inc, new, old, nxt = stack.pop()
        if not new:
            key = (old, frozenset(nxt))
            if key in keys:
                incoming[keys[key]] |= inc
                continue
            n = len(olds)
            keys[key] = n
            olds.append(old)
            nexts.append(frozenset(nxt))
            incoming.append(set(inc))
            stack.append((frozenset({n}), nxt, frozenset(), ()))
            continue
        eta, rest = new[-1], new[:-1]
        if eta in old:
            stack.append((inc, rest, old, nxt))
            continue
        old2 = old | {eta}
        if isinstance(eta, (Atom, Not)):
            if eta == FALSE or negation(eta) in old:
                continue  # contradiction: this node cannot exist
            stack.append((inc, rest, old2, nxt))
        elif isinstance(eta, And):
            stack.append((inc, _add(rest, (eta.right, eta.left), old2), old2, nxt))
        elif isinstance(eta, Next):
            stack.append((inc, rest, old2, _add(nxt, (eta.arg,), frozenset())))
        elif isinstance(eta, (Or, Until, Release)):
            first: tuple[Formula, ...]
            first_next: tuple[Formula, ...]
            second: tuple[Formula, ...]
            if isinstance(eta, Or):
                first, first_next, second = (eta.left,), (), (eta.right,)
            elif isinstance(eta, Until):  # a U b = b || (a && X (a U b))
                first, first_next, second = (eta.left,), (eta,), (eta.right,)
            else:  # a R b = (a && b) || (b && X (a R b))
                first, first_next, second = (eta.right,), (eta,), (eta.right, eta.left)
            # Pushed second so that it is expanded first: the branch that fulfils an
            # obligation now gets the smaller node numbers.
            stack.append((inc, _add(rest, first, old2), old2,
                          _add(nxt, first_next, frozenset())))
            stack.append((inc, _add(rest, second, old2), old2, nxt))
        else:
            raise TypeError(f"not in negation normal form: {eta!r}")
    index = {a: i for i, a in enumerate(atom_list)}
    positive, negative, accepting = [], [], []
    succ: list[list[int]] = [[] for _ in olds]
    initial = []
    for n, old in enumerate(olds):
        pos = neg = 0
        for h in old:
            if isinstance(h, Atom) and not isinstance(h.expr, E.Const):
                pos |= 1 << index[h.expr]
            elif isinstance(h, Not):
                assert isinstance(h.arg, Atom)
                neg |= 1 << index[h.arg.expr]
        positive.append(pos)
        negative.append(neg)
        acc = 0
        for k, u in enumerate(untils):
            assert isinstance(u, Until)
            if u not in old or u.right in old:
                acc |= 1 << k
        accepting.append(acc)
        for i in sorted(incoming[n]):
            if i == _INIT:
                initial.append(n)
            else:
                succ[i].append(n)
    sinks = frozenset(n for n in range(len(olds))
                      if not nexts[n] and positive[n] == 0 and negative[n] == 0)
    return Buchi(tuple(atom_list), tuple(positive), tuple(negative),
                 tuple(tuple(s) for s in succ), tuple(initial), tuple(accepting),
                 len(untils), sinks)


def _add(items: tuple[Formula, ...], more: tuple[Formula, ...],
         old: frozenset[Formula]) -> tuple[Formula, ...]:
    out = list(items)
    for m in more:
        if m not in out and m not in old:
            out.append(m)
    return tuple(out)


def _subformulas(f: Formula) -> Iterator[Formula]:
    yield f
    if isinstance(f, (And, Or, Until, Release)):
        yield from _subformulas(f.left)
        yield from _subformulas(f.right)
    elif isinstance(f, (Not, Next)):
        yield from _subformulas(f.arg)

"""CTL's fixpoints and evidence paths over the reaction graph's arrays.

The positions are the reactions of a :class:`~fsmcheck.engine.graph.ReactionGraph`; a set
of positions is a boolean array with one entry per reaction. Since the successors of a
position are *all* the reactions of the state it leads to, every operator is computed on
the states-by-states graph, in C (numpy and ``scipy.sparse.csgraph``), and read back at
the positions with one gather (a graph of at most :data:`SMALL` states is searched in
Python instead, visiting successors in the same order, so that a small spec's check does
not wait for scipy to load):

- ``EX x``: the states with a fair reaction in ``x``, at each position's target;
- ``E[a U b]``: a breadth-first search backwards along the ``a`` reactions from the
  states with a fair ``b`` reaction (one start node joined to all of them);
- fair ``EG g`` (Clarke, Emerson and Sistla): the strong components of the graph of the
  ``g`` reactions, those with a ``g`` reaction inside that meets every fairness guard
  (a cycle that does), and the states that reach them along ``g`` reactions;
- evidence paths: breadth-first searches forward from a state (shortest in reactions),
  the reactions between consecutive states read off the arrays.

Limits are checked between operations and chunks of atoms, on the exploration's budget:
one timeout and one limit on the resident memory for the whole check.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..engine.graph import ReactionGraph
from ..engine.limits import Budget
from ..engine.predicate import compile_guard, compile_guard_array
from ..lang.formula import (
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
    WeakUntil,
    to_string,
)
from ..model import expr as E
from .ltl_emptiness import strong_components

Sat = Any  # numpy bool arrays, one entry per reaction (or per state)

ATOM_CHUNK = 1 << 18  # reactions whose atoms are evaluated at once


SMALL = 2_000  # states of a graph searched in Python (scipy is loaded beyond)


def _successors(g: ReactionGraph, keep: Sat, reverse: bool = False) -> list[list[int]]:
    """Per state, its successors along the ``keep`` reactions (predecessors when
    ``reverse``), ascending and without repeats: the order of the rows of
    :meth:`ReactionGraph.matrix`, which scipy's searches follow."""
    ok = keep & (g.target >= 0)
    src, tgt = g.source[ok].tolist(), g.target[ok].tolist()
    rows: list[set[int]] = [set() for _ in range(g.count)]
    for a, b in zip(*((tgt, src) if reverse else (src, tgt)), strict=True):
        rows[a].add(b)
    return [sorted(r) for r in rows]


def _breadth_first(succ: list[list[int]], starts: list[int]) -> tuple[list[int], list[int]]:
    """The states in breadth-first order from ``starts`` (in that order) and each one's
    predecessor in the search (-1 for a start and for a state not reached): scipy's
    ``breadth_first_order`` from one start node joined to ``starts``."""
    parent = [-1] * len(succ)
    seen = [False] * len(succ)
    order = []
    for s in starts:
        if not seen[s]:
            seen[s] = True
            order.append(s)
    i = 0
    while i < len(order):
        here = order[i]
        i += 1
        for nxt in succ[here]:
            if not seen[nxt]:
                seen[nxt] = True
                parent[nxt] = here
                order.append(nxt)
    return order, parent


def _strong_components(succ: list[list[int]]) -> Sat:
    """A component number per state, equal exactly for the states of one strong
    component (the LTL emptiness check's Tarjan, on the successor lists)."""
    comp = strong_components(range(len(succ)), succ.__getitem__)
    return np.array([comp[v] for v in range(len(succ))], dtype=np.int64)


class Labelling:
    """The satisfaction sets of CTL formulas on ``graph`` under fairness ``fairness``
    (the guards fair paths meet infinitely often), memoised per subformula.

    ``budget`` (the exploration's, so that one timeout and one memory limit bound the
    whole check) is checked between operations and chunks of atoms: past its time or
    memory limit an operation raises :class:`~fsmcheck.engine.limits.LimitReached`.
    """

    def __init__(self, graph: ReactionGraph, fairness: tuple[E.Expr, ...],
                 budget: Budget | None = None, depth: int = 0):
        self.g = graph
        self.budget = budget or Budget()
        self.depth = depth  # the exploration's, for progress reports
        self.memo: dict[Formula, Sat] = {}
        self.valid = graph.target >= 0  # reactions that stay within the ranges
        self.target = np.where(self.valid, graph.target, 0)
        self.fair_sets = [self.atom(f) for f in fairness]
        self._eg: list[tuple[Sat, Sat, Sat]] = []  # (g, components, fair ones) of eg(g)
        every = np.ones(graph.size, dtype=bool)
        if not fairness and self.valid.all() and (np.diff(graph.first) > 0).all():
            self.fair = every  # no dead end, no fairness: every path goes on forever
        else:
            self.fair = self.eg(every)  # the positions that start a fair path

    # -- limits ------------------------------------------------------------------------

    def check(self, more: int = 0) -> None:
        """Stop at the time or memory limit (with room for ``more`` bytes); progress
        reports give the states explored."""
        limit = self.budget.tick(self.g.count, self.depth)
        if limit is None and more and not self.budget.room(more):
            limit = "max-memory"
        if limit is not None:
            raise self.budget.stop(limit, self.g.count, self.depth)

    # -- atoms -------------------------------------------------------------------------

    def atom(self, e: E.Expr) -> Sat:
        """The reactions where guard ``e`` holds (state and variables before, signals
        present in the reaction)."""
        g, space = self.g, self.g.space
        present = g.present()
        if g.wide:  # codes and bits beyond 63 bits: one Python call per reaction
            test = compile_guard(e, space)
            return np.array([test(space.unpack(int(g.states[s])), int(b))
                             for s, b in zip(g.source, present, strict=True)], dtype=bool)
        test_array = compile_guard_array(e, space)
        out = np.zeros(g.size, dtype=bool)
        for lo in range(0, g.size, ATOM_CHUNK):
            hi = lo + ATOM_CHUNK
            out[lo:hi] = test_array(g.states[g.source[lo:hi]], present[lo:hi])
            self.check()
        return out

    # -- operators ---------------------------------------------------------------------

    def some(self, x: Sat) -> Sat:
        """The states with a reaction in ``x``."""
        out = np.zeros(self.g.count, dtype=bool)
        out[self.g.source[x]] = True
        return out

    def at_target(self, states: Sat) -> Sat:
        """The reactions into a state of ``states``."""
        return states[self.target] & self.valid

    def backward(self, goal: Sat, via: Sat) -> Sat:
        """The states with a path of ``via`` reactions to a ``goal`` state (those
        included): a breadth-first search on the reversed graph from one extra node
        joined to every goal state."""
        starts = np.flatnonzero(goal)
        if len(starts) == 0 or not via.any():
            return goal.copy()
        n = self.g.count
        out = np.zeros(n, dtype=bool)
        if n <= SMALL:
            reached, _parent = _breadth_first(_successors(self.g, via, reverse=True),
                                              starts.tolist())
            out[reached] = True
            return out
        from scipy.sparse.csgraph import breadth_first_order

        order = breadth_first_order(self.g.matrix(via, reverse=True, extra=starts), n,
                                    directed=True, return_predecessors=False)
        out[order[order < n]] = True
        return out

    def ex(self, x: Sat) -> Sat:
        """``EX x``: a successor in ``x`` that starts a fair path."""
        return self.at_target(self.some(x & self.fair))

    def eu(self, a: Sat, b: Sat) -> Sat:
        """``E[a U b]``: a path through ``a`` to a ``b`` reaction that starts a fair
        path."""
        goal = b & self.fair
        return goal | (a & self.at_target(self.backward(self.some(goal), a)))

    def eg(self, g: Sat) -> Sat:
        """Fair ``EG g``: a path of ``g`` reactions into a strong component of them
        that has a ``g`` reaction inside it meeting every fairness guard."""
        src = self.g.source
        if self.g.count <= SMALL:
            comp = _strong_components(_successors(self.g, g))
        else:
            from scipy.sparse.csgraph import connected_components

            _n, comp = connected_components(self.g.matrix(g), directed=True,
                                            connection="strong")
        inside = g & self.valid & (comp[src] == comp[self.target])
        fair = np.zeros(int(comp.max()) + 1 if len(comp) else 0, dtype=bool)
        fair[comp[src[inside]]] = True
        for f in self.fair_sets:
            meets = np.zeros(len(fair), dtype=bool)
            meets[comp[src[inside & f]]] = True
            fair &= meets
        self._eg.append((g, comp, fair))
        return g & self.at_target(self.backward(fair[comp], g))

    def components(self, g: Sat) -> tuple[Sat, Sat]:
        """The strong components of the ``g`` reactions' graph (a component number per
        state) and which components are fair, as the last :meth:`eg` of ``g`` found."""
        for h, comp, fair in reversed(self._eg):
            if h is g or np.array_equal(h, g):
                return comp, fair
        self.eg(g)
        return self._eg[-1][1:]

    # -- formulas ----------------------------------------------------------------------

    def sat(self, f: Formula) -> Sat:
        """The reactions where ``f`` holds."""
        out = self.memo.get(f)
        if out is None:
            out = self._sat(f)
            self.memo[f] = out
            self.check(self.g.size)  # room for the next label
        return out

    def _sat(self, f: Formula) -> Sat:
        if isinstance(f, Atom):
            return self.atom(f.expr)
        if isinstance(f, Not):
            return ~self.sat(f.arg)
        if isinstance(f, (And, Or, Implies, Iff)):
            a, b = self.sat(f.left), self.sat(f.right)
            if isinstance(f, And):
                return a & b
            if isinstance(f, Or):
                return a | b
            return (~a | b) if isinstance(f, Implies) else (a == b)
        if not isinstance(f, Quantified):
            raise ValueError(f"'{to_string(f)}' is not CTL: temporal operators need A or E")
        inner = f.arg
        every = np.ones(self.g.size, dtype=bool)
        if f.path == "E":
            if isinstance(inner, Next):
                return self.ex(self.sat(inner.arg))
            if isinstance(inner, Eventually):
                return self.eu(every, self.sat(inner.arg))
            if isinstance(inner, Always):
                return self.eg(self.sat(inner.arg))
            a, b = self.sat(inner.left), self.sat(inner.right)
            if isinstance(inner, WeakUntil):  # E[a W b] = E[a U b] || EG a
                return self.eu(a, b) | self.eg(a)
            return self.eu(a, b)
        if isinstance(inner, Next):  # AX a = !EX !a
            return ~self.ex(~self.sat(inner.arg))
        if isinstance(inner, Eventually):  # AF a = !EG !a
            return ~self.eg(~self.sat(inner.arg))
        if isinstance(inner, Always):  # AG a = !EF !a
            return ~self.eu(every, ~self.sat(inner.arg))
        a, b = self.sat(inner.left), self.sat(inner.right)
        broken = self.eu(~b, ~a & ~b)  # a fair path that breaks a before b
        if isinstance(inner, WeakUntil):  # A[a W b] = !E[!b U (!a && !b)]
            return ~broken
        return ~(broken | self.eg(~b))  # A[a U b]: neither that nor EG !b

    # -- paths -------------------------------------------------------------------------

    def route(self, state: int, within: Sat, stop: Sat) -> list[int] | None:
        """The reactions of a shortest path of ``within`` reactions from ``state`` to a
        state of ``stop`` (empty when ``state`` is one), or None."""
        if stop[state]:
            return []
        if self.g.count <= SMALL:
            found, back_to = _breadth_first(_successors(self.g, within), [state])
            order, parent = np.array(found, dtype=np.int64), np.array(back_to)
        else:
            from scipy.sparse.csgraph import breadth_first_order

            order, parent = breadth_first_order(self.g.matrix(within), state,
                                                directed=True, return_predecessors=True)
        hits = order[stop[order]]
        if len(hits) == 0:
            return None
        out: list[int] = []
        here = int(hits[0])
        first, target = self.g.first, self.g.target
        while here != state:
            back = int(parent[here])
            lo, hi = int(first[back]), int(first[back + 1])
            out.append(lo + int(np.flatnonzero((target[lo:hi] == here) & within[lo:hi])[0]))
            here = back
        return out[::-1]

    def first_in(self, state: int, x: Sat) -> int:
        """The first reaction of ``state`` in ``x`` (there must be one)."""
        lo, hi = int(self.g.first[state]), int(self.g.first[state + 1])
        return lo + int(np.flatnonzero(x[lo:hi])[0])

    def path(self, start: int, goal: Sat, within: Sat | None = None,
             min_one: bool = False) -> list[int] | None:
        """A shortest path of positions from ``start`` to a ``goal`` position, every
        position between them in ``within`` (the goal need not be); with ``min_one`` it
        has at least one step."""
        if goal[start] and not min_one:
            return [start]
        within = np.ones(self.g.size, dtype=bool) if within is None else within
        here = int(self.g.target[start])
        steps = self.route(here, within & self.valid, self.some(goal))
        if steps is None:
            return None
        end = here if not steps else int(self.g.target[steps[-1]])
        return [start, *steps, self.first_in(end, goal)]

    def lasso(self, start: int, g: Sat) -> tuple[list[int], int]:
        """A fair path from ``start`` (which satisfies fair ``EG g``) that stays in
        ``g`` forever: its positions, and where the loop starts."""
        comp, fair = self.components(g)
        within = g & self.valid
        source, target = self.g.source, self.g.target
        core = fair[comp]
        cycle: list[int] = []
        if within[start] and comp[source[start]] == comp[target[start]] and core[source[start]]:
            prefix, entry = [], int(source[start])  # the loop can start at the start
            cycle.append(start)
        else:
            stem = self.route(int(target[start]), within, core)
            assert stem is not None, "the start does not satisfy EG"
            prefix = [start, *stem]
            entry = int(target[prefix[-1]])
        c = comp[entry]
        inside = within & (comp[source] == c) & (comp[self.target] == c)
        here = int(target[cycle[-1]]) if cycle else entry
        goals = [*self.fair_sets, inside & (target == entry)]  # then close the loop
        for k, f in enumerate(goals):
            closing = k == len(goals) - 1
            if not closing and any(f[n] for n in cycle):
                continue
            if closing and cycle and here == entry:
                break
            goal = inside & f
            way = self.route(here, inside, self.some(goal))
            assert way is not None, "a fair component is strongly connected"
            end = here if not way else int(target[way[-1]])
            cycle += [*way, self.first_in(end, goal)]
            here = int(target[cycle[-1]])
        return [*prefix, *cycle], len(prefix)

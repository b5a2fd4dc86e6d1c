"""Emptiness of the product (:mod:`.ltl_product`): an accepting cycle, by strongly
connected components of the product's arrays.

A run of the product is accepting when it meets every acceptance set and every fairness
guard infinitely often, so the product has an accepting run exactly when some strongly
connected component reachable from an initial state has an internal edge (a self-loop
counts) and its internal edges together carry every acceptance bit. The product is
explored breadth first, so every component of the graph explored is reachable.

The components are computed on the product's CSR arrays:

- from :data:`~fsmcheck.engine.search.SWITCH_AT` states on, by
  ``scipy.sparse.csgraph.connected_components(connection="strong")``: Pearce's
  algorithm, in C, one pass linear in states and edges, with a few int32 arrays of
  working memory; the acceptance of each component is then a handful of numpy passes
  over the edges (one per acceptance bit);
- below that, by Tarjan's algorithm in Python, so a small check never imports scipy
  (about half a second).

Why strong components rather than a breadth-first accepting-cycle algorithm such as
OWCTY or MAP (as DiVinE uses): those suit a distributed search, where depth-first order
is lost. OWCTY eliminates states that cannot lie on an accepting cycle by repeated
forward and backward sweeps, and MAP propagates maximal accepting predecessors round
after round; each sweep or round would be a sequence of numpy passes over every edge,
their number grows with the graph (quadratic in the worst case), and both are written
for one acceptance set, so generalised acceptance and fairness would need a
degeneralised product (as many copies as sets) or a sweep per set. One C pass of strong
components decides generalised acceptance and fairness at once: a component is accepting
when the or of its internal edges' masks has every bit.

Before the components are computed, the states whose automaton node lies in no
*viable* component of the automaton are set aside: a cycle of the product projects onto
a cycle of the automaton inside one of its components, so an accepting one needs a
component with a cycle whose nodes together meet every acceptance set of the automaton.
For the usual negations ``F (p && ...)`` that sets aside the states of the node that
waits for ``p``, most of the product.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from ..engine.limits import Budget
from ..engine.search import SWITCH_AT
from .ltl_product import Product
from .ltl_tableau import Buchi

# What the strong components of a large product take, at most (measured on products of
# up to 10^7 states): bytes of working arrays per edge and per state, seconds per edge.
WORK_BYTES_PER_EDGE = 24
WORK_BYTES_PER_STATE = 24
SECONDS_PER_EDGE = 2e-7


@dataclass(frozen=True, slots=True)
class Accepting:
    """An accepting component: its states (by number, increasing) and its entry, the
    state of smallest number in it, which no state of any accepting component is
    nearer the initial states than (states are numbered breadth first)."""

    entry: int
    members: Sequence[int] | Any  # a list, or a numpy array for a large product


def strong_components(nodes: Iterable[int],
                      successors: Callable[[int], Iterable[int]]) -> dict[int, int]:
    """Tarjan's algorithm (iterative): the component number of every node reachable
    from ``nodes`` by ``successors``.

    >>> succ = {0: [1], 1: [0, 2], 2: [2], 3: []}
    >>> c = strong_components(range(4), succ.__getitem__)
    >>> c[0] == c[1] != c[2] != c[3]
    True
    """
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    comp: dict[int, int] = {}
    stack: list[int] = []
    count = 0
    for root in nodes:
        if root in index:
            continue
        index[root] = low[root] = len(index)
        stack.append(root)
        work = [(root, iter(successors(root)))]
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    work.append((w, iter(successors(w))))
                elif w not in comp:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                u = work[-1][0]
                low[u] = min(low[u], low[v])
            if low[v] == index[v]:
                while True:
                    x = stack.pop()
                    comp[x] = count
                    if x == v:
                        break
                count += 1
    return comp


def viable_nodes(buchi: Buchi) -> frozenset[int]:
    """The nodes of the automaton's components that have a cycle and whose nodes
    together meet every acceptance set: only these can carry an accepting cycle."""
    comp = strong_components(range(buchi.size), buchi.successors.__getitem__)
    cyclic: set[int] = set()
    meets: dict[int, int] = {}
    for q in range(buchi.size):
        meets[comp[q]] = meets.get(comp[q], 0) | buchi.accepting[q]
        if any(comp[r] == comp[q] for r in buchi.successors[q]):
            cyclic.add(comp[q])
    full = (1 << buchi.sets) - 1
    return frozenset(q for q in range(buchi.size)
                     if comp[q] in cyclic and meets[comp[q]] & full == full)


def find_accepting(product: Product, viable: frozenset[int],
                   budget: Budget | None = None) -> Accepting | None:
    """An accepting component of the product explored so far, the one nearest the
    initial states; None when there is none (in the part explored).

    Raises
    ------
    LimitReached
        On a large product, when ``budget`` leaves no room for the working arrays, or
        less time than the components would take at :data:`SECONDS_PER_EDGE`.
    """
    g = product.graph
    if g.count >= SWITCH_AT:
        if budget is not None:
            edges = len(g.targets)
            if not budget.room(WORK_BYTES_PER_EDGE * edges + WORK_BYTES_PER_STATE * g.count):
                raise budget.stop("max-memory", g.count, g.depth)
            left = budget.remaining()
            if left is not None and left < SECONDS_PER_EDGE * edges:
                raise budget.stop("timeout", g.count, g.depth)
        return _find_large(product, viable)
    nq, keys = product.nq, g.keys
    states = [i for i in range(g.expanded) if keys[i] % nq in viable]
    inside = set(states)
    targets = g.targets

    def successors(i: int) -> list[int]:
        return [targets[k] for k in g.edges_of(i) if targets[k] in inside]

    comp = strong_components(states, successors)
    cyclic: set[int] = set()
    meets: dict[int, int] = {}
    for i in states:
        for k in g.edges_of(i):
            j = targets[k]
            if j in inside and comp[j] == comp[i]:
                cyclic.add(comp[i])
                meets[comp[i]] = meets.get(comp[i], 0) | g.acc[k]
    full = product.all
    good = [i for i in states if comp[i] in cyclic and meets[comp[i]] & full == full]
    if not good:
        return None
    entry = good[0]
    return Accepting(entry, [i for i in states if comp[i] == comp[entry]])


def _find_large(product: Product, viable: frozenset[int]) -> Accepting | None:
    import numpy as np
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    g = product.graph
    n, done = g.count, g.expanded
    keys = g.view("keys")
    keep = np.zeros(n, dtype=bool)
    keep[:done] = np.isin(keys[:done] % product.nq, np.array(sorted(viable), dtype=np.int64))
    del keys
    sub = np.flatnonzero(keep)
    if not len(sub):
        return None
    degree = np.diff(g.indptr()[:done + 1])
    targets = g.view("targets")
    src = np.repeat(np.arange(done, dtype=np.int32), degree)
    inner = keep[src] & keep[targets]
    renumber = np.full(n, -1, dtype=np.int32)
    renumber[sub] = np.arange(len(sub), dtype=np.int32)
    s, t = renumber[src[inner]], renumber[targets[inner]]
    acc = g.view("acc")[inner]
    del targets, src, inner, renumber
    indptr = np.zeros(len(sub) + 1, dtype=np.int32)
    np.cumsum(np.bincount(s, minlength=len(sub)), out=indptr[1:])
    # The edge weights are never read: one shared 1.0 (a zero-stride array) stands for
    # them. Edges are distinct per state (the product merges parallel ones), which
    # scipy's strong components need: with a repeated edge it can loop forever.
    matrix = csr_matrix((np.broadcast_to(np.float64(1), t.shape), t, indptr),
                        shape=(len(sub), len(sub)))
    count, labels = connected_components(matrix, directed=True, connection="strong")
    del matrix, indptr
    internal = labels[s] == labels[t]
    comps, acc = labels[s[internal]], acc[internal]
    good = np.zeros(count, dtype=bool)
    good[comps] = True  # has an internal edge
    for bit in range(product.acc_bits):
        has = np.zeros(count, dtype=bool)
        has[comps[(acc >> bit) & 1 == 1]] = True
        good &= has
    hit = good[labels]
    if not hit.any():
        return None
    first = int(np.argmax(hit))
    return Accepting(int(sub[first]), sub[labels == labels[first]])

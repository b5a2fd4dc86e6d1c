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

A large product's search keeps, from one look to the next, the subgraph of the states
whose automaton node lies in a *viable* component of the automaton (below), grown by
what was explored since; each look trims it to the states that both reach a cycle and
are reached from one (peeling, a level at a time, the states without a successor, and
those without a predecessor, left), which holds every cycle. When nothing is left there
is no cycle, and no strong components are computed (scipy is not even imported).

The states outside viable components are set aside because a cycle of the product
projects onto a cycle of the automaton inside one of its components, so an accepting one
needs a component with a cycle whose nodes together meet every acceptance set of the
automaton. For the usual negations ``F (p && ...)`` that sets aside the states of the
node that waits for ``p``, most of the product.
"""

from __future__ import annotations

from array import array
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from ..engine.limits import Budget
from ..engine.search import SWITCH_AT
from .ltl_product import Product, extend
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


class AcceptingCycles:
    """Finds an accepting component of a product each time it is asked (while the
    product grows, and at the end), the one nearest the initial states.

    On a large product the subgraph of the states of viable nodes is kept from one
    look to the next, in arrays grown by what was explored since (the states numbered
    and the edges of the states expanded), so a look costs the new part of the product
    and the strong components of that subgraph, not a pass over the whole product.
    """

    def __init__(self, product: Product, viable: frozenset[int]):
        self.product, self.viable = product, viable
        self.numbered = 0  # states whose node has been looked at
        self.expanded = 0  # states whose edges have been taken
        self.states = array("q")  # the viable states, increasing
        self.mask = array("B")  # whether each state numbered is viable
        self.source = array("i")  # edges between them, by position in ``states``
        self.target = array("i")
        self.acc = array(product.graph.acc.typecode)

    def find(self, budget: Budget | None = None) -> Accepting | None:
        """The accepting component nearest the initial states in the product explored
        so far, or None.

        Raises
        ------
        LimitReached
            On a large product, when ``budget`` leaves no room for the working arrays, or
            less time than the components would take at :data:`SECONDS_PER_EDGE`.
        """
        g = self.product.graph
        if g.count < SWITCH_AT:
            return _find_small(self.product, self.viable)
        if budget is not None:
            edges = len(g.targets) - (g.ends[self.expanded - 1] if self.expanded else 0) \
                + len(self.target)
            if not budget.room(WORK_BYTES_PER_EDGE * edges + WORK_BYTES_PER_STATE * g.count):
                raise budget.stop("max-memory", g.count, g.depth)
            left = budget.remaining()
            if left is not None and left < SECONDS_PER_EDGE * edges:
                raise budget.stop("timeout", g.count, g.depth)
        self._grow()
        return self._components()

    def _grow(self) -> None:
        """Take in the states numbered and the edges of the states expanded since (of
        the viable states only)."""
        import numpy as np

        g, nq = self.product.graph, self.product.nq
        node_viable = np.zeros(nq, dtype=bool)
        node_viable[sorted(self.viable)] = True
        keys = g.view("keys")
        fresh = node_viable[keys[self.numbered:] % nq]
        del keys
        extend(self.states, np.flatnonzero(fresh) + self.numbered)
        extend(self.mask, fresh)
        self.numbered = g.count
        done = g.expanded
        if done > self.expanded:
            mask = np.frombuffer(self.mask, dtype=np.uint8).view(bool)
            sources = np.flatnonzero(mask[self.expanded:done]) + self.expanded
            ends = g.view("ends")
            stops = ends[sources]
            starts = np.where(sources > 0, ends[np.maximum(sources - 1, 0)], 0)
            counts = stops - starts
            edges = np.arange(counts.sum(), dtype=np.int64) \
                - np.repeat(np.cumsum(counts) - counts, counts) + np.repeat(starts, counts)
            tgt = g.view("targets")[edges]
            inner = mask[tgt]
            src = np.repeat(sources, counts)[inner]
            states = np.frombuffer(self.states, dtype=np.int64)
            extend(self.source, np.searchsorted(states, src))
            extend(self.target, np.searchsorted(states, tgt[inner]))
            extend(self.acc, g.view("acc")[edges[inner]])
            del mask, states, ends
            self.expanded = done

    def _components(self) -> Accepting | None:
        """Strong components of the viable subgraph, after trimming it to the states
        that both reach a cycle and are reached from one (every cycle lies there; when
        none is left there is no cycle, and scipy is not needed)."""
        import numpy as np

        n = len(self.states)
        s = np.frombuffer(self.source, dtype=np.int32) if len(self.source) \
            else np.zeros(0, dtype=np.int32)
        t = np.frombuffer(self.target, dtype=np.int32) if len(self.target) \
            else np.zeros(0, dtype=np.int32)
        acc = np.frombuffer(self.acc, dtype=self.product.graph.dtype("acc")) \
            if len(self.acc) else np.zeros(0, dtype=np.uint8)
        alive = reach_cycles(n, s, t) & reach_cycles(n, t, s)
        left = np.flatnonzero(alive)
        if not len(left):
            return None
        inner = alive[s] & alive[t]
        renumber = np.cumsum(alive) - 1
        s, t, acc = renumber[s[inner]].astype(np.int32), renumber[t[inner]].astype(np.int32), \
            acc[inner]
        labels, count = _strong_components(len(left), s, t)
        internal = labels[s] == labels[t]
        comps, acc = labels[s[internal]], acc[internal]
        good = np.zeros(count, dtype=bool)
        good[comps] = True  # has an internal edge
        for bit in range(self.product.acc_bits):
            has = np.zeros(count, dtype=bool)
            has[comps[(acc >> bit) & 1 == 1]] = True
            good &= has
        hit = good[labels]
        if not hit.any():
            return None
        first = int(np.argmax(hit))
        states = np.frombuffer(self.states, dtype=np.int64)
        members = states[left[labels == labels[first]]]
        return Accepting(int(states[left[first]]), members)


def _strong_components(n: int, s: Any, t: Any) -> tuple[Any, int]:
    """scipy's strong components of the graph on ``n`` states with edges ``s -> t``
    (int32, grouped by source, no edge twice): labels and their count."""
    import numpy as np
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    indptr = np.zeros(n + 1, dtype=np.int32)
    np.cumsum(np.bincount(s, minlength=n), out=indptr[1:])
    # The edge weights are never read: one shared 1.0 (a zero-stride array) stands for
    # them. Edges are distinct per state (the product merges parallel ones), which
    # scipy's strong components need: with a repeated edge it can loop forever.
    matrix = csr_matrix((np.broadcast_to(np.float64(1), t.shape), t, indptr), shape=(n, n))
    count, labels = connected_components(matrix, directed=True, connection="strong")
    return labels, int(count)


def reach_cycles(count: int, sources: Any, targets: Any) -> Any:
    """For each of ``count`` states of the graph with edges ``sources[k] ->
    targets[k]`` (numpy arrays), whether a path from it reaches a cycle (a numpy
    mask): the others are peeled off, those without a successor first, then those
    whose successors are all peeled, a level at a time.

    >>> import numpy as np
    >>> reach_cycles(4, np.array([0, 1, 2, 2]), np.array([1, 2, 2, 3])).tolist()
    [True, True, True, False]
    """
    import numpy as np

    degree = np.bincount(sources, minlength=count)
    preds = np.asarray(sources)[np.argsort(targets, kind="stable")]  # grouped by target
    bounds = np.zeros(count + 1, dtype=np.int64)
    np.cumsum(np.bincount(targets, minlength=count), out=bounds[1:])
    dead = degree == 0
    frontier = np.flatnonzero(dead)
    while len(frontier):
        starts, stops = bounds[frontier], bounds[frontier + 1]
        counts = stops - starts
        k = np.arange(counts.sum(), dtype=np.int64) \
            - np.repeat(np.cumsum(counts) - counts, counts) + np.repeat(starts, counts)
        who, lost = np.unique(preds[k], return_counts=True)
        degree[who] -= lost
        frontier = who[(degree[who] == 0) & ~dead[who]]
        dead[frontier] = True
    return ~dead


def _find_small(product: Product, viable: frozenset[int]) -> Accepting | None:
    """The same on a small product, by Tarjan's algorithm in Python."""
    g = product.graph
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

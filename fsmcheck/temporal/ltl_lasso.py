"""Evidence of a violation, from the product's arrays (:mod:`.ltl_product`): shortest
bad prefixes, lassos through an accepting component, range violations, each written as
a trace and replayed through the simulator; and the reference semantics of LTL on a
lasso (:func:`holds_on_lasso`), which confirms every lasso before it is reported.

How short the evidence is. Product states are numbered breadth first, so the parent
links give a shortest path from an initial state to any state.

- A bad prefix (a safety property violated) ends at the first state found whose
  automaton node is a sink and from which the system can go on forever: a shortest bad
  prefix of the whole model.
- A lasso's stem is a shortest path to the *entry* of the accepting component found:
  the state on an accepting cycle nearest an initial state, among the product explored
  when the component was found (:mod:`.ltl_emptiness` looks each time the product
  explored has grown fourfold, at the end of a level, and at the end). Its cycle starts
  there and is made of shortest paths inside that component: to an edge that meets the
  first acceptance bit still missing (set or fairness guard; an edge back into the entry
  first, among those as near), and so on, then back to the entry. So the stem is as
  short as any, but the cycle is the greedy one: shortest per segment, not always the
  shortest cycle through every bit, and a lasso with a longer stem may have a shorter
  cycle (finding the shortest lasso of a product needs a search per accepting state,
  which fsmcheck does not do).
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable
from typing import Any

from ..analyses.statespace import Subject, env_of, replayed, state_map, step_of
from ..engine.model import Edge, StateSpace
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
    Release,
    Until,
    WeakUntil,
    to_string,
)
from ..model import expr as E
from ..model.trace import Blocked, Trace
from .fairness import Fairness
from .ltl_emptiness import Accepting, reach_cycles
from .ltl_product import Product, ProductGraph

Path = list[tuple[int, Edge]]  # (product state number, reaction taken from it)
Segment = Callable[[int, int, int | None, int], list[tuple[int, int]] | None]
SMALL = 2_000  # product states searched in Python (numpy is loaded beyond)
Letter = tuple[frozenset[str], dict[str, int | bool], dict[str | None, str]]


def path_to(p: Product, i: int) -> Path:
    """The shortest path of the search to state ``i`` (its parent links), each step
    by the first reaction that leads there."""
    states = p.graph.path(i)
    return [(a, p.reactions(a, b)[0][1]) for a, b in itertools.pairwise(states)]


def to_trace(p: Product, subject: Subject, path: Path, end: int,
             loop_start: int | None) -> Trace:
    """``path`` (ending in state ``end``) as a trace, replayed through the simulator."""
    space = p.space
    steps = tuple(step_of(space, p.code(i), e) for i, e in path)
    final, vals = space.show(p.code(end))
    return replayed(subject, Trace(steps, final, vals, loop_start))


def violation_trace(p: Product, subject: Subject, i: int, e: Edge) -> Trace:
    """A shortest path to state ``i``, then the reaction ``e`` that leaves a range."""
    space = p.space
    steps = tuple(step_of(space, p.code(a), r) for a, r in path_to(p, i))
    last = step_of(space, p.code(i), e)
    reason = e.violation or "a variable leaves its range"
    return replayed(subject, Trace(steps, last.state, last.vars, None,
                                   Blocked(len(steps), last.state, last.input, reason)))


def find_lasso(p: Product, component: Accepting) -> tuple[Path, int]:
    """A stem to the component's entry and a cycle in it through every acceptance bit:
    the whole path and the index where the cycle begins (see the module docstring for
    how short it is)."""
    g = p.graph
    segment_in: Segment
    if g.count <= SMALL:
        inside = bytearray(g.count)
        for m in component.members:
            inside[m] = 1
        segment_in = functools.partial(_segment_small, g, inside)
    else:
        import numpy as np

        mask = np.zeros(g.count, dtype=bool)
        mask[np.asarray(component.members, dtype=np.int64)] = True
        segment_in = functools.partial(
            _segment, (g.indptr(), g.view("targets"), g.view("acc"), mask))
    entry = component.entry
    stem = path_to(p, entry)
    cycle: Path = []
    here, missing = entry, p.all
    while missing:
        bit = missing & -missing
        segment = segment_in(here, bit, None, entry)
        assert segment is not None, "an accepting component lacks an acceptance bit"
        for k, (u, v) in enumerate(segment):
            want = bit if k == len(segment) - 1 else 0
            acc, e = max(p.reactions(u, v), key=lambda r: (bool(r[0] & want),
                                                           (r[0] & missing).bit_count()))
            cycle.append((u, e))
            missing &= ~acc
        here = segment[-1][1]
    if here != entry or not cycle:
        back = segment_in(here, 0, entry, entry)
        assert back is not None, "an accepting component is not strongly connected"
        cycle += [(u, p.reactions(u, v)[0][1]) for u, v in back]
    return stem + cycle, len(stem)


def _segment_small(g: ProductGraph, inside: bytearray, source: int, want: int,
                   target: int | None, entry: int) -> list[tuple[int, int]] | None:
    """:func:`_segment` in Python, for a product of at most :data:`SMALL` states (numpy
    is not loaded for a small spec): the same levels in the same order, so the same
    path."""
    targets, acc = g.targets, g.acc
    parent = {source: source}
    frontier = [source]
    while frontier:
        hit: tuple[int, int] | None = None
        following: list[int] = []
        for u in frontier:
            for k in g.edges_of(u):
                v = targets[k]
                if not inside[v]:
                    continue
                if (acc[k] & want) if target is None else v == target:
                    if v == entry:
                        return _chain(parent, source, u, v)
                    hit = hit or (u, v)
                elif hit is None and v not in parent:
                    parent[v] = u
                    following.append(v)
        if hit is not None:
            return _chain(parent, source, *hit)
        frontier = following
    return None


def _chain(parent: dict[int, int], source: int, u: int, v: int) -> list[tuple[int, int]]:
    """The (from, to) pairs of the path from ``source`` to ``u`` by ``parent``, then
    ``(u, v)``."""
    chain = [u]
    while chain[-1] != source:
        chain.append(parent[chain[-1]])
    chain.reverse()
    return [*itertools.pairwise(chain), (u, v)]


def _segment(arrays: tuple[Any, Any, Any, Any], source: int, want: int,
             target: int | None, entry: int) -> list[tuple[int, int]] | None:
    """A shortest path inside the component from ``source`` (at least one edge) whose
    last edge carries acceptance bit ``want`` (or, with ``target``, ends there), as the
    (from, to) pairs of its edges: breadth first, a level of states at a time. Of the
    edges that end such a path at the same length, one back into ``entry`` (which
    closes the cycle) comes first, then the first met."""
    import numpy as np

    indptr, targets, acc, inside = arrays
    parent: dict[int, int] = {}
    seen = np.zeros(len(inside), dtype=bool)
    seen[source] = True
    frontier = np.array([source], dtype=np.int64)
    while len(frontier):
        starts = indptr[frontier]
        counts = indptr[frontier + 1] - starts
        rows = np.repeat(np.arange(len(frontier), dtype=np.int64), counts)
        edges = np.arange(len(rows), dtype=np.int64) \
            - np.repeat(np.cumsum(counts) - counts, counts) + starts[rows]
        to = targets[edges].astype(np.int64)
        within = inside[to]
        hit = within & ((acc[edges] & want) != 0 if target is None else to == target)
        if hit.any():
            home = hit & (to == entry)
            k = int(np.argmax(home if home.any() else hit))
            return _chain(parent, source, int(frontier[rows[k]]), int(to[k]))
        new = within & ~seen[to]
        fresh, sources = to[new], frontier[rows[new]]
        _u, first = np.unique(fresh, return_index=True)
        first.sort()
        frontier = fresh[first]
        seen[frontier] = True
        parent.update(zip(frontier.tolist(), sources[first].tolist(), strict=True))
    return None


def go_on_forever(p: Product) -> Any:
    """For every state of a complete product, whether an infinite path starts there
    (a numpy mask, by :func:`.ltl_emptiness.reach_cycles`)."""
    import numpy as np

    g = p.graph
    degree = np.diff(g.indptr())
    src = np.repeat(np.arange(g.count, dtype=np.int64), degree)
    return reach_cycles(g.count, src, g.view("targets"))


def _letter_env(space: StateSpace, code: int, e: Edge) -> Letter:
    bits = (e.value & e.care & space.input_mask) | (e.outputs & space.visible_mask)
    return space.symbol(bits), env_of(space, code), state_map(space, code)


def holds_on_lasso(f: Formula, letters: list[Letter], loop_start: int) -> bool:
    """The reference semantics: whether the infinite word ``letters[:loop_start]``
    followed by ``letters[loop_start:]`` forever satisfies ``f`` (atoms by
    :func:`fsmcheck.model.expr.holds`). Tests and the checker use it to confirm
    counterexamples independently of the automaton."""
    n = len(letters)
    succ = [i + 1 for i in range(n - 1)] + [loop_start]

    def ev(g: Formula) -> list[bool]:
        if isinstance(g, Atom):
            return [E.holds(g.expr, sym, env, states) for sym, env, states in letters]
        if isinstance(g, Not):
            return [not v for v in ev(g.arg)]
        if isinstance(g, (And, Or, Implies, Iff, Until, Release, WeakUntil)):
            a, b = ev(g.left), ev(g.right)
            if isinstance(g, And):
                return [x and y for x, y in zip(a, b, strict=True)]
            if isinstance(g, Or):
                return [x or y for x, y in zip(a, b, strict=True)]
            if isinstance(g, Implies):
                return [not x or y for x, y in zip(a, b, strict=True)]
            if isinstance(g, Iff):
                return [x == y for x, y in zip(a, b, strict=True)]
            least = isinstance(g, Until)
            if isinstance(g, WeakUntil):  # greatest fixpoint of b || (a && X .)
                v = [True] * n
                for _ in range(n + 1):
                    v = [b[i] or (a[i] and v[succ[i]]) for i in range(n)]
                return v
            v = [not least] * n
            for _ in range(n + 1):
                if least:
                    v = [b[i] or (a[i] and v[succ[i]]) for i in range(n)]
                else:
                    v = [b[i] and (a[i] or v[succ[i]]) for i in range(n)]
            return v
        if isinstance(g, Next):
            a = ev(g.arg)
            return [a[succ[i]] for i in range(n)]
        if isinstance(g, Always):
            return ev(Release(FALSE, g.arg))
        if isinstance(g, Eventually):
            return ev(Until(TRUE, g.arg))
        raise ValueError(f"'{to_string(g)}' is not LTL")

    return ev(f)[0]



def confirm_lasso(formula: Formula, p: Product, path: Path, loop: int,
                  fairness: Fairness) -> None:
    """The lasso closes, violates ``formula`` by the reference semantics, and is fair."""
    space = p.space
    last_edge = path[-1][1]
    if last_edge.target != p.code(path[loop][0]):
        raise AssertionError("internal error: the lasso does not close")
    letters = [_letter_env(space, p.code(i), e) for i, e in path]
    if holds_on_lasso(formula, letters, loop):
        raise AssertionError(f"internal error: the lasso found satisfies {to_string(formula)}")
    for g in fairness.guards:
        if not any(E.holds(g, *letter) for letter in letters[loop:]):
            raise AssertionError(f"internal error: the lasso is not fair ({E.to_text(g)})")

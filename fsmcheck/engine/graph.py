"""The reachable reaction graph of a state space, in compressed sparse row arrays.

A complete exploration (:func:`.search.explore`) numbers the reachable states; here their
reactions become flat numpy arrays with one entry per reaction: the source and target
state numbers, the inputs present and the signals emitted. The reactions of state ``i``
are the entries ``first[i]:first[i + 1]``, in the order :meth:`.model.StateSpace.edges`
gives them, so entry ``k`` is edge ``k - first[i]`` of that state (:meth:`ReactionGraph.edge`
gives it back as an :class:`~.model.Edge`, with the local reactions a trace names). A
reaction is split on the inputs the space observes (``StateSpace(subject, observe)``)
exactly as ``edges`` splits it, so a property that reads an input finds it decided.

The states-by-states matrix of a subset of the reactions (:meth:`ReactionGraph.matrix`,
``scipy.sparse`` CSR) is what breadth-first search and strong components
(``scipy.sparse.csgraph``) run on, in C: the fixpoints of CTL (:mod:`fsmcheck.temporal.ctl`)
and any other analysis of the whole reachable graph.

The arrays are built a chunk of states at a time with the frontier expansion of
:mod:`.vector` when the space allows it (the per-state reactions otherwise), with the
search's time and memory limits checked after every chunk.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> from fsmcheck.engine.search import explore
>>> space = StateSpace(load_file("specs/traffic_light.fsm").machine("TrafficLight"))
>>> g = reaction_graph(space, explore(space))
>>> g.count, g.size, g.first.tolist()
(3, 7, [0, 3, 5, 7])
>>> [space.show(int(g.states[t]))[0] for t in g.target[:3]]  # red's reactions
['red', 'red', 'green']
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import vector
from .limits import Budget, Limits, as_budget
from .model import Edge, StateSpace
from .search import Search, _vector_reason

Array = Any  # numpy arrays (numpy's generic aliases add nothing to read here)


@dataclass(frozen=True, slots=True, eq=False)
class ReactionGraph:
    """The reactions of the reachable states, one array entry per reaction.

    ``states`` holds the packed codes by state number (the search's numbering);
    ``first`` (one more entry than states) the offsets of each state's reactions;
    ``source`` and ``target`` state numbers (``target`` -1 for a reaction whose
    assignments leave a variable's range); ``inputs`` the bits of the inputs present
    (those the reaction decides, the observed ones included) and ``outputs`` the bits of
    every signal emitted, hidden ones included. Bits are ``space.bits``; when the space
    has more than 62 signals or a packed state space beyond 62 bits, ``states``,
    ``inputs`` and ``outputs`` hold Python ints (dtype object).
    """

    space: StateSpace
    states: Array
    first: Array
    source: Array
    target: Array
    inputs: Array
    outputs: Array

    @property
    def count(self) -> int:
        """The number of states."""
        return len(self.states)

    @property
    def size(self) -> int:
        """The number of reactions."""
        return len(self.source)

    @property
    def nbytes(self) -> int:
        return sum(int(a.nbytes) for a in (self.states, self.first, self.source,
                                           self.target, self.inputs, self.outputs))

    @property
    def wide(self) -> bool:
        """Whether codes and signal bits are Python ints (they do not fit 63 bits)."""
        return bool(self.states.dtype == object)

    def present(self) -> Array:
        """The signals a property reads in each reaction: the inputs present and the
        visible outputs emitted (as in a guard of a ``check``)."""
        return self.inputs | (self.outputs & self.space.visible_mask)

    def edge(self, k: int) -> Edge:
        """Reaction ``k`` as the space's :class:`~.model.Edge`."""
        i = int(self.source[k])
        code = int(self.states[i])
        for j, e in enumerate(self.space.edges(code)):
            if j == k - int(self.first[i]):
                return e
        raise IndexError(k)  # pragma: no cover

    def matrix(self, keep: Array | None = None, reverse: bool = False,
               extra: Array = ()) -> Any:
        """The states-by-states adjacency of the reactions in mask ``keep`` (all when
        None, never those that leave a range), as ``scipy.sparse`` CSR (float64 weights:
        ``scipy.sparse.csgraph`` works on that type, and converting would copy).
        ``reverse`` turns every reaction around (target to source). ``extra`` states
        get an edge from one more node, numbered ``count``: a single start for a search
        from all of them."""
        from scipy.sparse import csr_matrix

        ok = self.target >= 0
        if keep is not None:
            ok &= keep
        src, tgt = self.source[ok], self.target[ok]
        rows, cols = (tgt, src) if reverse else (src, tgt)
        n = self.count + (1 if len(extra) else 0)
        if len(extra):
            more = np.asarray(extra, dtype=rows.dtype)
            rows = np.concatenate([rows, np.full(len(more), self.count, dtype=rows.dtype)])
            cols = np.concatenate([cols, more])
        weights = np.ones(len(rows), dtype=np.float64)
        return csr_matrix((weights, (rows, cols)), shape=(n, n))


def reaction_graph(space: StateSpace, search: Search,
                   limits: Limits | Budget | None = None) -> ReactionGraph:
    """The reactions of every state of the complete search ``search``, as arrays.

    ``search`` may come from another space over the same subject (the same packing):
    an exploration without observed inputs runs frontier by frontier, and ``space``'s
    observed inputs split the reactions here. ``limits`` (the search's own
    :class:`~.limits.Budget`, so that one timeout and one memory limit cover both) is
    checked after every chunk of states and before the arrays are joined.

    Raises
    ------
    fsmcheck.engine.limits.LimitReached
        At the time or memory limit (``states``: how many states had their reactions
        listed).
    """
    if not search.complete:
        raise ValueError("the reaction graph needs a complete exploration")
    if search.space.mult != space.mult:
        raise ValueError("the search explored another state space")
    budget = as_budget(limits or Limits())
    wide = len(space.signals) > 62 or space.size >= 1 << 62
    # The frontier expansion lists reactions unsplit: observed inputs are split after.
    plain = space if not space.observe_mask else (
        search.space if not search.space.observe_mask else StateSpace(space.subject))
    with space.limited(budget), plain.limited(budget):
        if not wide and _vector_reason(plain) is None:
            return _by_chunks(space, plain, search, budget)
        return _by_state(space, search, budget, wide)


def _require(budget: Budget, search: Search, done: int, more: int = 0) -> None:
    """Stop at the time or memory limit (with room for ``more`` bytes), reporting
    progress when it is due; ``done``: states whose reactions are listed."""
    limit = budget.tick(done, search.depth)
    if limit is None and more and not budget.room(more):
        limit = "max-memory"
    if limit is not None:
        raise budget.stop(limit, done, search.depth)


# A table over every packed code (a look-up instead of a binary search) when the space
# has at most DENSE times as many codes as reachable states, or at most DENSE_MIN.
DENSE, DENSE_MIN = 4, 1 << 20


def _state_numbers(states: Array, size: int) -> Callable[[Array], Array]:
    """Packed codes -> state numbers (-1 stays -1): a table over the ``size`` packed
    codes when that is not much more than the states, else binary search."""
    if size <= max(DENSE_MIN, DENSE * len(states)):
        table = np.full(size + 1, -1, dtype=np.int64)  # entry ``size``: a code of -1
        table[states] = np.arange(len(states), dtype=np.int64)

        def look_up(codes: Array) -> Array:
            out = table[np.where(codes < 0, size, codes)]
            if (out[codes >= 0] < 0).any():
                raise AssertionError("internal error: a reaction leaves the explored states")
            return out

        return look_up
    order = np.argsort(states, kind="stable")
    ordered = states[order]

    def number(codes: Array) -> Array:
        pos = np.minimum(np.searchsorted(ordered, codes), len(ordered) - 1)
        out = np.where(codes < 0, -1, order[pos])
        if not (ordered[pos] == codes)[codes >= 0].all():
            raise AssertionError("internal error: a reaction leaves the explored states")
        return out

    return number


def _by_chunks(space: StateSpace, plain: StateSpace, search: Search,
               budget: Budget) -> ReactionGraph:
    """Every reaction, a chunk of states at a time, with the frontier expansion of
    ``plain`` (``space`` without observed inputs)."""
    view = getattr(search.states, "view", None)  # the vector search's column of codes
    states = np.asarray(view() if view is not None else list(search.states), dtype=np.int64)
    number = _state_numbers(states, space.size)
    index_type = np.int32 if len(states) < 1 << 31 else np.int64
    expand = vector._Expansion(plain, budget, cubes=True)
    parts: list[tuple[Array, Array, Array, Array]] = []
    held = states.nbytes * 2
    chunk = vector.CHUNK
    for lo in range(0, len(states), chunk):
        src, tgt, _bits = expand(states[lo:lo + chunk])
        assert expand.cube is not None
        care, value, emits = expand.cube
        src = src + lo
        if space.observe_mask:
            src, tgt, care, value, emits = _split(space, src, tgt, care, value, emits)
        part = (src.astype(index_type), number(tgt).astype(index_type),
                value & care & space.input_mask, emits)
        parts.append(part)
        held += sum(int(a.nbytes) for a in part)
        _require(budget, search, min(lo + chunk, len(states)))
    _require(budget, search, len(states), held)  # joining the chunks copies them
    source, target, inputs, outputs = (
        np.concatenate([p[k] for p in parts]) if parts else np.zeros(0, dtype=np.int64)
        for k in range(4))
    first = np.searchsorted(source, np.arange(len(states) + 1))
    return ReactionGraph(space, states, first, source, target, inputs, outputs)


def _split(space: StateSpace, src: Array, tgt: Array, care: Array, value: Array,
           emits: Array) -> tuple[Array, Array, Array, Array, Array]:
    """Each reaction once per assignment of the observed inputs it leaves free, in the
    order of :meth:`.model.StateSpace.edges` (patterns counted up over the free bits,
    lowest first; patterns with two values of one enumerated signal dropped)."""
    mask = space.observe_mask
    bits = [1 << i for i in range(mask.bit_length()) if mask >> i & 1]
    free = mask & ~care
    rows: list[Array] = []
    extras: list[Array] = []
    keys: list[Array] = []
    for j in range(1 << len(bits)):
        extra = sum(b for k, b in enumerate(bits) if j >> k & 1)
        ok = (extra & ~free) == 0
        for g in space.exclusion.group_masks:
            ok &= np.bitwise_count((value | extra) & g) <= 1
        at = np.flatnonzero(ok)
        rows.append(at)
        extras.append(np.full(len(at), extra, dtype=np.int64))
        keys.append(at * (1 << len(bits)) + j)
    order = np.argsort(np.concatenate(keys), kind="stable")
    row = np.concatenate(rows)[order]
    extra_bits = np.concatenate(extras)[order]
    return (src[row], tgt[row], care[row] | free[row], value[row] | extra_bits, emits[row])


def _by_state(space: StateSpace, search: Search, budget: Budget,
              wide: bool) -> ReactionGraph:
    """Every reaction, state by state (interleaving, feedback, very wide spaces)."""
    index = search.index
    source: list[int] = []
    target: list[int] = []
    inputs: list[int] = []
    outputs: list[int] = []
    first = [0]
    shown = space.input_mask
    for i, code in enumerate(search.states):
        for e in space.edges(code):
            source.append(i)
            target.append(-1 if e.target is None else index[e.target])
            inputs.append(e.value & e.care & shown)
            outputs.append(e.outputs)
        first.append(len(source))
        if i & 1023 == 1023:
            _require(budget, search, i + 1)
    _require(budget, search, len(first) - 1, 5 * 8 * len(source))  # the arrays
    bits_type = object if wide else np.int64
    return ReactionGraph(space, np.array(list(search.states), dtype=bits_type),
                         np.array(first, dtype=np.int64), np.array(source, dtype=np.int64),
                         np.array(target, dtype=np.int64), np.array(inputs, dtype=bits_type),
                         np.array(outputs, dtype=bits_type))

"""The product of a state space with a Büchi automaton (:mod:`.ltl_tableau`), built
breadth first.

A product state is a system state ``code`` at a position where the automaton is in
node ``q``, packed as the *key* ``code * nodes + q`` (where packed states times nodes
would not fit 63 bits, ``code`` is the state's number in the order first met). Its
successors are the reactions from ``code`` that satisfy ``q``'s literals, each followed
by every successor node of ``q``. An edge's acceptance mask has bit ``k < sets`` when
``q`` is in acceptance set ``k`` and bit ``sets + j`` when the reaction satisfies
fairness guard ``j``.

Product states are numbered in the order they are found, breadth first, with parent
links, so the path to any of them is a shortest one. Unless asked not to, the search
also keeps the graph of the states expanded so far in compressed sparse row form
(:class:`ProductGraph`): state ``i``'s edges are ``targets[ends[i-1]:ends[i]]``, one
per successor state (parallel edges merged, their acceptance masks or-ed), by target
number. The emptiness check (:mod:`.ltl_emptiness`) and the evidence
(:mod:`.ltl_lasso`) read those arrays.

Two expansions, one numbering, as in the reachability search
(:mod:`fsmcheck.engine.search`): state by state in Python, or a chunk of frontier at a
time with numpy. There :mod:`fsmcheck.engine.vector` gives every reaction of a chunk of
system states with its present signals, the atoms are evaluated on those arrays
(:func:`~fsmcheck.engine.predicate.compile_guard_array`), and the nodes' literals,
acceptance and successor lists are tables indexed by node. The search switches at a
level boundary once it has :data:`~fsmcheck.engine.search.SWITCH_AT` states, on the
spaces the vector expansion supports; reactions split on the inputs a property reads
(:attr:`StateSpace.observe_mask`) are split here, on the arrays, in the order
:meth:`StateSpace.edges` splits them.
"""

from __future__ import annotations

from array import array
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from ..engine.limits import Budget, LimitReached
from ..engine.model import Edge, StateSpace
from ..engine.predicate import compile_guard
from ..engine.search import SWITCH_AT, _vector_reason
from .fairness import Fairness
from .ltl_tableau import Buchi

if TYPE_CHECKING:
    from ..analyses.statespace import Subject

Arr = Any  # numpy arrays (imported only by the vector expansion)

CHUNK = 1 << 16  # frontier product states expanded at once by numpy
TEMPORARIES = 600  # bytes of numpy temporaries per product state of a chunk, at most
TABLE = 1 << 16  # largest automaton table over (node, letter) kept; bit tests beyond
DENSE_INDEX = 1 << 27  # largest packed product space numbered by a dense table (int32)
KEY_LIMIT = (1 << 63) - 1  # product keys (packed state * nodes + node) are int64
MAX_NUMBER = (1 << 31) - 1  # state numbers and edge targets are int32 (scipy's indices)


class ProductLimit(Exception):
    """The product outgrew what its int32 arrays can number (2^31 states or edges)."""


class ProductGraph:
    """The product explored so far: keys and parents by state number, and (with
    ``edges``) the edges of the states expanded so far as CSR arrays.

    The arrays are :mod:`array` arrays, read as numpy arrays without a copy
    (:meth:`view`) by the vector expansion and the large-graph algorithms.
    """

    def __init__(self, nq: int, acc_bits: int, edges: bool):
        self.nq = nq
        self.edges = edges
        self.keys = array("q")  # product key of each state
        self.parent = array("i")  # state number of its parent (-1 for an initial state)
        self.ends = array("q")  # per expanded state: the end of its edges in targets
        self.targets = array("i")
        code = next(c for bits, c in ((8, "B"), (16, "H"), (32, "I"), (64, "Q"))
                    if acc_bits <= bits)
        self.acc = array(code)  # acceptance mask of each edge
        self.expanded = 0  # states 0 .. expanded-1 have their edges
        self.depth = 0  # of the last level expanded or being expanded

    @property
    def count(self) -> int:
        return len(self.keys)

    def path(self, i: int) -> list[int]:
        """State numbers from an initial state to ``i``: a shortest path."""
        out = [i]
        while self.parent[out[-1]] >= 0:
            out.append(self.parent[out[-1]])
        return out[::-1]

    def edges_of(self, i: int) -> range:
        """Positions of state ``i``'s edges in ``targets`` and ``acc``."""
        if i >= self.expanded:
            return range(0)
        return range(self.ends[i - 1] if i else 0, self.ends[i])

    def dtype(self, name: str) -> Any:
        """The numpy type of one of the arrays."""
        import numpy as np

        return {"q": np.int64, "i": np.int32, "B": np.uint8, "H": np.uint16,
                "I": np.uint32, "Q": np.uint64}[getattr(self, name).typecode]

    def view(self, name: str) -> Arr:
        """One of the arrays as a numpy array without a copy. The array cannot grow
        while the view lives: callers drop it before the search goes on."""
        import numpy as np

        a = getattr(self, name)
        return np.frombuffer(a, dtype=self.dtype(name)) if len(a) \
            else np.zeros(0, dtype=self.dtype(name))

    def extend(self, name: str, values: Arr) -> None:
        """Append a numpy array to one of the arrays (converted to its type)."""
        extend(getattr(self, name), values)

    def indptr(self) -> Arr:
        """CSR row pointers over every state (those not expanded have no edges)."""
        import numpy as np

        out = np.empty(self.count + 1, dtype=np.int64)
        out[0] = 0
        out[1:self.expanded + 1] = self.view("ends")
        out[self.expanded + 1:] = out[self.expanded]
        return out

    @property
    def nbytes(self) -> int:
        return sum(a.itemsize * len(a) for a in (self.keys, self.parent, self.ends,
                                                  self.targets, self.acc))


def extend(target: array, values: Arr) -> None:  # type: ignore[type-arg]
    """Append the numpy array ``values`` to the :mod:`array` array ``target``, converted
    to its type (one copy)."""
    import numpy as np

    dtype = {"q": np.int64, "i": np.int32, "B": np.uint8, "H": np.uint16, "I": np.uint32,
             "Q": np.uint64}[target.typecode]
    data: Any = np.ascontiguousarray(values, dtype=dtype)
    target.frombytes(memoryview(data).cast("B"))


Letters = list[tuple[int, Edge]]  # each reaction from a code with the mask of its atoms


class Product:
    """The product of ``space`` with ``buchi``, explored breadth first by :meth:`explore`.

    ``edges=False`` keeps no graph (parents only): enough for a safety check, which
    looks for a path to a goal node. ``vector`` forces the numpy expansion on (from the
    first level, where the space allows it) or off; by default it is used once the
    product has :data:`SWITCH_AT` states.
    """

    def __init__(self, subject: Subject, space: StateSpace, buchi: Buchi, fairness: Fairness,
                 *, edges: bool = True, vector: bool | None = None):
        self.space, self.buchi = space, buchi
        self.nq = buchi.size
        self.tests = [compile_guard(a, space) for a in buchi.atoms]
        index = {a: i for i, a in enumerate(buchi.atoms)}
        self.shift = buchi.sets
        self.fair_bits = [1 << index[g] for g in fairness.guards]
        self.acc_bits = buchi.sets + len(self.fair_bits)
        self.all = (1 << self.acc_bits) - 1
        self.graph = ProductGraph(self.nq, self.acc_bits, edges)
        self.index: dict[int, int] = {}
        self.letters: dict[int, Letters] = {}
        self.deadlocks: set[int] = set()  # reachable codes without any reaction
        self.dead_goal = False  # some state with a goal node has no reaction
        self.violation: tuple[int, Edge] | None = None  # the first: state number, reaction
        self.stop_on_violation = True
        self.engine = "per-state"
        self.vector = vector
        reason = _vector_reason(space)
        if reason is not None and space.observe_mask:
            reason = _vector_reason(StateSpace(subject))  # the split is done here
        # A packed state times the nodes may not fit the int64 keys (token lights 16:
        # 10^30 combinations of modes and values): the states met are then numbered
        # densely, in the order first met, and a key packs that number instead; the
        # vector path, which computes keys from packed states, is not taken.
        self.codes: list[int] | None = None  # the packed state of each dense number
        self.code_number: dict[int, int] = {}
        if space.size * self.nq > KEY_LIMIT:
            self.codes = []
            reason = reason or "product keys beyond 63 bits: states numbered as met"
        self.vector_reason = reason
        self._arrays: _Arrays | None = None

    # -- reactions, per state ------------------------------------------------------------

    def letters_of(self, code: int) -> Letters:
        """Each reaction from ``code`` with the mask of the atoms it satisfies."""
        out = self.letters.get(code)
        if out is not None:
            return out
        space = self.space
        codes = space.unpack(code)
        shown, visible = space.input_mask, space.visible_mask
        out = []
        for e in space.edges(code):
            bits = (e.value & e.care & shown) | (e.outputs & visible)
            mask = 0
            for k, t in enumerate(self.tests):
                if t(codes, bits):
                    mask |= 1 << k
            out.append((mask, e))
        if not out:
            self.deadlocks.add(code)
        if self._arrays is None:  # the vector expansion needs this only for evidence
            self.letters[code] = out
        return out

    def acceptance(self, q: int, mask: int) -> int:
        """The acceptance mask of a reaction with atoms ``mask`` from node ``q``."""
        acc = self.buchi.accepting[q]
        for k, bit in enumerate(self.fair_bits):
            if mask & bit:
                acc |= 1 << (self.shift + k)
        return acc

    def allows(self, q: int, mask: int) -> bool:
        pos = self.buchi.positive[q]
        return mask & pos == pos and not mask & self.buchi.negative[q]

    def reactions(self, u: int, v: int) -> list[tuple[int, Edge]]:
        """(acceptance mask, reaction) of every reaction that leads from product state
        ``u`` to product state ``v``, in the order of :meth:`StateSpace.edges`."""
        cu, qu = self._split(u)
        cv, qv = self._split(v)
        if qv not in self.buchi.successors[qu]:
            return []
        return [(self.acceptance(qu, mask), e) for mask, e in self.letters_of(cu)
                if e.target == cv and self.allows(qu, mask)]

    def violating(self, u: int) -> Edge:
        """The first reaction from product state ``u`` that its node allows and that
        leaves a variable's range."""
        code, q = self._split(u)
        return next(e for mask, e in self.letters_of(code)
                    if e.target is None and self.allows(q, mask))

    def code(self, i: int) -> int:
        return self._split(i)[0]

    def _split(self, i: int) -> tuple[int, int]:
        """The packed state and the node of product state ``i``."""
        c, q = divmod(self.graph.keys[i], self.nq)
        return (c if self.codes is None else self.codes[c]), q

    def _packed(self, code: int) -> int:
        """What a key packs for the state ``code``: itself, or its dense number."""
        if self.codes is None:
            return code
        n = self.code_number.get(code)
        if n is None:
            n = self.code_number[code] = len(self.codes)
            self.codes.append(code)
        return n

    # -- the search ----------------------------------------------------------------------

    def explore(self, budget: Budget, *, goals: frozenset[int] = frozenset(),
                on_goal: Callable[[int], bool] | None = None,
                on_level: Callable[[], bool] | None = None,
                stop_on_violation: bool = True) -> str:
        """Explore breadth first within ``budget``; returns why it stopped:
        ``"complete"``, ``"violation"`` (:attr:`violation` says where; without
        ``stop_on_violation`` the first one is recorded and the reactions that leave a
        range are left out), ``"goal"``
        (``on_goal``, called in numbering order on each new state whose node is in
        ``goals``, returned True), ``"level"`` (``on_level``, called each time a level
        has been expanded, returned True) or the limit reached (``"max-states"``,
        ``"timeout"``, ``"max-memory"``)."""
        self.stop_on_violation = stop_on_violation
        try:
            with self.space.limited(budget, lambda: self.graph.count):
                return self._explore(budget, goals, on_goal, on_level)
        except LimitReached as stop:  # building a member's table or a state's reactions
            return stop.limit

    def _explore(self, budget: Budget, goals: frozenset[int],
                 on_goal: Callable[[int], bool] | None,
                 on_level: Callable[[], bool] | None) -> str:
        g, nq = self.graph, self.nq
        for c in self.space.initial():
            for q in self.buchi.initial:
                key = self._packed(c) * nq + q
                if key not in self.index:
                    self._add(key, -1)
        if on_goal is not None and self._goals(0, goals, on_goal):
            return "goal"
        vectorise = self.vector is not False and self.vector_reason is None
        max_states = budget.limits.max_states or MAX_NUMBER
        level_end = g.count
        if vectorise and self.vector:
            return self._explore_vector(budget, 0, level_end, goals, on_goal, on_level)
        i = 0
        while i < g.count:
            if i == level_end:
                if on_level is not None and on_level():
                    return "level"
                g.depth += 1
                level_end = g.count
                if vectorise and g.count >= SWITCH_AT:
                    return self._explore_vector(budget, i, level_end, goals, on_goal,
                                                on_level)
            found = g.count
            if not self._expand(i, goals):
                return "violation"
            if on_goal is not None and g.count > found and self._goals(found, goals, on_goal):
                return "goal"
            i += 1
            if i < g.count:  # the state limit exactly, as the engine's per-state search
                if g.count >= max_states:
                    budget.stop("max-states", g.count, g.depth)
                    return "max-states"
                if i & 255 == 0 and budget.tick(g.count, g.depth) is not None:
                    return str(budget.reached)
        return "complete"

    def _add(self, key: int, parent: int) -> int:
        g = self.graph
        n = g.count
        if n >= MAX_NUMBER:
            raise ProductLimit(f"more than {MAX_NUMBER:,} product states")
        if key > KEY_LIMIT:
            raise ProductLimit(
                f"a state's key needs {key.bit_length()} bits (its packed state times "
                f"{self.nq} automaton nodes), more than the 63 the explicit product "
                "numbers; --engine bdd checks LTL symbolically")
        self.index[key] = n
        g.keys.append(key)
        g.parent.append(parent)
        return n

    def _expand(self, i: int, goals: frozenset[int]) -> bool:
        """Number the successors of state ``i`` and store its edges; False (with
        :attr:`violation` set) at a reaction its node allows that leaves a range."""
        g, b, nq = self.graph, self.buchi, self.nq
        code, q = self._split(i)
        pos, neg, nexts = b.positive[q], b.negative[q], b.successors[q]
        letters = self.letters_of(code)
        if not letters and q in goals:
            self.dead_goal = True
        out: dict[int, int] = {}
        index = self.index
        for mask, e in letters:
            if mask & pos != pos or mask & neg:
                continue
            if e.target is None:
                if self.violation is None:
                    self.violation = (i, e)
                if self.stop_on_violation:
                    return False
                continue
            acc = self.acceptance(q, mask)
            t = self._packed(e.target) * nq
            for q2 in nexts:
                n = index.get(t + q2)
                if n is None:
                    n = self._add(t + q2, i)
                out[n] = out.get(n, 0) | acc
        if g.edges:  # in the order first met, as the vector expansion stores them
            for n, acc in out.items():
                g.targets.append(n)
                g.acc.append(acc)
            g.ends.append(len(g.targets))
            if len(g.targets) > MAX_NUMBER:
                raise ProductLimit(f"more than {MAX_NUMBER:,} product edges")
        g.expanded += 1
        return True

    def _goals(self, first: int, goals: frozenset[int], on_goal: Callable[[int], bool]) -> bool:
        keys, nq = self.graph.keys, self.nq
        return any(keys[n] % nq in goals and on_goal(n) for n in range(first, len(keys)))

    # -- the same search, a chunk of frontier at a time ----------------------------------

    def _explore_vector(self, budget: Budget, i: int, level_end: int, goals: frozenset[int],
                        on_goal: Callable[[int], bool] | None,
                        on_level: Callable[[], bool] | None) -> str:
        arrays = self._arrays = _Arrays(self, goals, budget)
        self.letters.clear()  # from here on reactions are cached for evidence only
        g = self.graph
        self.engine = f"vector (numpy, {arrays.index.kind} index)"
        while i < g.count:
            if i == level_end:
                if on_level is not None and on_level():
                    return "level"
                g.depth += 1
                level_end = g.count
            stop = min(level_end, i + CHUNK)
            if not budget.room(TEMPORARIES * (stop - i)):
                budget.stop("max-memory", g.count, g.depth)
                return "max-memory"
            found = g.count
            event = arrays.expand(i, stop, budget.limits.max_states)
            if on_goal is not None and g.count > found and arrays.goals_among(found, on_goal):
                return "goal"
            if event is not None:
                if event == "max-states":
                    budget.stop(event, g.count, g.depth)
                return event
            i = stop
            if i < g.count and budget.tick(g.count, g.depth) is not None:
                return str(budget.reached)
        return "complete"


class _Arrays:
    """The numpy side of a product search: the automaton as tables, the index of keys,
    and the expansion of a chunk of product states."""

    def __init__(self, product: Product, goals: frozenset[int], budget: Budget,
                 numbered: bool = True):
        import numpy as np

        from ..engine.graph import _split
        from ..engine.predicate import compile_guard_array
        from ..engine.vector import _Expansion

        self.np = np
        self.product = product
        space, b = product.space, product.buchi
        self.nq = product.nq
        self.space = space
        self.expansion = _Expansion(space, budget, cubes=True)
        self.split = _split
        self.atoms = [compile_guard_array(a, space) for a in b.atoms]
        self.pos = np.array(b.positive, dtype=np.int64)
        self.neg = np.array(b.negative, dtype=np.int64)
        self.node_acc = np.array(b.accepting, dtype=np.int64)
        self.nsucc = np.array([len(s) for s in b.successors], dtype=np.int64)
        self.succ_start = np.cumsum(self.nsucc) - self.nsucc
        self.succ = np.array([q for s in b.successors for q in s], dtype=np.int64)
        self.goals = np.array(sorted(goals), dtype=np.int64)
        self.fair = [(bit.bit_length() - 1, product.shift + k)
                     for k, bit in enumerate(product.fair_bits)]
        self.width = len(b.atoms)
        self.table = self._transitions() if self.nq << self.width <= TABLE else None
        g = product.graph
        size = space.size * self.nq
        if numbered:
            keys = g.view("keys")
            self.index: _DenseIndex | _SortedIndex = _DenseIndex(size, keys) \
                if size <= DENSE_INDEX else _SortedIndex(keys)
            del keys
            product.index = {}
        # distinct codes of a chunk: a scratch table over the codes when it is small
        self.seen = np.zeros(space.size, dtype=np.int32) if space.size <= DENSE_INDEX \
            else None

    def _transitions(self) -> tuple[Arr, Arr]:
        """The automaton as two tables over (node, letter), a letter being the mask of
        the atoms true: whether the node allows it, and the acceptance mask of an edge
        labelled with it."""
        np = self.np
        letters = np.arange(1 << self.width, dtype=np.int64)[None, :]
        pos, neg = self.pos[:, None], self.neg[:, None]
        allowed = ((letters & pos) == pos) & ((letters & neg) == 0)
        acc = np.broadcast_to(self.node_acc[:, None], allowed.shape).copy()
        for atom, bit in self.fair:
            acc |= ((letters >> atom) & 1) << bit
        return allowed.reshape(-1), acc.reshape(-1)

    def _rows(self, codes: Arr) -> tuple[Arr, Arr, Arr]:
        """Every reaction of ``codes`` (source position, target code or -1, present
        signal bits), split on the observed inputs a reaction leaves free as
        :meth:`StateSpace.edges` splits them (:func:`fsmcheck.engine.graph._split`)."""
        space = self.space
        src, tgt, _bits = self.expansion(codes)
        assert self.expansion.cube is not None  # cubes=True
        care, value, emits = self.expansion.cube
        if space.observe_mask:
            src, tgt, care, value, emits = self.split(space, src, tgt, care, value, emits)
        return src, tgt, (value & care & space.input_mask) | (emits & space.visible_mask)

    def _letters(self, codes: Arr, nodes: Arr, repeats: bool
                 ) -> tuple[Arr, Arr, Arr, bool]:
        """Every reaction of ``codes`` (position in ``codes``, target code or -1, mask
        of the atoms it satisfies), in the per-state order, and (asked with
        ``repeats``: only edges stored need it; else False) whether some code has two
        reactions to one target. Each distinct code is expanded once (a code comes with
        as many nodes as the automaton is in there)."""
        np, product = self.np, self.product
        if self.seen is not None:
            first, which = _first_occurrences(np, self.seen, codes)
            distinct = codes[first]
        else:
            distinct, which = np.unique(codes, return_inverse=True)
        src, tgt, bits = self._rows(distinct)
        per_code = np.bincount(src, minlength=len(distinct))
        if not per_code.all():
            product.deadlocks.update(distinct[per_code == 0].tolist())
            if len(self.goals):
                dead = per_code[which] == 0
                product.dead_goal |= bool(np.isin(nodes[dead], self.goals).any())
        twice = False  # some code has two reactions to one target
        several = per_code[src] > 1 if repeats else np.zeros(0, dtype=bool)
        if several.any():
            s2, t2 = src[several], tgt[several]
            order = np.lexsort((t2, s2))
            twice = bool(((s2[order][1:] == s2[order][:-1])
                          & (t2[order][1:] == t2[order][:-1])).any())
        mask = np.zeros(len(src), dtype=np.int64)
        row_codes = distinct[src]
        for k, f in enumerate(self.atoms):
            mask |= f(row_codes, bits).astype(np.int64) << k
        start = np.cumsum(per_code) - per_code
        cnt = per_code[which]
        rep = np.repeat(np.arange(len(codes), dtype=np.int64), cnt)
        rows = np.arange(len(rep), dtype=np.int64) - np.repeat(np.cumsum(cnt) - cnt, cnt) \
            + start[which][rep]
        return rep, tgt[rows], mask[rows], twice

    def successors(self, frontier: Arr) -> tuple[Arr, Arr]:
        """Every product reaction of the product states ``frontier`` (keys): its
        source's position, and its target's key, in the order :meth:`expand` numbers
        them; a state with a reaction its node allows that leaves a range has one row,
        target -1, and no other (the single search stops before it expands that state).
        For a worker of a partitioned search (:class:`ProductExpansion`)."""
        np, nq = self.np, self.nq
        codes, qs = np.divmod(frontier, nq)
        src, tgt, mask, _repeats = self._letters(codes, qs, repeats=False)
        q = qs[src]
        if self.table is not None:
            ok = self.table[0][(q << self.width) | mask]
        else:
            pos = self.pos[q]
            ok = ((mask & pos) == pos) & ((mask & self.neg[q]) == 0)
        bad = ok & (tgt < 0)
        if bad.any():  # only the first such row of each state that has one
            at = np.flatnonzero(bad)
            head = np.ones(len(at), dtype=bool)
            head[1:] = src[at][1:] != src[at][:-1]
            broken = np.zeros(len(codes), dtype=bool)
            broken[src[at]] = True
            ok &= ~broken[src]
            ok[at[head]] = True
        src, tgt, q = src[ok], tgt[ok], q[ok]
        bad = tgt < 0
        cnt = np.where(bad, 1, self.nsucc[q])
        rep = np.repeat(np.arange(len(src), dtype=np.int64), cnt)
        j = np.arange(len(rep), dtype=np.int64) - np.repeat(np.cumsum(cnt) - cnt, cnt) \
            + self.succ_start[q][rep]
        targets = np.where(bad[rep], -1,
                           tgt[rep] * nq + self.succ[np.minimum(j, max(len(self.succ) - 1, 0))])
        return src[rep], targets

    def expand(self, i: int, stop: int, max_states: int | None) -> str | None:
        """Expand states ``i .. stop-1``: number their new successors, store their
        edges. Returns ``"violation"`` or ``"max-states"`` when it stops there."""
        np, nq, product = self.np, self.nq, self.product
        g = product.graph
        keys = g.view("keys")
        frontier = keys[i:stop].copy()
        del keys
        codes, qs = np.divmod(frontier, nq)
        src, tgt, mask, repeats = self._letters(codes, qs, repeats=g.edges)
        q = qs[src]
        letter = (q << self.width) | mask if self.table is not None else None
        if letter is not None:
            assert self.table is not None
            ok = self.table[0][letter]
        else:
            pos = self.pos[q]
            ok = ((mask & pos) == pos) & ((mask & self.neg[q]) == 0)
        bad = ok & (tgt < 0)
        violation: int | None = None
        if bad.any():
            violation = i + int(src[int(np.argmax(bad))])
            if product.violation is None:
                product.violation = (violation, product.violating(violation))
            if product.stop_on_violation:  # expand the states before it, then stop there
                ok &= src < violation - i
                stop = violation
            else:
                ok &= tgt >= 0
                violation = None
        src, tgt, mask, q = src[ok], tgt[ok], mask[ok], q[ok]
        if letter is not None and self.table is not None:
            acc = self.table[1][letter[ok]]
        else:
            acc = self.node_acc[q]
            for atom, bit in self.fair:
                acc |= ((mask >> atom) & 1) << bit
        cnt = self.nsucc[q]
        rep = np.repeat(np.arange(len(src), dtype=np.int64), cnt)
        j = np.arange(len(rep), dtype=np.int64) - np.repeat(np.cumsum(cnt) - cnt, cnt) \
            + self.succ_start[q][rep]
        src, acc = src[rep], acc[rep]
        tkeys = tgt[rep] * nq + self.succ[j]
        numbers = self.index.lookup(tkeys)
        last = self._number(numbers, tkeys, src + i, max_states)
        event = None
        if last is not None:  # the state whose successors reach max_states is the last
            event, stop, violation = "max-states", last + 1, None
        if g.edges:
            self._store_edges(i, stop, src, numbers, acc, repeats)
        g.expanded = stop
        if violation is not None:
            return "violation"
        return event

    def _number(self, numbers: Arr, tkeys: Arr, parents: Arr,
                max_states: int | None) -> int | None:
        """Give the new keys numbers in the order they are first met (in place in
        ``numbers``). With ``max_states``, as the per-state search: the new states up
        to the state whose successors reach the limit; returns that state's number."""
        np, g = self.np, self.product.graph
        fresh = numbers < 0
        if not fresh.any():
            return None
        cand, cand_parents = tkeys[fresh], parents[fresh]
        first, group = self.index.first_occurrences(cand)
        new_keys, new_parents = cand[first], cand_parents[first]  # parents nondecreasing
        n = g.count
        take, last = len(new_keys), None
        if max_states is not None and n + take >= max_states:
            last = int(new_parents[max(0, max_states - n - 1)])
            take = int(np.searchsorted(new_parents, last, side="right"))
        if n + take > MAX_NUMBER:
            raise ProductLimit(f"more than {MAX_NUMBER:,} product states")
        numbers[fresh] = np.where(group < take, n + group, -1)
        g.extend("keys", new_keys[:take])
        g.extend("parent", new_parents[:take])
        self.index.add(new_keys[:take], np.arange(n, n + take, dtype=np.int64))
        return last

    def _store_edges(self, i: int, stop: int, src: Arr, numbers: Arr, acc: Arr,
                     repeats: bool) -> None:
        """Append the edges of states ``i .. stop-1`` in the order first met: one per
        (source, target), masks or-ed. Only when a code has two reactions to one target
        (``repeats``) can an edge repeat, and only then are they sorted out."""
        np, g = self.np, self.product.graph
        keep = (numbers >= 0) & (src < stop - i)
        sources, targets, acc = src[keep], numbers[keep], acc[keep]
        if repeats and len(sources):
            pair = (sources << 31) | targets
            order = np.argsort(pair, kind="stable")
            ordered = pair[order]
            heads = np.flatnonzero(np.r_[True, ordered[1:] != ordered[:-1]])
            merged = np.bitwise_or.reduceat(acc[order], heads)
            firsts = np.argsort(order[heads], kind="stable")  # back to the order first met
            pair, acc = ordered[heads][firsts], merged[firsts]
            sources, targets = pair >> 31, pair & MAX_NUMBER
        per_state = np.bincount(sources, minlength=stop - i)
        base = g.ends[-1] if len(g.ends) else 0
        if base + len(targets) > MAX_NUMBER:
            raise ProductLimit(f"more than {MAX_NUMBER:,} product edges")
        g.extend("targets", targets)
        g.extend("acc", acc)
        g.extend("ends", base + np.cumsum(per_state))

    def goals_among(self, first: int, on_goal: Callable[[int], bool]) -> bool:
        """Call ``on_goal`` on the states from ``first`` on whose node is a goal."""
        np = self.np
        if not len(self.goals):
            return False
        keys = self.product.graph.view("keys")
        hits = np.flatnonzero(np.isin(keys[first:] % self.nq, self.goals)) + first
        del keys
        return any(on_goal(int(n)) for n in hits)


class ProductExpansion:
    """The product's reactions a chunk of product states at a time, for a worker of a
    partitioned search (:func:`fsmcheck.engine.shared.explore_shared`): what
    :class:`fsmcheck.engine.vector._Expansion` is to a state space. ``facts()`` tells
    what the driver's product would have learnt: the system states without a reaction,
    and whether a state with a goal node has none."""

    def __init__(self, product: Product, goals: frozenset[int], budget: Budget):
        self.product = product
        self.arrays = _Arrays(product, goals, budget, numbered=False)

    def __call__(self, frontier: Arr) -> tuple[Arr, Arr, None]:
        src, targets = self.arrays.successors(frontier)
        return src, targets, None

    def facts(self) -> dict[str, Any]:
        return {"deadlocks": sorted(self.product.deadlocks),
                "dead_goal": self.product.dead_goal}


def _first_occurrences(np: Any, table: Arr, keys: Arr) -> tuple[Arr, Arr]:
    """For ``keys`` (repeats allowed) whose entries in ``table`` are 0: a mask of the
    first occurrence of each key, and for every entry the rank of its key among those
    first occurrences. Linear, without sorting: each key's entry holds minus its first
    position for a moment, then 0 again."""
    at = np.arange(1, len(keys) + 1, dtype=np.int32)
    table[keys] = -len(keys) - 1
    np.maximum.at(table, keys, -at)
    first_at = -table[keys] - 1
    table[keys] = 0
    first = first_at == at - 1
    return first, (np.cumsum(first) - 1)[first_at]


class _DenseIndex:
    """Key -> state number in a table over the whole packed product space (its pages
    are touched, so held, only where states are found)."""

    kind = "dense"

    def __init__(self, size: int, keys: Arr):
        import numpy as np

        self.np = np
        self.table = np.zeros(size, dtype=np.int32)  # number + 1; 0 for not found
        self.table[keys] = np.arange(1, len(keys) + 1, dtype=np.int32)
        self.found = len(keys)

    def lookup(self, keys: Arr) -> Arr:
        return self.table[keys].astype(self.np.int64) - 1

    def first_occurrences(self, keys: Arr) -> tuple[Arr, Arr]:
        """For keys not found yet: :func:`_first_occurrences` in the table."""
        return _first_occurrences(self.np, self.table, keys)

    def add(self, keys: Arr, numbers: Arr) -> None:
        self.table[keys] = numbers + 1
        self.found += len(keys)

    @property
    def nbytes(self) -> int:
        # the pages touched: at most one per state found, at most the table
        return int(min(self.table.nbytes, 4096 * self.found))


class _SortedIndex:
    """Key -> state number by binary search in the sorted keys."""

    kind = "sorted"

    def __init__(self, keys: Arr):
        import numpy as np

        self.np = np
        order = np.argsort(keys, kind="stable")
        self.keys = keys[order].copy()
        self.numbers = order.astype(np.int32)

    def first_occurrences(self, keys: Arr) -> tuple[Arr, Arr]:
        """As :meth:`_DenseIndex.first_occurrences`, by sorting."""
        np = self.np
        _u, first_at, which = np.unique(keys, return_index=True, return_inverse=True)
        order = np.argsort(first_at, kind="stable")
        rank = np.empty(len(order), dtype=np.int64)
        rank[order] = np.arange(len(order), dtype=np.int64)
        first = np.zeros(len(keys), dtype=bool)
        first[first_at] = True
        return first, rank[which]

    def lookup(self, keys: Arr) -> Arr:
        np = self.np
        out = np.full(len(keys), -1, dtype=np.int64)
        if len(self.keys):
            pos = np.minimum(np.searchsorted(self.keys, keys), len(self.keys) - 1)
            hit = self.keys[pos] == keys
            out[hit] = self.numbers[pos[hit]]
        return out

    def add(self, keys: Arr, numbers: Arr) -> None:
        np = self.np
        order = np.argsort(keys)
        at = np.searchsorted(self.keys, keys[order])
        self.keys = np.insert(self.keys, at, keys[order])
        self.numbers = np.insert(self.numbers, at, numbers[order].astype(np.int32))

    @property
    def nbytes(self) -> int:
        return int(self.keys.nbytes + self.numbers.nbytes)


def continues(product: Product, code: int, budget: int) -> bool | None:
    """Whether some infinite run of the system starts in ``code``: True when a depth
    first search from it closes a cycle, False when it ends everywhere, None when it
    meets ``budget`` states first."""
    space = product.space
    colour: dict[int, int] = {code: 1}  # 1 on the stack, 2 finished
    stack: list[tuple[int, Sequence[int | None], int]] = [(code, space.successors(code), 0)]
    while stack:
        c, succ, k = stack[-1]
        if k == len(succ):
            colour[c] = 2
            stack.pop()
            continue
        stack[-1] = (c, succ, k + 1)
        t = succ[k]
        if t is None:
            continue
        seen = colour.get(t)
        if seen == 1:
            return True
        if seen is None:
            if len(colour) >= budget:
                return None
            colour[t] = 1
            stack.append((t, space.successors(t), 0))
    return False

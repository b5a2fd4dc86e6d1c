"""Breadth-first expansion a frontier at a time, with numpy.

The per-state search (:mod:`.search`) spends its time in Python, once per reaction. Here
the Python work is per *chunk of frontier*: every member's successor table is a set of
flat arrays (per local code, a run of (care, value, target, outputs) entries, one per
input cube and reaction), and the successors of a whole chunk are computed with array
operations in the same nested order as :meth:`StateSpace.successors` (member by member
in the system's order, cube by cube, reaction by reaction). Duplicates are removed keeping
the first occurrence, so states are numbered exactly as the per-state search numbers
them, and parent links, depths and counterexamples are the same.

The visited set is a bitmap over the packed state space when that space is small enough
(one bit per *possible* state), else a sorted array of packed codes (8 bytes per reached
state), merged chunk by chunk.

numpy is imported by this module only: the search switches here when a search grows
large (see :data:`SWITCH_AT`), so small models never pay for the import.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, overload

import numpy as np

from .component import VIOLATION
from .model import PULSE

if TYPE_CHECKING:
    from .limits import Budget
    from .model import Edge, StateSpace
    from .search import Search
    from .workers import Goals

I64 = Any  # numpy int64 arrays (numpy's own generic aliases add nothing to read here)

# Chunks are small enough that a chunk's arrays (256 KiB each) stay in a core's cache:
# lights 4 20 is searched 10% faster than with chunks of 2^19 reactions, and two workers
# searching at once do not compete for memory bandwidth as much.
CHUNK = 1 << 15  # frontier states expanded at once, at most
EDGES = 1 << 15  # reactions expanded at once, about: bounds the temporaries (~4 MB)
TEMPORARIES = 14 * 8  # bytes per reaction that expanding a chunk holds at its peak
BYTEMAP_STATES = 1 << 26  # largest packed space tracked a byte per state (64 MiB)
BITMAP_BITS = 1 << 30  # largest packed space tracked by a bitmap (128 MiB)


class _Table:
    """One member's successor table as flat arrays, grown as local codes are reached.

    The rows of a local code (care, value, target, outputs) are contiguous, at
    ``offset[code]``, ``count[code]`` of them; codes are appended in the order they are
    reached, into arrays whose capacity doubles, so that a search that reaches one new
    local code per level (a long chain of modes) does not copy the table every level.
    """

    FIELDS = 5  # care, value, target, emitted outputs, outputs that feed later members

    def __init__(self, space: StateSpace, i: int, budget: Budget):
        self.budget = budget
        self.comp = space.components[i]
        self.imask = space.internal_masks[i]
        self.mult = space.mult[i]
        self.size = self.comp.size
        self.unbuilt = self.size  # local codes whose rows are not built yet
        self.count = np.full(self.size, -1, dtype=np.int64)  # -1: not built yet
        self.offset = np.zeros(self.size, dtype=np.int64)
        self.used = 0
        self.buffer = np.zeros((self.FIELDS, 0), dtype=np.int64)
        self.care = self.value = self.target = self.emits = self.outs = self.buffer[0]
        self.violates = False

    def counts(self, digits: I64) -> I64:
        """The number of rows of each local code in ``digits``, building the rows of
        those not built yet (their count is -1 until then)."""
        cnt = self.count[digits]
        if self.unbuilt and int(cnt.min(initial=0)) < 0:
            self._build(digits[cnt < 0])
            cnt = self.count[digits]
        return cnt

    def _build(self, missing: I64) -> None:
        """Build the rows of the local codes in ``missing`` (each code once, however
        often it occurs there: a chunk's sources repeat their members' codes)."""
        flat: list[tuple[int, int, int, int]] = []
        # distinct codes by a sort, not np.unique (numpy's unique loads numpy.ma, 12 ms
        # of a small spec's start-up, to ask whether the array is masked), nor a Python
        # set of every occurrence (a chunk holds tens of thousands)
        codes = np.sort(missing)
        heads = np.ones(len(codes), dtype=bool)
        np.not_equal(codes[1:], codes[:-1], out=heads[1:])
        for n, code in enumerate(codes[heads].tolist()):
            if n & 255 == 255:
                self.budget.require()  # a member's table is Python work, per local code
            self.offset[code] = self.used + len(flat)
            for c, v, reactions in self.comp.cubes(code):
                for r in reactions:
                    flat.append((c, v, r.target, r.outputs))
            self.count[code] = self.used + len(flat) - self.offset[code]
            self.unbuilt -= 1
        self._append(flat)

    def _append(self, flat: list[tuple[int, int, int, int]]) -> None:
        rows = np.array(flat, dtype=np.int64).reshape(-1, 4).T
        n, m = self.used, rows.shape[1]
        if n + m > self.buffer.shape[1]:
            grown = np.zeros((self.FIELDS, max(2 * self.buffer.shape[1], n + m, 16)),
                             dtype=np.int64)
            grown[:, :n] = self.buffer[:, :n]
            self.buffer = grown
        self.buffer[:4, n:n + m] = rows
        self.buffer[4, n:n + m] = rows[3] & self.imask  # what feeds later members
        self.used = n + m
        self.care, self.value, self.target, self.emits, self.outs = self.buffer[:, :n + m]
        self.violates = self.violates or bool((rows[2] == VIOLATION).any())

    @property
    def nbytes(self) -> int:
        return int(self.count.nbytes + self.offset.nbytes + self.buffer.nbytes)


class _Column(Sequence[int]):
    """An int array in fixed-size blocks, read back as Python ints (``Search.states`` and
    ``parent``): growing it never copies what is stored (a growing numpy array would, and
    would hold up to twice the memory while it does)."""

    BLOCK = 1 << 20

    def __init__(self, values: Sequence[int], dtype: Any):
        self.dtype = dtype
        self.block = self.BLOCK  # fixed for this column's life
        self.blocks: list[I64] = []
        self.n = 0
        self.extend(np.array(values, dtype=dtype))

    def extend(self, more: I64) -> None:
        k = 0
        while k < len(more):
            used = self.n % self.block
            if used == 0:  # the first block grows as it fills; the next ones are whole
                first = min(len(more) - k, self.block) if not self.blocks else self.block
                self.blocks.append(np.empty(first, dtype=self.dtype))
            last = self.blocks[-1]
            take = min(self.block - used, len(more) - k)
            if used + take > len(last):  # only the last block grows, doubling up to BLOCK
                grown = np.empty(min(self.block, max(used + take, 2 * len(last))),
                                 dtype=self.dtype)
                grown[:used] = last[:used]
                self.blocks[-1] = last = grown
            last[used:used + take] = more[k:k + take]
            self.n += take
            k += take

    def span(self, start: int, stop: int) -> I64:
        """Entries ``start:stop`` as one array (a copy only when it spans blocks)."""
        stop = min(stop, self.n)
        if stop <= start:
            return np.zeros(0, dtype=self.dtype)
        b0, b1 = start // self.block, (stop - 1) // self.block
        base = b0 * self.block
        if b0 == b1:
            return self.blocks[b0][start - base:stop - base]
        return np.concatenate([
            self.blocks[b][max(start - b * self.block, 0):min(stop - b * self.block,
                                                              self.block)]
            for b in range(b0, b1 + 1)])

    def view(self) -> I64:
        return self.span(0, self.n)

    def __len__(self) -> int:
        return self.n

    @overload
    def __getitem__(self, i: int) -> int: ...
    @overload
    def __getitem__(self, i: slice) -> list[int]: ...

    def __getitem__(self, i: int | slice) -> int | list[int]:
        if isinstance(i, slice):
            return list(self.view()[i].tolist())
        if i < 0:
            i += self.n
        if not 0 <= i < self.n:
            raise IndexError(i)
        return int(self.blocks[i // self.block][i % self.block])

    def __iter__(self) -> Iterator[int]:
        for b, block in enumerate(self.blocks):
            yield from block[:min(self.block, self.n - b * self.block)].tolist()

    @property
    def nbytes(self) -> int:
        # What is stored: the unused tail of the last block is never written, so the
        # system has not given it pages.
        return self.n * self.itemsize

    @property
    def itemsize(self) -> int:
        return int(np.dtype(self.dtype).itemsize)


class _Index(Mapping[int, int]):
    """``Search.index`` (packed code -> state number), built on first use."""

    def __init__(self, states: _Column):
        self.states = states
        self._order: I64 | None = None
        self._sorted: I64 | None = None

    def _lookup(self, code: int) -> int | None:
        if self._order is None or self._sorted is None:
            self._order = np.argsort(self.states.view(), kind="stable")
            self._sorted = self.states.view()[self._order]
        k = int(np.searchsorted(self._sorted, code))
        if k < len(self._sorted) and int(self._sorted[k]) == code:
            return int(self._order[k])
        return None

    def __getitem__(self, code: int) -> int:
        found = self._lookup(code)
        if found is None:
            raise KeyError(code)
        return found

    def __contains__(self, code: object) -> bool:
        return isinstance(code, int) and self._lookup(code) is not None

    def __iter__(self) -> Iterator[int]:
        return iter(self.states)

    def __len__(self) -> int:
        return len(self.states)


class _Visited:
    """Packed codes already reached: a byte per possible state when the packed space is
    small (:data:`BYTEMAP_STATES`), a bit per possible state up to
    :data:`BITMAP_BITS`, else a sorted array of the codes reached. (A byte costs eight
    times a bit, but it is set by a plain assignment, where a bit needs numpy's
    ``bitwise_or.at``, seven times slower.)"""

    def __init__(self, space_size: int, codes: I64, budget: Budget,
                 shared: I64 | None = None):
        self.kind = "sorted array"
        if shared is not None:  # a byte per possible state, in memory workers share
            self.kind, self.bits = "bytemap", shared
            self.add(codes)
            return
        for kind, limit, nbytes in (("bytemap", BYTEMAP_STATES, space_size),
                                    ("bitmap", BITMAP_BITS, (space_size + 7) // 8)):
            if space_size <= limit and budget.room(2 * nbytes):
                self.kind = kind
                self.bits = np.zeros(nbytes, dtype=np.uint8)
                self.add(codes)
                return
        self.sorted = np.sort(codes)

    @property
    def bitmap(self) -> bool:
        """Whether memory is set aside per possible state (not per state reached)."""
        return self.kind != "sorted array"

    def fresh(self, codes: I64) -> I64:
        """A mask of the codes not yet visited."""
        if self.kind == "bytemap":
            return self.bits[codes] == 0
        if self.kind == "bitmap":
            return (self.bits[codes >> 3] >> (codes & 7).astype(np.uint8)) & 1 == 0
        if len(self.sorted) == 0:
            return np.ones(len(codes), dtype=bool)
        pos: I64 = np.minimum(np.searchsorted(self.sorted, codes), len(self.sorted) - 1)
        return self.sorted[pos] != codes

    def add(self, codes: I64) -> None:
        """Mark ``codes`` (distinct, none visited before) as visited."""
        if self.kind == "bytemap":
            self.bits[codes] = 1
        elif self.kind == "bitmap":
            np.bitwise_or.at(self.bits, codes >> 3,
                             np.left_shift(1, codes & 7).astype(np.uint8))
        else:
            new = np.sort(codes)
            self.sorted = np.insert(self.sorted, np.searchsorted(self.sorted, new), new)

    def remove(self, codes: I64) -> None:
        """Unmark ``codes`` (distinct, each visited)."""
        if self.kind == "bytemap":
            self.bits[codes] = 0
        elif self.kind == "bitmap":
            np.bitwise_and.at(self.bits, codes >> 3,
                              ~np.left_shift(1, codes & 7).astype(np.uint8))
        else:
            self.sorted = self.sorted[~np.isin(self.sorted, codes)]

    @property
    def nbytes(self) -> int:
        return int(self.bits.nbytes if self.bitmap else self.sorted.nbytes)


def first_stop(bad: I64, hits: I64 | None, stop_on_violation: bool) -> tuple[int, str | None]:
    """The first reaction of a chunk that ends the search, and why: the first satisfying
    the edge goal (``hits``, never one that leaves a range) or, with
    ``stop_on_violation``, the first that leaves a range (``bad``), whichever comes
    first; ``(len(bad), None)`` when none does."""
    erow = int(np.argmax(hits)) if hits is not None and hits.any() else None
    vrow = int(np.argmax(bad)) if stop_on_violation and bad.any() else None
    if vrow is not None and (erow is None or vrow < erow):
        return vrow, "violation"
    if erow is not None:
        return erow, "edge"
    return len(bad), None


def first_occurrences(codes: I64, bound: int) -> I64:
    """The positions of the first occurrence of each distinct value of ``codes`` (all
    in ``0..bound-1``), in increasing order: ``np.unique(codes, return_index=True)[1]``,
    sorted. When a value and a position fit in 63 bits together they are sorted as one
    int64 (a plain sort, several times faster than the stable argsort ``np.unique``
    needs for its positions)."""
    n = len(codes)
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    shift = max(n - 1, 1).bit_length()
    if max(bound - 1, 1).bit_length() + shift <= 63:
        packed = np.sort((codes << shift) | np.arange(n, dtype=np.int64))
        values = packed >> shift
        heads = np.empty(n, dtype=bool)
        heads[0] = True
        np.not_equal(values[1:], values[:-1], out=heads[1:])
        firsts = packed[heads] & ((1 << shift) - 1)
    else:
        _u, firsts = np.unique(codes, return_index=True)
    firsts.sort()
    return firsts


class _Expansion:
    """The reactions of a chunk of frontier states, in the per-state search's order."""

    def __init__(self, space: StateSpace, budget: Budget, signals: bool = False,
                 symbols: bool = False, cubes: bool = False):
        self.space = space
        self.budget = budget
        self.signals = signals or cubes  # also give each reaction's present signals
        self.symbols = symbols  # also count the input symbols each reaction covers
        self.weights: I64 | None = None  # those counts, for the last chunk
        self.cubes = cubes  # also keep each reaction's care, value and emitted bits
        self.cube: tuple[I64, I64, I64] | None = None  # those, for the last chunk
        self.order = space.order
        self.tables = [_Table(space, i, budget) for i in range(len(space.components))]
        # Care and value bits need tracking only when some member reads a signal that an
        # earlier member decided (a shared input, or an output fed forward).
        bits = space.bits
        decided = 0
        self.check: list[bool] = []
        for i in self.order:
            m = space.components[i].machine
            reads = sum(1 << bits[s] for s in m.inputs if s in bits)
            self.check.append(bool(reads & decided))
            decided |= reads | space.internal_masks[i]
        self.track = any(self.check) or self.signals or symbols
        self.bits_mask = space.input_mask
        self.shown = space.visible_mask

    def __call__(self, frontier: I64) -> tuple[I64, I64, I64 | None]:
        """(source position in ``frontier``, packed target or -1 for a range violation,
        and with ``signals`` the bits of the inputs decided and the visible outputs)."""
        n = len(frontier)
        src = np.arange(n, dtype=np.int64)
        packed = np.zeros(n, dtype=np.int64)
        broken: I64 | None = None  # which reactions leave a range (None: none so far)
        care = value = outputs = np.zeros(n, dtype=np.int64)
        for k, i in enumerate(self.order):
            t = self.tables[i]
            digits = (frontier[src] // t.mult) % t.size
            cnt = t.counts(digits)
            rows = int(cnt.sum())
            if rows > PULSE:  # a chunk's reactions multiply with every member that joins
                if not self.budget.room(TEMPORARIES * rows):
                    raise self.budget.stop("max-memory")
                self.space.pulse()  # time and memory (rows of many states)
            rep = np.repeat(np.arange(len(src), dtype=np.int64), cnt)
            # row of each reaction: its source's first row, plus its place among them
            first_row = t.offset[digits] - (np.cumsum(cnt) - cnt)
            e = first_row[rep] + np.arange(len(rep), dtype=np.int64)
            if self.track:
                c, v = t.care[e], t.value[e]
                ca, va = care[rep], value[rep]
                if self.check[k]:
                    ok = ((v ^ va) & c & ca) == 0
                    if not ok.all():
                        rep, e, c, v, ca, va = rep[ok], e[ok], c[ok], v[ok], ca[ok], va[ok]
                if self.signals:
                    outputs = outputs[rep] | t.emits[e]
                care = ca | c | t.imask
                value = va | v | t.outs[e]
            target = t.target[e]
            if t.violates:
                bad = target == VIOLATION
                packed = packed[rep] + np.where(bad, 0, target) * t.mult
                broken = bad if broken is None else broken[rep] | bad
            else:  # no reaction of this member leaves a range: skip the masking
                packed = packed[rep] + target * t.mult
                if broken is not None:
                    broken = broken[rep]
            src = src[rep]
        bits = (value & care & self.bits_mask) | (outputs & self.shown) if self.signals \
            else None
        if self.symbols:
            self.weights = _symbol_counts(self.space, care, value)
        if self.cubes:
            self.cube = (care, value, outputs)
        return src, packed if broken is None else np.where(broken, -1, packed), bits


def _symbol_counts(space: StateSpace, care: I64, value: I64) -> I64:
    """:meth:`StateSpace.symbol_count` of every cube at once."""
    free = space.input_mask & ~care
    out = np.left_shift(np.int64(1),
                        np.bitwise_count(free & ~space.grouped_mask).astype(np.int64))
    for g in space.exclusion.group_masks:
        if g & space.input_mask:
            out = out * np.where(value & care & g, 1,
                                 np.bitwise_count(free & g).astype(np.int64) + 1)
    return out


_MALLOC_TUNED = False


def tune_malloc() -> None:
    """Keep a chunk's temporaries (0.25 to 2 MiB each) in glibc's heap. By default its
    malloc maps an array above 128 KiB afresh from the system and unmaps it when freed,
    and trims the heap when 128 KiB are free at its top: every chunk's arrays then cost a
    page fault per 4 KiB, 0.1 s of lights 4 20's search on one core, and 0.3 s in a forked
    worker. An mmap threshold of 4 MiB and a trim threshold of 64 MiB keep them (a
    process holds at most 64 MiB more after a search). Once per process; nothing where
    the C library is not glibc."""
    global _MALLOC_TUNED
    if _MALLOC_TUNED:
        return
    _MALLOC_TUNED = True
    import ctypes
    import ctypes.util

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):  # pragma: no cover - not glibc
        return
    M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
    mallopt(M_MMAP_THRESHOLD, 4 << 20)
    mallopt(M_TRIM_THRESHOLD, 64 << 20)


@dataclass(slots=True)
class Chunk:
    """A chunk of frontier states expanded (:func:`expand_chunk`): what the search needs
    to store its new states and to count what it looked at, whoever expanded it.

    Reactions are numbered (their *rows*) in the per-state search's order; frontier
    states by their position in the chunk."""

    starts: I64  # the first row of each frontier state's reactions, then their number
    bad_rows: I64  # the rows of the reactions that leave a range, in order
    cut: int  # the row of the reaction that ends the search, else the number of reactions
    stop: str | None  # why that reaction does ("edge", "violation"); None: none does
    new: I64  # targets of the rows before ``cut``, not visited when expanded, each once
    new_src: I64  # (at its first occurrence) the position of its source,
    new_rows: I64  # and its row (only with edge goals, which count rows; else empty)
    goals: I64 | None  # the positions in ``new`` of states the state goal holds of
    weights: I64 | None = None  # the input symbols each reaction covers (count_symbols)

    @property
    def reactions(self) -> int:
        return int(self.starts[-1])

    def source(self, row: int) -> int:
        """The position of the source of reaction ``row``."""
        return int(np.searchsorted(self.starts, row, side="right")) - 1


def expand_chunk(expand: Callable[[I64], tuple[I64, I64, I64 | None]],
                 fresh: Callable[[I64], I64], frontier: I64, bound: int, *,
                 state_goal_array: Callable[[Any], Any] | None,
                 edge_goal_array: Callable[[Any, Any], Any] | None,
                 stop_on_violation: bool, symbols: bool = False) -> Chunk:
    """Expand ``frontier`` (packed codes among ``0..bound-1``) with ``expand`` (an
    :class:`_Expansion`, or a product's) and keep its successors that ``fresh`` (a mask
    of the codes not visited) says are new, each at its first occurrence: the per-state
    search's order; with ``symbols``, also the input symbols each reaction covers (the
    expansion's ``weights``). Whoever expands a chunk, the search merges it in order
    (:func:`continue_search`); a chunk expanded ahead, while earlier ones were not merged
    yet, may keep successors that those turn out to reach first, which the merge drops.

    Raises
    ------
    LimitReached
        When a limit is reached while the chunk's reactions are built.
    """
    all_src, targets, bits = expand(frontier)
    starts = np.zeros(len(frontier) + 1, dtype=np.int64)
    np.cumsum(np.bincount(all_src, minlength=len(frontier)), out=starts[1:])
    bad = targets < 0
    hits = np.asarray(edge_goal_array(frontier[all_src], bits)) & ~bad \
        if edge_goal_array is not None else None
    cut, stop = first_stop(bad, hits, stop_on_violation)
    rows = np.flatnonzero(~bad[:cut]) if stop is not None or bad.any() else None
    src, tg = (all_src, targets) if rows is None else (all_src[rows], targets[rows])
    at = np.flatnonzero(fresh(tg))
    at = at[first_occurrences(tg[at], bound)]  # in the per-state loop's order
    new, new_src = tg[at], src[at]
    new_rows = (at if rows is None else rows[at]) if edge_goal_array is not None \
        else np.zeros(0, dtype=np.int64)
    goals = np.flatnonzero(np.asarray(state_goal_array(new))) \
        if state_goal_array is not None and len(new) else None
    return Chunk(starts, np.flatnonzero(bad), cut, stop, new, new_src, new_rows, goals,
                 getattr(expand, "weights", None) if symbols else None)


class ChunkSource(Protocol):
    """Chunks expanded elsewhere (:mod:`.shared`'s worker processes) for
    :func:`continue_search` to merge."""

    def take(self, i: int, level_end: int, states: _Column,
             expand: Callable[[I64], tuple[I64, I64, I64 | None]]) -> tuple[int, Chunk]:
        """The chunk of frontier states that starts at state number ``i`` (of the
        level that ends at ``level_end``; ``states`` holds every state stored so far),
        and where it stops; valid until the next call. ``expand`` expands a chunk here."""


def continue_search(s: Search, budget: Budget, start: float, *, level_start: int,
                    level_end: int, depth: int, transitions: int,
                    state_goal: Callable[[int], bool] | None,
                    state_goal_array: Callable[[Any], Any] | None = None,
                    edge_goal: Callable[[int, Edge], bool] | None = None,
                    edge_goal_array: Callable[[Any, Any], Any] | None = None,
                    stop_on_violation: bool, size: int | None = None,
                    expansion: Callable[[I64], tuple[I64, I64, I64 | None]] | None = None,
                    source: ChunkSource | None = None, goals: Goals | None = None,
                    visited_bytes: I64 | None = None) -> Search:
    """Go on with search ``s`` (made per state so far) frontier by frontier, from the
    level that starts at state number ``level_start`` (every state before it expanded).
    The result is the search the per-state loop would have made.

    ``edge_goal_array(source codes, present signal bits)`` is ``edge_goal`` on every
    reaction of a chunk at once (never true of a reaction that leaves a range); with it,
    transitions are counted up to the reaction that stops the search, as the per-state
    loop counts them when it looks at reactions.

    The limits are tested after every chunk, and while a member's table is built; a
    chunk holds about :data:`EDGES` reactions (fewer frontier states when each has many
    reactions), so that one chunk's time and temporaries stay small, and its new states
    are stored only when the memory limit leaves room for them and the next chunk.

    Another graph than ``s.space``'s may be searched: ``expansion`` expands a chunk of
    its states (as :class:`_Expansion` does), whose codes lie in ``0..size-1``; what is
    found then carries no reaction (the caller knows its graph's). ``source`` gives the
    chunks, expanded ahead by worker processes (:mod:`.shared`), in the bytes
    ``visited_bytes`` they read the visited set from. ``goals`` decides each state goal
    met (:class:`.workers.Goals`: a goal it turns down is an ordinary state)."""
    from .limits import LimitReached, resident_memory
    from .search import Found

    tune_malloc()
    space = s.space
    bound = space.size if size is None else size
    states = _Column(s.states, np.int64)
    parent = _Column(s.parent, np.int64 if len(s.states) >= 1 << 31 else np.int32)
    visited = _Visited(bound, states.view(), budget, visited_bytes)
    count_symbols = s.symbol_transitions is not None
    expand = expansion if expansion is not None else _Expansion(
        space, budget, signals=edge_goal_array is not None, symbols=count_symbols)
    tables = getattr(expand, "tables", ())
    per_edge = edge_goal_array is not None
    s.states, s.parent, s.index = states, parent, _Index(states)
    s.engine = f"vector (numpy, {visited.kind} visited set)"
    max_states = budget.limits.max_states
    i = level_start
    chunk = CHUNK

    def memory() -> int:
        return int(visited.nbytes + states.nbytes + parent.nbytes
                   + sum(t.nbytes for t in tables))

    def finish(limit: str | None = None, complete: bool = False) -> Search:
        s.transitions, s.depth, s.limit, s.complete = transitions, depth, limit, complete
        if limit is not None:
            budget.reached = limit
        s.memory = memory()
        s.seconds = time.monotonic() - start
        s.resident = resident_memory()
        return s

    def found(kind: str, last: int, row: int) -> Found:
        """What ends the search at reaction ``row`` of state ``last`` (its source)."""
        if expansion is not None:  # the caller knows its graph's reactions
            return Found(last, None, kind)
        code = states[last]
        if kind == "violation":
            return Found(last, next(e for e in space.edges(code) if e.target is None),
                         kind)
        e = list(space.edges(code))[row]  # edges come in the order of the rows
        if edge_goal is not None and not edge_goal(code, e):
            raise AssertionError("internal error: edge goals disagree")
        return Found(last, e)

    while i < len(states):
        if i == level_end:
            depth += 1
            level_end = len(states)
        try:
            if source is not None:
                stop, c = source.take(i, level_end, states, expand)
            else:
                stop = min(level_end, i + chunk)
                c = expand_chunk(expand, visited.fresh, states.span(i, stop), bound,
                                 state_goal_array=state_goal_array,
                                 edge_goal_array=edge_goal_array,
                                 stop_on_violation=stop_on_violation,
                                 symbols=count_symbols)
                # the next chunk: about EDGES reactions, at this chunk's per state
                chunk = max(1, min(CHUNK, EDGES * (stop - i) // max(c.reactions, 1)))
        except LimitReached as stopped:
            return finish(stopped.limit)
        new, new_src, new_rows, hit = c.new, c.new_src, c.new_rows, c.goals
        if source is not None:  # expanded ahead: drop what earlier chunks stored since
            keep = visited.fresh(new)
            if not keep.all():
                new, new_src = new[keep], new_src[keep]
                new_rows = new_rows[keep] if per_edge else new_rows
                if hit is not None:
                    hit = (np.cumsum(keep) - 1)[hit[keep[hit]]]
        event: str | None = None
        last = stop - 1 - i  # the last position the per-state loop would expand
        at_row = c.reactions - 1  # the last reaction it would look at (per_edge)
        # the positions of the goals met, by the numpy form or else state by state
        met: Iterable[int] = ()
        if hit is not None and (state_goal is not None or goals is not None):
            met = hit.tolist()
        elif state_goal_array is None and state_goal is not None:
            met = (k for k, code in enumerate(new.tolist()) if state_goal(code))
        for k in met if goals is None or goals.looking else ():
            code = int(new[k])
            if hit is not None and state_goal is not None and not state_goal(code):
                raise AssertionError("internal error: state goals disagree")
            if goals is None or goals.accepts(code):
                new, new_src = new[:k + 1], new_src[:k + 1]
                event, last = "goal", int(new_src[k])
                at_row = int(new_rows[k]) if per_edge else at_row
                break
            if not goals.looking:
                break
        if event is None and c.stop is not None:
            event, last, at_row = c.stop, c.source(c.cut), c.cut
        if max_states is not None:
            # The per-state loop checks the limit after each state it expands; a goal
            # or a violation met while expanding that state comes first.
            need = max_states - len(states)
            j: int | None = None
            if need <= 0:  # already there: it stops after this state if more remain
                if i + 1 < len(states) + int(np.count_nonzero(new_src <= 0)):
                    j = 0
            elif need <= len(new):
                j = int(new_src[need - 1])
            if j is not None and (event is None or j < last):
                keep = new_src <= j
                new, new_src = new[keep], new_src[keep]
                event, last = "max-states", j
        looked = int(c.starts[last + 1])  # reactions of the states expanded
        if per_edge and event in ("goal", "edge", "violation"):
            looked = at_row + 1
        if event is None and budget.limits.max_memory is not None:
            # Stop before storing a chunk that would pass the limit, with the next
            # chunk's temporaries: what was explored so far (every state before ``i``
            # expanded) stays a consistent search.
            # (A sorted visited set is copied to merge the new codes in: both copies
            # are held for a moment.)
            grow = len(new) * (states.itemsize + parent.itemsize
                               + (0 if visited.bitmap else 16))
            if not visited.bitmap:
                grow += visited.nbytes
            if not budget.room(grow + TEMPORARIES * EDGES):
                return finish("max-memory")
        transitions += looked
        if count_symbols and c.weights is not None:
            s.symbol_transitions = (s.symbol_transitions or 0) + int(c.weights[:looked].sum())
        if event == "violation":
            s.violations += 1
        elif not stop_on_violation:
            s.violations += int(np.searchsorted(c.bad_rows, looked))
        visited.add(new)
        states.extend(new)
        parent.extend(new_src + i)
        if event == "goal":
            s.found = Found(len(states) - 1)
            depth += 1
            return finish()
        if event in ("violation", "edge"):
            s.found = found(event, last + i, at_row - int(c.starts[last]))
            return finish()
        if event == "max-states":
            return finish("max-states")
        i = stop
        if i < len(states) and budget.tick(len(states), depth) is not None:
            return finish(budget.reached)
    return finish(complete=True)

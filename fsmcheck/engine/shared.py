"""The partitioned search on one machine: worker processes expand chunks ahead, the
driver merges them in order.

The single search (:func:`.vector.continue_search`) expands the frontier a chunk at a
time, then *merges* the chunk: drops the successors visited before, numbers the new ones
and stores them. Expanding (the reactions, and each chunk's first occurrences) is most of
its time; the merge is a small part. Here ``parts - 1`` forked worker processes expand
chunks ahead while the driver, this process, runs the single search itself, taking its
chunks from a :class:`_Pipeline` (a :class:`.vector.ChunkSource`). The numbering, the
counterexamples, the limits and the counts are therefore the single search's, by
construction: the same code decides them.

- **Visited set.** A byte per possible state, in memory mapped before the workers are
  forked: the driver's merge writes it, the workers read it. A worker reads it as it is
  when it expands a chunk. A successor that an earlier chunk, not merged yet, reaches
  first is then kept, and the merge drops it (:func:`.vector.expand_chunk`).
- **Slots.** Each worker has :data:`SLOTS` slots of shared memory (the workers are
  forked when the first chunk for them is there: the first levels are the driver's).
  The driver writes a chunk's frontier into one and sends the slot's number. The worker
  writes the expanded chunk back into the same slot: its new states, their sources,
  rows and goals.
- **Chunks ahead.** The driver keeps every worker's slots full with chunks cut ahead of
  the merge: within the level being merged, or from the next level's states stored so
  far. While the chunk it must merge next is not back, it expands a later chunk itself
  (at most :data:`AHEAD` of them), else it waits for a worker.

No worker waits for a level to end: the next level's chunks are expanded while the last
ones of this level are merged. A limit a worker reaches in a chunk ends the search only
when the merge comes to that chunk; a chunk too large for its slot is expanded again by
the driver.

It needs a byte per possible state (:data:`.vector.BYTEMAP_STATES`); larger spaces take
the owner-based partitioned search (:mod:`.parallel`). Memory: the driver holds the
single search's 12 bytes per state and the visited bytes; each worker its members'
tables and its slots (:data:`SLOT_BYTES` each).
"""

from __future__ import annotations

import contextlib
import gc
import mmap
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from typing import Any

import numpy as np

from .limits import Budget, LimitReached, Limits, resident_memory
from .model import StateSpace
from .search import Found, Search
from .vector import (
    BYTEMAP_STATES,
    CHUNK,
    EDGES,
    I64,
    Chunk,
    _Column,
    _Expansion,
    _Visited,
    continue_search,
    expand_chunk,
)
from .workers import Goals, answer, messages, start, stop, tell, worker_memory

Summary = dict[str, Any]
SLOTS = 2  # chunks a worker holds at once: expanding one, the other waiting either way
AHEAD = 3  # chunks the driver expands itself ahead of the merge, at most
# A level smaller than 2 chunks per worker is cut into pieces of 1/(2 x workers) of it
# (at least PIECE states), so that every worker has a share; a chunk cut ahead from the
# next level, whose states are still being stored, takes at most 1/workers of those
# stored (at least PIECE), and waits for 1/SMALL of a chunk of them.
PIECE = 4096
SMALL = 16
CAPACITY = 2 * EDGES  # new states, goals or range violations a slot holds
# a slot: the frontier (CHUNK codes), where each state's reactions start (CHUNK + 1),
# and CAPACITY each of new states, their sources, rows, goals and violating rows
SLOT_BYTES = 8 * (2 * CHUNK + 1 + 5 * CAPACITY)


def takes(space: StateSpace) -> bool:
    """Whether the shared-memory search can take ``space`` (its visited set is a byte
    per possible state)."""
    return takes_size(space.size)


def takes_size(size: int) -> bool:
    """:func:`takes` of a graph of ``size`` possible states."""
    return size <= BYTEMAP_STATES


@dataclass(frozen=True, slots=True)
class _Task:
    space: StateSpace
    state_goal_array: Callable[[Any], Any] | None
    edge_goal_array: Callable[[Any, Any], Any] | None
    stop_on_violation: bool
    size: int  # possible states (codes 0..size-1)
    # what expands a chunk of states in a worker, made there with its budget (by
    # default the engine's numpy expansion of ``space``; a product's for LTL)
    expansion: Callable[[Budget], Any] | None = None
    max_memory: int | None = None  # each worker's share of --max-memory

    def expander(self, budget: Budget) -> Any:
        return self.expansion(budget) if self.expansion is not None else \
            _Expansion(self.space, budget, signals=self.edge_goal_array is not None)

    def expand(self, expand: Any, fresh: Callable[[I64], I64], frontier: I64) -> Chunk:
        return expand_chunk(expand, fresh, frontier, self.size,
                            state_goal_array=self.state_goal_array,
                            edge_goal_array=self.edge_goal_array,
                            stop_on_violation=self.stop_on_violation)


class _Slot:
    """The shared memory of one chunk: its frontier, written by the driver; then the
    chunk expanded, written by the worker (:class:`.vector.Chunk`, as arrays)."""

    def __init__(self) -> None:
        self.map = mmap.mmap(-1, SLOT_BYTES)
        words = np.frombuffer(self.map, dtype=np.int64)
        at = [0]

        def take(n: int) -> I64:
            view = words[at[0]:at[0] + n]
            at[0] += n
            return view

        self.frontier, self.starts = take(CHUNK), take(CHUNK + 1)
        self.new, self.new_src, self.new_rows, self.goals, self.bad_rows = (
            take(CAPACITY) for _ in range(5))

    def write(self, c: Chunk) -> Summary:
        """Write ``c`` here; what :meth:`read` needs, or ``{"overflow": True}`` when
        it does not fit."""
        parts = (c.new, c.new_rows, c.bad_rows, () if c.goals is None else c.goals)
        if max(len(x) for x in parts) > CAPACITY:
            return {"overflow": True}
        n, k = len(c.starts), len(c.new)
        self.starts[:n] = c.starts
        self.new[:k], self.new_src[:k] = c.new, c.new_src
        self.new_rows[:len(c.new_rows)] = c.new_rows
        self.bad_rows[:len(c.bad_rows)] = c.bad_rows
        if c.goals is not None:
            self.goals[:len(c.goals)] = c.goals
        return {"states": n - 1, "new": k, "rows": len(c.new_rows), "bad": len(c.bad_rows),
                "goals": None if c.goals is None else len(c.goals), "cut": c.cut,
                "stop": c.stop}

    def read(self, m: Summary) -> Chunk:
        """The chunk written here (views of this slot, valid until it is reused)."""
        k = m["new"]
        return Chunk(self.starts[:m["states"] + 1], self.bad_rows[:m["bad"]], m["cut"],
                     m["stop"], self.new[:k], self.new_src[:k], self.new_rows[:m["rows"]],
                     None if m["goals"] is None else self.goals[:m["goals"]])

    @staticmethod
    def traffic(m: Summary) -> int:
        """The bytes a chunk moved through its slot: frontier in, the chunk out."""
        return int(8 * (2 * m["states"] + 1 + 2 * m["new"] + m["rows"] + m["bad"]
                        + (m["goals"] or 0)))


def _serve(task: _Task, visited: I64, slots: list[_Slot], control: Connection) -> None:
    """A worker process: expand the chunks the driver puts in its slots."""
    gc.disable()  # numpy arrays make no cycles; the few objects a chunk makes are freed
    budget = Budget(Limits(max_memory=task.max_memory))
    expand = task.expander(budget)
    fresh = _Visited(task.size, np.zeros(0, dtype=np.int64), budget, visited).fresh

    for method, args in messages(control):
        try:
            if method == "chunk":
                k, n, seconds = args
                budget.restart(seconds)
                slot = slots[k]
                try:
                    with task.space.limited(budget):  # time and memory inside a chunk
                        summary = slot.write(task.expand(expand, fresh, slot.frontier[:n]))
                except LimitReached as stopped:
                    summary = {"limit": stopped.limit}
            else:  # "facts": what the expansion learnt, and what this worker holds
                tables = getattr(expand, "tables", ())
                summary = {"facts": dict(expand.facts()) if hasattr(expand, "facts") else {},
                           "memory": int(sum(t.nbytes for t in tables)) + SLOT_BYTES * SLOTS,
                           "resident": resident_memory()}
            control.send(("ok", summary))
        except Exception as err:
            control.send(("error", f"{type(err).__name__}: {err}"))


@dataclass(slots=True)
class _Ahead:
    """A chunk cut ahead of the merge: states ``lo..hi-1``, expanded by worker
    ``worker`` in slot ``slot`` (-1: by the driver), and once back, the chunk (None: not
    back yet), or the limit its expansion reached, or ``redo`` (it did not fit)."""

    lo: int
    hi: int
    worker: int = -1
    slot: int = -1
    chunk: Chunk | None = None
    limit: str | None = None
    redo: bool = False
    bytes: int = 0

    @property
    def back(self) -> bool:
        return self.chunk is not None or self.limit is not None or self.redo


@dataclass
class _Pipeline:
    """The driver's side (module docstring): a :class:`.vector.ChunkSource`."""

    task: _Task
    launch: Callable[[], list[Connection]]  # forks the workers, when first needed
    slots: list[list[_Slot]]
    visited: _Visited  # the driver's search's, in the bytes the workers read
    budget: Budget
    parts: int  # workers, this process among them
    ahead: deque[_Ahead] = field(default_factory=deque)
    control: list[Connection] = field(default_factory=list)  # to each worker
    sent: list[deque[_Ahead]] = field(default_factory=list)  # per worker, in order
    free: list[list[int]] = field(default_factory=list)  # per worker, its free slots
    cut_at: int = -1  # where the next chunk starts (-1: not started)
    # states per chunk (about EDGES reactions; CHUNK when the search starts)
    chunk: int = field(default_factory=lambda: CHUNK)
    held: _Ahead | None = None  # the chunk given last, whose slot the merge reads
    count: int = 0  # states stored when it was given (what progress reports)
    ends: list[int] = field(default_factory=list)  # where each level ends
    traffic: list[int] = field(default_factory=list)  # bytes through slots, per level

    def take(self, i: int, level_end: int, states: _Column,
             expand: Callable[[I64], Any]) -> tuple[int, Chunk]:
        if self.held is not None and self.held.slot >= 0:
            self.free[self.held.worker].append(self.held.slot)  # merged: free again
        self.held = None
        if not self.ends or level_end != self.ends[-1]:
            self.ends.append(level_end)
            self.traffic.append(0)
        if self.cut_at < 0:
            self.cut_at = i
        self.count = len(states)
        while True:
            self._feed(level_end, states)
            self._collect(block=False)
            head = self.ahead[0] if self.ahead else None
            if head is not None and head.back:
                self.ahead.popleft()
                if head.limit is not None:
                    raise self.budget.stop(head.limit)
                if head.redo:
                    head.chunk = self._here(expand, states, head.lo, head.hi)
                assert head.chunk is not None and head.lo == i
                self.held = head
                self.traffic[-1] += head.bytes
                return head.hi, head.chunk
            mine = sum(1 for a in self.ahead if a.worker < 0)
            if head is None or mine < AHEAD:
                cut = self._cut(level_end, len(states), whole=head is not None)
                if cut is not None:
                    a = _Ahead(*cut)
                    try:
                        a.chunk = self._here(expand, states, a.lo, a.hi)
                    except LimitReached as stopped:
                        if head is None:
                            raise
                        a.limit = stopped.limit
                    self.ahead.append(a)
                    continue
            self._collect(block=True)

    def _here(self, expand: Callable[[I64], Any], states: _Column, lo: int,
              hi: int) -> Chunk:
        """States ``lo..hi-1`` expanded by the driver."""
        c = self.task.expand(expand, self.visited.fresh, states.span(lo, hi))
        self._adapt(hi - lo, c.reactions)
        return c

    def _adapt(self, n: int, reactions: int) -> None:
        """The next chunk: about EDGES reactions, at this chunk's reactions per state."""
        self.chunk = max(1, min(CHUNK, EDGES * n // max(reactions, 1)))

    def _cut(self, level_end: int, count: int, whole: bool) -> tuple[int, int] | None:
        """The next chunk's states, within one level; with ``whole``, only a chunk of
        full size or the rest of the level being merged (else None). States past
        ``level_end`` all belong to the next level while this one is merged; of those
        stored so far a chunk takes at most a share for each worker (1/``parts``), so
        that the merge, at the start of a level, does not wait for one worker that
        took them all while the others had none."""
        a = self.cut_at
        if a >= count:
            return None
        n = least = self.chunk
        if a < level_end:  # a small level: in pieces enough for every worker
            lo = self.ends[-2] if len(self.ends) > 1 else 0
            n = least = min(n, max(PIECE, (level_end - lo) // (2 * self.parts)))
        else:  # the next level's states stored so far: a share for every worker
            n = min(n, max(PIECE, (count - a) // self.parts))
        b = min(a + n, count)
        if a < level_end:
            b = min(b, level_end)
        if whole and b - a < least // SMALL and not (a < level_end and b == level_end):
            return None
        self.cut_at = b
        return a, b

    def _feed(self, level_end: int, states: _Column) -> None:
        """Fill the workers' free slots with chunks cut ahead. The workers are forked
        when the first chunk for them is there: the first levels, too small to share,
        are the driver's, and the members' tables built for them are the workers' too.
        Nothing is sent while nothing is ahead: the driver expands that chunk itself."""
        if not self.ahead:
            return
        if not self.control:
            first = self._cut(level_end, len(states), whole=True)
            if first is None:
                return
            self.cut_at = first[0]
            self.control = self.launch()
            self.sent = [deque() for _ in self.control]
            self.free = [list(range(SLOTS - 1, -1, -1)) for _ in self.control]
        for w, free in enumerate(self.free):
            while free:
                cut = self._cut(level_end, len(states), whole=True)
                if cut is None:
                    return
                k = free.pop()
                lo, hi = cut
                self.slots[w][k].frontier[:hi - lo] = states.span(lo, hi)
                tell(self.control[w], ("chunk", (k, hi - lo, self.budget.remaining())))
                a = _Ahead(lo, hi, w, k)
                self.ahead.append(a)
                self.sent[w].append(a)

    def _collect(self, block: bool) -> None:
        """The chunks the workers have expanded (waiting for one with ``block``)."""
        busy = [self.control[w] for w, sent in enumerate(self.sent) if sent]
        if not busy:
            return
        for conn in wait(busy, timeout=None if block else 0):
            w = self.control.index(conn)  # type: ignore[arg-type]
            m = answer(conn)
            a = self.sent[w].popleft()
            if "limit" in m:
                a.limit = m["limit"]
            elif "overflow" in m:
                a.redo = True
            else:
                a.chunk = self.slots[w][a.slot].read(m)
                a.bytes = _Slot.traffic(m)
                self._adapt(a.hi - a.lo, a.chunk.reactions)
            if a.redo or a.limit is not None:  # its slot holds nothing to merge
                self.free[w].append(a.slot)
                a.slot = -1

    def drain(self) -> None:
        """Wait for every chunk still at a worker (before asking them anything else)."""
        for w, sent in enumerate(self.sent):
            while sent:
                answer(self.control[w])
                sent.popleft()

    def levels(self, count: int) -> list[dict[str, int]]:
        """Each level merged: its depth, states, new states and bytes through slots."""
        ends = [*self.ends, count]
        out = []
        for d in range(len(self.ends)):
            lo = ends[d - 1] if d else 0
            out.append({"depth": d, "frontier": ends[d] - lo, "new": ends[d + 1] - ends[d],
                        "bytes": self.traffic[d]})
        return out


def explore_shared(space: StateSpace, budget: Budget, *, parts: int,
                   state_goal: Callable[[int], bool] | None,
                   state_goal_array: Callable[[Any], Any] | None,
                   edge_goal: Callable[[int, Any], bool] | None,
                   edge_goal_array: Callable[[Any, Any], Any] | None,
                   stop_on_violation: bool, initial: list[int], goals: Goals,
                   size: int | None = None,
                   expansion: Callable[[Budget], Any] | None = None,
                   facts: list[Summary] | None = None,
                   paths: dict[int, list[int]] | None = None) -> Search:
    """:func:`.parallel.explore_partitioned` on this process and ``parts - 1`` worker
    processes sharing memory (module docstring); the space must be one :func:`takes`
    takes, and no initial state the goal (``explore_partitioned`` looks at those, and
    gives ``initial`` without repeats). The search returned holds only the path to what
    it found, as the owner partition's does; its progress is the single search's (the
    budget's ``progress``).

    Another graph than ``space``'s may be searched: ``expansion`` makes, in each process,
    what expands a chunk of its states (as :class:`.vector._Expansion` does: source
    positions, and targets, -1 for a reaction that leaves a range), from the codes
    ``initial`` among ``0..size-1``; what is found then carries no reaction (the caller
    knows its graph's). ``goals`` decides each state the goal test finds, in the order
    of the single search (:class:`.workers.Goals`). ``facts`` receives what each process's
    expansion learnt (its ``facts()``), at the end; for each code in ``paths``, the path
    to it is filled in at the end (the codes from an initial state; empty: not
    reached)."""
    from .parallel import _path_search

    started = time.monotonic()
    possible = space.size if size is None else size
    task = _Task(space, state_goal_array, edge_goal_array, stop_on_violation, possible,
                 expansion, worker_memory(budget, parts))
    visited_map = mmap.mmap(-1, max(possible, 1))
    visited = np.frombuffer(visited_map, dtype=np.uint8, count=possible)
    slots = [[_Slot() for _ in range(SLOTS)] for _ in range(parts - 1)]
    procs: list[Any] = []

    def launch() -> list[Connection]:
        control, forked = start(parts - 1, _serve,
                                lambda p, theirs: (task, visited, slots[p], theirs),
                                "fsmcheck-worker")
        procs.extend(forked)
        return control

    pipeline = _Pipeline(task, launch, slots,
                         _Visited(possible, np.zeros(0, dtype=np.int64), budget, visited),
                         budget, parts)
    # the driver's own expansion of another graph (else the search makes its own)
    expand = expansion(budget) if expansion is not None else None
    found_path: list[int] = []
    try:
        seed = Search(space, initial, [-1] * len(initial), {}, budget=budget)
        with space.limited(budget, lambda: pipeline.count):
            full = continue_search(seed, budget, started, level_start=0,
                                   level_end=len(initial), depth=0, transitions=0,
                                   state_goal=state_goal, state_goal_array=state_goal_array,
                                   edge_goal=edge_goal, edge_goal_array=edge_goal_array,
                                   stop_on_violation=stop_on_violation, size=possible,
                                   expansion=expand, source=pipeline, goals=goals,
                                   visited_bytes=visited)
        if full.found is not None:
            found_path = [full.states[n] for n in full.path(full.found.index)]
        wanted = {} if paths is None else paths
        for code in wanted:
            number = full.index.get(code)
            wanted[code] = [] if number is None else \
                [full.states[n] for n in full.path(number)]
        pipeline.drain()
        for conn in pipeline.control:
            tell(conn, ("facts", ()))
        theirs = [answer(conn) for conn in pipeline.control] or \
            [{"facts": {}, "memory": 0, "resident": 0}] * (parts - 1)  # never forked
    finally:
        with contextlib.suppress(RuntimeError, OSError):
            pipeline.drain()
        stop(pipeline.control, procs)
    mine = {"facts": {} if expand is None else dict(getattr(expand, "facts", dict)()),
            "memory": full.memory, "resident": resident_memory()}
    if facts is not None:
        facts.extend(x["facts"] for x in [mine, *theirs])
    s = _path_search(space, budget, found_path, full.count)
    s.transitions, s.depth, s.violations = full.transitions, full.depth, full.violations
    s.limit, s.complete = full.limit, full.complete
    if full.found is not None:
        s.found = Found(len(found_path) - 1, full.found.edge, full.found.reason)
    s.engine = f"partitioned ({parts} workers: this process and {parts - 1} worker " \
               f"process{'' if parts == 2 else 'es'}, shared memory, numpy)"
    s.memory = full.memory + sum(x["memory"] for x in theirs)
    s.resident = max(x["resident"] for x in [mine, *theirs])
    s.seconds = time.monotonic() - started
    levels = pipeline.levels(full.count)
    s.parallel = {"workers": parts, "exchange": "shared memory",
                  "bytes_exchanged": sum(x["bytes"] for x in levels),
                  "worker_memory": [x["memory"] for x in [mine, *theirs]],
                  "worker_resident_memory": [x["resident"] for x in [mine, *theirs]],
                  "levels": levels}
    return s

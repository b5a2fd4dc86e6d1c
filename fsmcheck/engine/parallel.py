"""Partitioned level-synchronous search: the breadth-first search on several workers.

This module partitions states by *owner*, for workers that share no memory (Dask, and
spaces too large for :mod:`.shared`); worker processes on one machine search spaces
whose visited set is a byte per possible state in shared memory instead
(:mod:`.shared`, chosen by :func:`explore_partitioned`), with the same result.

States are owned by a hash of their packed code (:func:`owners`): partition ``p`` holds
the visited states it owns and expands its part of each level's frontier, with the
engine's numpy expansion (:class:`.vector._Expansion`), and each reaction's target is
sent to its owner. A level is done when every owner has merged what it was sent, so the
search stays breadth first, and it finds the same states, the same number of reactions,
the same depth, the same first goal and the same shortest counterexample as
:func:`.search.explore` on one worker.

The tie-break that makes it so is the single search's own order. There, a level's new
states are numbered in the order they are first met: by the number of the state that
reaches them, then by the reaction's position among that state's reactions (the order of
:meth:`.model.StateSpace.edges`). Here every reaction carries that *key*,
``rank << POS_BITS | position``, where ``rank`` is its source's position in the level;
an owner keeps, for each target it has not seen, the smallest key that reaches it (its
parent is the source of that key), and the ranks of the next level are the positions of
the new states' keys in the sorted union of every owner's keys. That union is never
gathered in one place: the key space is cut into one range of source ranks per
partition, each range's keys are merged by one partition, and the ranges' sizes (one
number per partition, sent with the ranks) give every key its global rank.

A level takes these steps, each one a call on every partition (:class:`Partition`),
with one all-to-all exchange of numpy arrays after each of the first three:

1. ``expand``: the partition's frontier, in rank order; parcels of (target, key,
   source) to each owner; the first reaction that ends the search (an edge goal, a
   range violation) is reported, and nothing after it is sent.
2. ``merge``: an owner filters what it was sent by its visited set, keeps the smallest
   key per target (a range of keys at a time, marking them visited), reports its first
   new state satisfying the state goal, and sends each new state's key to the
   partition that ranks its share of the keys.
3. ``rank_count``: a share's keys ranked among themselves, the ranks sent back.
4. ``settle`` (``rank_set`` then ``commit`` under a state limit, which needs the driver
   to look at the ranks first): the level ranks (a share's rank plus the sizes of the
   shares before it), then the new states up to where the search stops are stored;
   they are the next frontier.

The driver sends a partition the steps of a level together (``settle`` with the next
level's ``expand`` and ``merge`` when nothing in the level stops the search), so that a
level is one round trip. A goal the driver turns down (``accept`` of
:func:`explore_partitioned`, for LTL's bad prefixes) is forgotten with the level's new
states (``again``), and the level is expanded again past it.

What an exchange is differs by where the partitions live: :class:`LocalExchange` (every
partition in this process, the bytes that would cross counted: the simulation the
benchmark's projection uses), :class:`ProcessExchange` (one forked worker process per
partition, parcels in shared mailboxes between the workers) and the Dask cluster of
:mod:`.dask_cluster` (one partition per Dask worker, parcels as task results moved
between workers). The driver (:func:`explore_partitioned`) sees only small summaries.

Limits: ``--max-states`` stops exactly where the single search stops; ``--timeout`` is
tested by the workers between chunks and by the driver between levels, ``--max-memory``
between levels, on the resident memory of the driver and of every worker together. A
level a limit interrupts is dropped: the statistics are those of the levels done.

Memory: an owner holds 16 bytes per state (its packed code and its parent's, for the
counterexample's path) and a visited set (a byte or a bit per possible state, or 8
bytes per state in a sorted array), and the level's parcels while it is exchanged.
"""

from __future__ import annotations

import contextlib
import gc
import mmap
import multiprocessing
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from typing import Any, Protocol

import numpy as np

from .limits import Budget, LimitReached, Limits, format_size, resident_memory
from .model import StateSpace
from .search import Found, Search
from .vector import (
    CHUNK,
    EDGES,
    I64,
    _Column,
    _Expansion,
    _Visited,
    first_occurrences,
    first_stop,
)
from .workers import Goals, answer, messages, start, stop, tell, worker_memory

POS_BITS = 20  # bits of a reaction's position among its source's reactions, in a key
POS_MASK = (1 << POS_BITS) - 1
HASH = 0x9E3779B97F4A7C15  # Fibonacci hashing: the owner of a packed code
NO_KEY = -1

Parcel = tuple[Any, ...]  # numpy arrays sent from one partition to another
Summary = dict[str, Any]


def owners(codes: I64, parts: int) -> I64:
    """The partition that owns each packed code (uint16): the high bits of the code times
    a large odd constant (24 bits, so that neighbouring codes spread out), scaled to
    ``0..parts-1`` by a multiplication (no division)."""
    if parts == 1:
        return np.zeros(len(codes), dtype=np.uint16)
    h = (codes.view(np.uint64) * np.uint64(HASH)) >> np.uint64(40)
    return ((h * np.uint64(parts)) >> np.uint64(24)).astype(np.uint16)


def owner(code: int, parts: int) -> int:
    """:func:`owners` of one code."""
    return ((((code * HASH) & 0xFFFF_FFFF_FFFF_FFFF) >> 40) * parts) >> 24


@dataclass(frozen=True, slots=True)
class Task:
    """What every partition knows of the search: the space, how many partitions there
    are, and the goals (as numpy tests on chunks, :mod:`.predicate`)."""

    space: StateSpace
    parts: int
    state_goal_array: Callable[[Any], Any] | None = None
    edge_goal_array: Callable[[Any, Any], Any] | None = None
    stop_on_violation: bool = True
    size: int = 0  # possible states (0: the space's packed states)
    # what expands a chunk of states in a partition, made there with its budget (by
    # default the engine's numpy expansion of ``space``; a product's for LTL)
    expansion: Callable[[Budget], Any] | None = None
    max_memory: int | None = None  # each partition's share of --max-memory

    @property
    def possible(self) -> int:
        return self.size or self.space.size


HASH_SIGNED = np.int64(HASH - (1 << 64))  # the same multiplier, as an int64


def _split(parts: int, codes: I64, *arrays: I64) -> list[Parcel]:
    """``arrays`` cut by the owner of ``codes``, each cut in its original order."""
    if parts == 1:
        return [tuple(arrays)]
    if parts == 2:  # the owner is the product's top bit, its sign as an int64
        second = (codes * HASH_SIGNED) < 0
        first = ~second
        return [tuple(a[first] for a in arrays), tuple(a[second] for a in arrays)]
    dest = owners(codes, parts)
    if parts <= 4:  # a few masks are faster than sorting by destination
        masks = [dest == q for q in range(parts)]
        return [tuple(a[m] for a in arrays) for m in masks]
    order = np.argsort(dest, kind="stable")  # uint16: a radix sort
    bounds = np.searchsorted(dest[order], np.arange(parts + 1, dtype=np.uint16))
    sorted_arrays = [a[order] for a in arrays]
    return [tuple(a[bounds[q]:bounds[q + 1]] for a in sorted_arrays) for q in range(parts)]


def _column(parcels: Sequence[Parcel], j: int) -> I64:
    """Array ``j`` of every parcel, one after the other (an empty parcel, ``()``, is
    what a partition that stopped sends)."""
    pieces = [p[j] for p in parcels if p]
    return np.concatenate(pieces) if pieces else np.zeros(0, dtype=np.int64)


def _nbytes(parcels: Sequence[Parcel], me: int) -> int:
    return sum(int(a.nbytes) for q, parcel in enumerate(parcels) if q != me for a in parcel)


class Partition:
    """One partition of a partitioned search: the states it owns and its part of the
    frontier. Each public method is one step of a level (module docstring); it returns a
    small summary for the driver and, for the steps that exchange, one parcel per
    partition (its own included)."""

    def __init__(self, task: Task, part: int):
        self.task, self.part, self.parts = task, part, task.parts
        # the memory limit holds in the worker too, while a chunk's reactions are built
        self.budget = Budget(Limits(max_memory=task.max_memory))
        space = task.space
        self.expansion = task.expansion(self.budget) if task.expansion is not None else \
            _Expansion(space, self.budget, signals=task.edge_goal_array is not None)
        empty = np.zeros(0, dtype=np.int64)
        self.visited = _Visited(task.possible, empty, self.budget)
        self.turned_down: I64 = empty  # goals the driver turned down
        self.looking = True  # whether goals are still looked for
        self.chunk = CHUNK  # states expanded at once (about EDGES reactions)
        self.codes = _Column([], np.int64)  # every state owned, in the order stored
        self.parents = _Column([], np.int64)  # its parent's packed code (-1: initial)
        self.frontier, self.ranks = empty, empty  # this level's, by rank
        self.counts = empty  # reactions of each frontier state expanded
        self.bad_keys = empty  # keys of the reactions that leave a range
        self.inbox: list[Parcel] = []
        self.pending = (empty, empty, empty)  # new states: codes, keys, parents (by key)
        self.pending_ranks = empty
        self.stored = 0  # the new states of the last level, in every partition
        self._lookup: tuple[I64, I64] | None = None

    def deliver(self, parcels: list[Parcel]) -> None:
        """What the other partitions sent this one in the last exchange (by sender)."""
        self.inbox = parcels

    # -- the steps of a level -----------------------------------------------------------

    def seed(self, initial: list[int]) -> tuple[Summary, None]:
        """The initial states (every partition gets them all, in order; it keeps its own,
        whose ranks are their positions)."""
        codes = np.array(initial, dtype=np.int64)
        mine = np.flatnonzero(owners(codes, self.parts) == self.part) \
            if len(codes) else np.zeros(0, dtype=np.int64)
        own = codes[mine]
        self.visited.add(own)
        self.codes.extend(own)
        self.parents.extend(np.full(len(own), -1, dtype=np.int64))
        self.frontier, self.ranks = own, mine.astype(np.int64)
        return self._memory(), None

    def expand(self, seconds: float | None) -> tuple[Summary, list[Parcel]]:
        """Expand this partition's frontier (``seconds`` left before the timeout)."""
        self.budget.restart(seconds)
        task = self.task
        frontier, ranks = self.frontier, self.ranks
        counts = np.zeros(len(frontier), dtype=np.int64)
        out_t: list[I64] = []
        out_k: list[I64] = []
        out_s: list[I64] = []
        bad_keys: list[I64] = []
        event: tuple[int, str] | None = None
        stopped = [()] * self.parts  # what a partition that stops sends
        i, chunk = 0, self.chunk  # carried over from level to level (see shared.py)
        try:
            while i < len(frontier) and event is None:
                if i and self.budget.tick() is not None:
                    return {"limit": self.budget.reached}, stopped
                block = frontier[i:i + chunk]
                with task.space.limited(self.budget):  # time and memory inside a chunk
                    src, targets, bits = self.expansion(block)
                chunk = self.chunk = max(1, min(CHUNK, EDGES * len(block) // max(len(src), 1)))
                n = np.bincount(src, minlength=len(block))
                counts[i:i + len(block)] = n
                if len(n) and int(n.max()) > POS_MASK + 1:
                    raise ValueError(f"a state with more than {POS_MASK + 1:,} reactions: "
                                     "too many for a partitioned search")
                # key = rank << POS_BITS | position among the source's reactions
                base = (ranks[i:i + len(block)] << POS_BITS) - (np.cumsum(n) - n)
                keys = base[src] + np.arange(len(src), dtype=np.int64)
                bad = targets < 0
                hits = np.asarray(task.edge_goal_array(block[src], bits)) & ~bad \
                    if task.edge_goal_array is not None else None
                cut, stop_kind = first_stop(bad, hits, task.stop_on_violation)
                if stop_kind is not None:
                    event = (int(keys[cut]), stop_kind)
                if bad.any():
                    bad_keys.append(keys[bad])
                    good = np.flatnonzero(~bad[:cut])
                    targets, keys, src = targets[good], keys[good], src[good]
                elif cut < len(src):
                    targets, keys, src = targets[:cut], keys[:cut], src[:cut]
                out_t.append(targets)
                out_k.append(keys)
                out_s.append(block[src])
                i += len(block)
        except LimitReached as stop:
            return {"limit": stop.limit}, stopped
        self.counts = counts
        self.bad_keys = np.concatenate(bad_keys) if bad_keys else np.zeros(0, np.int64)
        t, k, s = (np.concatenate(x) if len(x) != 1 else x[0]
                   for x in (out_t, out_k, out_s)) if out_t else (np.zeros(0, np.int64),) * 3
        parcels = _split(self.parts, t, t, k, s)
        return {"limit": None, "event": event, "sent": _nbytes(parcels, self.part),
                "reactions": len(t)}, parcels

    def merge(self, level: int | None) -> tuple[Summary, list[Parcel]]:
        """The new states among what this owner was sent: not visited, each with the
        smallest key that reaches it; the first one satisfying the state goal (by key:
        the driver compares it with the first reaction that ends the search, and
        :meth:`commit` keeps only the states before it). Their keys go to the
        partitions that rank them: partition ``r`` the keys whose sources' ranks are in
        its share of the ``level`` sources (None: the states the last level stored, as
        the ranks' exchange told every partition)."""
        if level is None:
            level = self.stored
        runs = [p for p in self.inbox if p and len(p[0])]  # each sender's, sorted by key
        self.inbox = []
        self.pending = self._new_states(runs)
        goal: int | None = None
        goal_code: int | None = None
        k = first_goal(self.task.state_goal_array, self.pending[0], self.turned_down,
                       self.looking)
        if k is not None:
            goal, goal_code = int(self.pending[1][k]), int(self.pending[0][k])
        keys = self.pending[1]
        bounds = [(level * r // self.parts) << POS_BITS for r in range(1, self.parts)]
        parcels: list[Parcel] = [(p,) for p in np.split(keys, np.searchsorted(keys, bounds))]
        return {"new": len(keys), "goal": goal, "goal_code": goal_code,
                "sent": _nbytes(parcels, self.part)}, parcels

    def again(self, rejected: list[int], goals: bool) -> tuple[Summary, None]:
        """Forget this level's new states (the driver turned down the goal that ended
        it, and the level is expanded again, past it): ``rejected`` goals are not goals,
        nor is any state once ``goals`` is False."""
        self.visited.remove(self.pending[0])
        empty = np.zeros(0, dtype=np.int64)
        self.pending, self.inbox = (empty, empty, empty), []
        self.turned_down = np.array(sorted(rejected), dtype=np.int64)
        self.looking = goals
        return {}, None

    def facts(self) -> tuple[Summary, None]:
        """What the expansion learnt of the states it expanded (a product's deadlocks)."""
        facts = getattr(self.expansion, "facts", None)
        return ({} if facts is None else dict(facts())), None

    def _new_states(self, runs: list[Parcel]) -> tuple[I64, I64, I64]:
        """The targets of ``runs`` (target, key, source; each run sorted by key) not
        visited before, each once with its smallest key and that key's source, by key;
        they are marked visited. (Were the level cut short, by a goal or a limit, the
        search ends with it: no later level looks at what is marked.)

        The runs are taken a range of keys at a time, about :data:`.vector.EDGES`
        reactions, so that each range's sort stays in a core's cache, as the single
        search's chunks do."""
        empty = np.zeros(0, dtype=np.int64)
        if not runs:
            return empty, empty, empty
        longest = max(runs, key=lambda r: len(r[0]))[1]
        pieces = max(1, sum(len(r[0]) for r in runs) // EDGES)
        bounds = longest[np.linspace(0, len(longest), pieces, endpoint=False,
                                     dtype=np.int64)[1:]].tolist()
        cuts = [np.searchsorted(r[1], bounds).tolist() for r in runs]
        out: tuple[list[I64], list[I64], list[I64]] = ([], [], [])
        size, visited = self.task.possible, self.visited
        for c in range(len(bounds) + 1):
            parts = []
            for r, cut in zip(runs, cuts, strict=True):
                lo = cut[c - 1] if c else 0
                hi = cut[c] if c < len(cut) else len(r[0])
                if hi > lo:
                    parts.append((r[0][lo:hi], r[1][lo:hi], r[2][lo:hi]))
            if not parts:
                continue
            t, k, s = (np.concatenate([x[j] for x in parts]) if len(parts) > 1
                       else parts[0][j] for j in range(3))
            at = np.flatnonzero(visited.fresh(t))
            if len(parts) > 1:  # the senders' sorted runs, merged
                at = at[np.argsort(k[at], kind="stable")]
            first = at[first_occurrences(t[at], size)]  # smallest keys
            new = t[first]
            visited.add(new)
            out[0].append(new)
            out[1].append(k[first])
            out[2].append(s[first])
        t, k, s = (np.concatenate(x) if x else empty for x in out)
        return t, k, s

    def rank_count(self) -> tuple[Summary, list[Parcel]]:
        """Rank the keys of this partition's share (each sender's already sorted) among
        themselves, and send each sender the ranks of its keys, with the share's size
        (from which every partition knows the shares' offsets)."""
        pieces = [p[0] if p else np.zeros(0, np.int64) for p in self.inbox]
        self.inbox = []
        merged = np.concatenate(pieces) if pieces else np.zeros(0, np.int64)
        ranks = np.empty(len(merged), dtype=np.int64)
        ranks[np.argsort(merged, kind="stable")] = np.arange(len(merged), dtype=np.int64)
        sizes = np.cumsum([len(p) for p in pieces])[:-1]
        size = np.array([len(merged)], dtype=np.int64)
        parcels: list[Parcel] = [(p, size) for p in np.split(ranks, sizes)]
        return {"count": len(merged), "sent": _nbytes(parcels, self.part)}, parcels

    def rank_set(self, wanted: int | None) -> tuple[Summary, None]:
        """The level ranks of this owner's new states: their ranks in each share, plus
        the share's offset (the sizes of the shares before it); the key of the new
        state of rank ``wanted`` when this owner has it."""
        sizes = [int(p[1][0]) for p in self.inbox]
        offsets = np.cumsum([0, *sizes[:-1]])
        self.stored = sum(sizes)  # (when nothing cuts the level: see merge)
        self.pending_ranks = _column(
            [(p[0] + offset,) for p, offset in zip(self.inbox, offsets, strict=True)], 0)
        self.inbox = []
        key: int | None = None
        if wanted is not None:
            k = int(np.searchsorted(self.pending_ranks, wanted))
            if k < len(self.pending_ranks) and int(self.pending_ranks[k]) == wanted:
                key = int(self.pending[1][k])
        first = int(np.searchsorted(self.pending[1], 1 << POS_BITS))
        return {"key": key, "from_first": first}, None

    def commit(self, below: int | None, looked: int | None,
               find: tuple[int | None, int | None] | None = None) -> tuple[Summary, None]:
        """Store the new states with keys below ``below`` (all: None) as the next
        frontier; count the reactions with keys up to ``looked`` (all: None) and those
        of them that leave a range. With ``find``, the code where the counterexample's
        path ends (:meth:`code_of`) when this partition has it."""
        code = None if find is None else self.code_of(*find)[0]["code"]
        codes, keys, parents = self.pending
        ranks = self.pending_ranks
        if below is not None:
            n = int(np.searchsorted(keys, below))
            codes, parents, ranks = codes[:n], parents[:n], ranks[:n]
        self.codes.extend(codes)  # (merge marked them visited)
        self.parents.extend(parents)
        self._lookup = None
        transitions = int(self.counts.sum())
        violations = len(self.bad_keys)
        if looked is not None:
            r, pos = looked >> POS_BITS, looked & POS_MASK
            at = int(np.searchsorted(self.ranks, r))
            transitions = int(self.counts[:at].sum())
            if at < len(self.ranks) and int(self.ranks[at]) == r:
                transitions += min(int(self.counts[at]), pos + 1)
            violations = int(np.count_nonzero(self.bad_keys <= looked))
        self.frontier, self.ranks = codes, ranks
        empty = np.zeros(0, dtype=np.int64)
        self.pending, self.pending_ranks, self.counts = (empty, empty, empty), empty, empty
        return {"states": len(codes), "transitions": transitions, "violations": violations,
                "code": code, **self._memory()}, None

    def settle(self, below: int | None, looked: int | None,
               find: tuple[int | None, int | None] | None) -> tuple[Summary, None]:
        """:meth:`rank_set` then :meth:`commit`, in one step (when no state limit needs
        the driver to look at the ranks first)."""
        self.rank_set(None)
        return self.commit(below, looked, find)

    # -- the counterexample's path ------------------------------------------------------

    def code_of(self, key: int | None, rank: int | None) -> tuple[Summary, None]:
        """The packed code of the new state first reached by ``key`` (a goal), or of the
        frontier state of ``rank``, before :meth:`commit`; None when another partition
        has it."""
        keys, codes = (self.pending[1], self.pending[0]) if key is not None \
            else (self.ranks, self.frontier)
        want = key if key is not None else rank
        assert want is not None
        k = int(np.searchsorted(keys, want))
        found = int(codes[k]) if k < len(keys) and int(keys[k]) == want else None
        return {"code": found}, None

    def parent_of(self, code: int) -> tuple[Summary, None]:
        """The parent's packed code of a stored state of this partition (-1: initial)."""
        if self._lookup is None:
            codes = self.codes.view()
            order = np.argsort(codes, kind="stable")
            self._lookup = (codes[order], order)
        sorted_codes, order = self._lookup
        k = int(np.searchsorted(sorted_codes, code))
        if k == len(sorted_codes) or int(sorted_codes[k]) != code:
            raise AssertionError(f"internal error: state {code} is not stored here")
        return {"parent": self.parents[int(order[k])]}, None

    def _memory(self) -> Summary:
        held = self.visited.nbytes + self.codes.nbytes + self.parents.nbytes \
            + sum(t.nbytes for t in getattr(self.expansion, "tables", ()))
        return {"memory": held, "resident": resident_memory()}


# -- exchanges: where the partitions live -------------------------------------------------

EXCHANGING = frozenset({"expand", "merge", "rank_count"})  # the steps that post parcels

Step = tuple[str, tuple[Any, ...]]  # a method of Partition and its arguments


class Exchange(Protocol):
    """The partitions of one search and the all-to-all exchange between them."""

    parts: int
    kind: str  # "simulated", "processes" or "dask"

    def run(self, steps: Sequence[Step]) -> list[list[Summary]]:
        """Run ``steps`` in order on every partition (the same arguments for each); the
        parcels a step posts are delivered before the next step. The summaries of each
        step, by partition."""
        ...

    def call_one(self, part: int, method: str, *args: Any) -> Summary:
        """Run ``method`` on one partition (a step that posts nothing)."""
        ...

    def close(self) -> None: ...


class LocalExchange:
    """Every partition in this process, one after the other: the exchange is a hand-over
    of arrays, and the bytes that would cross between machines are counted by the
    steps' summaries. The simulation of a cluster (``benchmarks/bench_parallel.py``)."""

    kind = "simulated"

    def __init__(self, task: Task):
        self.parts = task.parts
        self.partitions = [Partition(task, p) for p in range(task.parts)]

    def run(self, steps: Sequence[Step]) -> list[list[Summary]]:
        out: list[list[Summary]] = []
        for method, args in steps:
            done = [getattr(part, method)(*args) for part in self.partitions]
            if method in EXCHANGING:
                for q, part in enumerate(self.partitions):
                    part.deliver([parcels[q] for _s, parcels in done])
            out.append([summary for summary, _p in done])
        return out

    def call_one(self, part: int, method: str, *args: Any) -> Summary:
        summary: Summary = getattr(self.partitions[part], method)(*args)[0]
        return summary

    def close(self) -> None:
        self.partitions = []


MAILBOX = 256 << 20  # bytes of shared memory from one worker to another, at most
MAILBOXES = 4 << 30  # bytes of address space for every mailbox together, at most


class ProcessExchange:
    """One worker process per partition, forked (they inherit the space: nothing is
    pickled but commands and summaries). The driver sends each worker the steps of a
    level in one message through a pipe; the workers exchange parcels directly: each
    writes its parcel for another into a shared memory mailbox (mapped before the fork:
    two per pair of workers, used in turn, so that a worker may write the next parcel
    while its peer still reads the last) and says so through a pipe between the two;
    the peer reads the parcel where it lies. A parcel larger than a mailbox goes
    through the pipe itself (sent from a thread while the worker receives)."""

    kind = "processes"

    def __init__(self, task: Task):
        self.parts = parts = task.parts
        ctx = multiprocessing.get_context("fork")
        ends: list[list[Connection | None]] = [[None] * parts for _ in range(parts)]
        for p in range(parts):
            for q in range(p + 1, parts):
                ends[p][q], ends[q][p] = ctx.Pipe(duplex=True)
        size = max(1 << 20, min(MAILBOX, MAILBOXES // max(2 * parts * (parts - 1), 1)))
        # boxes[p][q]: from p to q, two halves used in turn (mapped only where touched)
        boxes = [[mmap.mmap(-1, 2 * size) if p != q else None for q in range(parts)]
                 for p in range(parts)]
        self.control, self.workers = start(
            parts, _serve, lambda p, theirs: (task, p, theirs, ends[p], boxes, size),
            "fsmcheck-partition")
        for row in ends:
            for conn in row:
                if conn is not None:
                    conn.close()  # the workers hold their own ends
        for row_ in boxes:
            for b in row_:
                if b is not None:
                    b.close()  # and their own mappings

    def run(self, steps: Sequence[Step]) -> list[list[Summary]]:
        for conn in self.control:
            tell(conn, list(steps))
        answers = [self._answer(conn) for conn in self.control]
        return [[answer[k] for answer in answers] for k in range(len(steps))]

    def call_one(self, part: int, method: str, *args: Any) -> Summary:
        tell(self.control[part], [(method, args)])
        return self._answer(self.control[part])[0]

    @staticmethod
    def _answer(conn: Connection) -> list[Summary]:
        summaries: list[Summary] = answer(conn)
        return summaries

    def close(self) -> None:
        stop(self.control, self.workers)
        self.control, self.workers = [], []


Mailboxes = list[list[mmap.mmap | None]]


def _serve(task: Task, part: int, control: Connection, peers: list[Connection | None],
           boxes: Mailboxes, size: int) -> None:
    """A worker process: the steps the driver asks for, on partition ``part``."""
    gc.disable()  # numpy arrays make no cycles; the few objects a step makes are freed
    partition = Partition(task, part)
    mail = _Mail(part, peers, boxes, size)
    for message in messages(control):
        summaries: list[Summary] = []
        failed: str | None = None
        for method, args in message:
            parcels: list[Parcel] | None = None
            if failed is None:
                try:
                    summary, parcels = getattr(partition, method)(*args)
                    summaries.append(summary)
                except Exception as err:  # reported by the driver, after the exchanges
                    failed = f"{type(err).__name__}: {err}"
            if method in EXCHANGING:  # always, so that no peer waits for this one
                partition.deliver(mail.swap(parcels or [()] * task.parts))
        control.send(("ok", summaries) if failed is None else ("error", failed))


class _Mail:
    """A worker's side of the exchange: its mailboxes and the pipes to its peers."""

    def __init__(self, me: int, peers: list[Connection | None], boxes: Mailboxes, size: int):
        self.me, self.peers, self.boxes, self.size = me, peers, boxes, size
        self.turn = 0  # which half of each mailbox this exchange uses

    def swap(self, parcels: list[Parcel]) -> list[Parcel]:
        """Send ``parcels[q]`` to every peer ``q`` and receive theirs (in the order of the
        partitions). What is received lies in the sender's mailbox until the exchange
        after next, which the driver starts only when every worker has finished the step
        that reads it."""
        me, size = self.me, self.size
        base = self.turn * size
        self.turn ^= 1
        large = []
        for q, conn in enumerate(self.peers):
            if conn is None:
                continue
            parcel = parcels[q]
            if sum(a.nbytes for a in parcel) > size:
                large.append(q)
                continue
            box = self.boxes[me][q]
            assert box is not None
            header, at = [], base
            for a in parcel:
                np.frombuffer(box, dtype=a.dtype, count=len(a), offset=at)[:] = a
                header.append((a.dtype.str, len(a), at))
                at += a.nbytes
            conn.send(("box", header))
        sender = None
        if large:  # through the pipes, from a thread: the peer may be sending too
            def send() -> None:
                for q in large:
                    conn = self.peers[q]
                    assert conn is not None
                    conn.send(("pipe", parcels[q]))

            sender = threading.Thread(target=send, daemon=True)
            sender.start()
        got = [parcels[q] if conn is None else self._receive(q, conn)
               for q, conn in enumerate(self.peers)]
        if sender is not None:
            sender.join()
        return got

    def _receive(self, q: int, conn: Connection) -> Parcel:
        how, what = conn.recv()
        if how == "pipe":
            parcel: Parcel = what
            return parcel
        box = self.boxes[q][self.me]
        assert box is not None
        return tuple(np.frombuffer(box, dtype=dtype, count=n, offset=at)
                     for dtype, n, at in what)


def open_exchange(task: Task, where: Any = "processes") -> Exchange:
    """The partitions of ``task``: ``"simulated"`` (this process), ``"processes"``
    (forked workers) or an open Dask cluster (:class:`.dask_cluster.DaskCluster`)."""
    if where == "simulated":
        return LocalExchange(task)
    if where == "processes":
        return ProcessExchange(task)
    from .dask_cluster import DaskExchange

    exchange: Exchange = DaskExchange(task, where)  # a DaskCluster
    return exchange


@dataclass(slots=True)
class _Run:
    """The driver's account of a partitioned search while it runs."""

    space: StateSpace
    budget: Budget
    exchange: Exchange
    start: float
    report: Callable[[str], None] | None
    count: int = 0
    depth: int = 0
    transitions: int = 0
    violations: int = 0
    levels: list[dict[str, int]] = field(default_factory=list)
    memory: list[int] = field(default_factory=list)  # bytes each partition holds
    resident: list[int] = field(default_factory=list)  # each worker's resident memory
    peak: int = 0  # the largest resident memory of driver and workers together
    custom: bool = False  # another graph than the space's: found states carry no reaction
    goals: Goals = field(default_factory=Goals)  # what the driver made of the goals

    def account(self, summaries: list[Summary]) -> None:
        self.memory = [x["memory"] for x in summaries]
        self.resident = [x["resident"] for x in summaries]
        own = resident_memory()
        total = own if self.exchange.kind == "simulated" else own + sum(self.resident)
        self.peak = max(self.peak, total)

    def progress(self) -> None:
        if self.report is None or time.monotonic() < self.budget.next_report:
            return
        seconds = time.monotonic() - self.start
        rate = self.count / seconds if seconds > 0 else 0.0
        last = self.levels[-1]["bytes"] if self.levels else 0
        memory = ", ".join(format_size(m) for m in self.memory)
        where = describe_workers(self.exchange.parts, self.exchange.kind)
        self.report(f"exploring: {self.count:,} states, depth {self.depth}, {rate:,.0f} "
                    f"states/s on {where}; level {self.depth} exchanged "
                    f"{format_size(last)}; memory per worker {memory}")
        self.budget.next_report = time.monotonic() + self.budget.limits.progress_every

    def statistics(self) -> dict[str, Any]:
        return {"workers": self.exchange.parts, "exchange": self.exchange.kind,
                "bytes_exchanged": sum(x["bytes"] for x in self.levels),
                "worker_memory": self.memory, "worker_resident_memory": self.resident,
                "levels": self.levels}


def explore_partitioned(space: StateSpace, limits: Limits | Budget | None = None, *,
                        parts: int, where: str | Any = "processes",
                        state_goal: Callable[[int], bool] | None = None,
                        state_goal_array: Callable[[Any], Any] | None = None,
                        edge_goal: Callable[[int, Any], bool] | None = None,
                        edge_goal_array: Callable[[Any, Any], Any] | None = None,
                        stop_on_violation: bool = True,
                        report: Callable[[str], None] | None = None,
                        shared: bool | None = None,
                        initial: list[int] | None = None, size: int | None = None,
                        expansion: Callable[[Budget], Any] | None = None,
                        accept: Callable[[int], bool | None] | None = None,
                        facts: list[Summary] | None = None,
                        paths: dict[int, list[int]] | None = None) -> Search:
    """:func:`.search.explore` on ``parts`` partitions (module docstring): the same
    count, transitions, depth, violations, limit and found goal; ``states`` and
    ``parent`` hold only the path to what was found (what a counterexample needs), and
    :attr:`.search.Search.parallel` what each worker held and exchanged.

    A state goal needs its numpy form (``state_goal_array``), an edge goal too
    (``edge_goal_array``); ``space`` must be one the numpy expansion takes
    (:func:`.search.expansion_of`). ``where``: see :func:`open_exchange`; on worker
    processes, a space whose visited set is a byte per possible state is searched in
    shared memory (:mod:`.shared`) unless ``shared`` is False.

    Another graph than ``space``'s may be searched (``initial``, ``size``,
    ``expansion``), goals may be turned down (``accept``), and the workers' ``facts``
    and ``paths`` to given codes gathered at the end: as
    :func:`.shared.explore_shared` describes them."""
    if (state_goal is not None and state_goal_array is None) \
            or (edge_goal is not None and edge_goal_array is None):
        raise ValueError("a partitioned search needs the goals' numpy forms")
    from .search import _vector_reason

    reason = None if expansion is not None else _vector_reason(space)
    if reason is not None:
        raise ValueError(f"a partitioned search needs the numpy expansion, not {reason}")
    from .limits import as_budget
    from .shared import explore_shared, takes_size
    from .vector import tune_malloc

    tune_malloc()  # before the workers are forked: theirs too
    budget = as_budget(limits or Limits())
    possible = space.size if size is None else size
    start = time.monotonic()
    initial = list(dict.fromkeys(space.initial() if initial is None else initial))
    goals = Goals(accept)
    k = goals.first_of(initial, state_goal)
    if k is not None:  # found before any worker starts
        s = _path_search(space, budget, [initial[k]], k + 1)
        s.found = Found(0)
        s.seconds, s.resident = time.monotonic() - start, resident_memory()
        return s
    if where == "processes" and parts > 1 and shared is not False and takes_size(possible):
        return explore_shared(space, budget, parts=parts, state_goal=state_goal,
                              state_goal_array=state_goal_array, edge_goal=edge_goal,
                              edge_goal_array=edge_goal_array,
                              stop_on_violation=stop_on_violation, initial=initial,
                              goals=goals, size=size, expansion=expansion, facts=facts,
                              paths=paths)
    task = Task(space, parts, state_goal_array, edge_goal_array, stop_on_violation,
                possible, expansion,
                worker_memory(budget, parts) if where == "processes" else None)
    exchange = open_exchange(task, where)
    try:
        run = _Run(space, budget, exchange, start, report, custom=expansion is not None,
                   goals=goals)
        if goals.changed:
            exchange.run([("again", goals.turned_down)])
        return _search(run, initial, state_goal, edge_goal, stop_on_violation,
                       edge_goal_array is not None)
    finally:
        with contextlib.suppress(RuntimeError):
            if facts is not None:
                facts.extend(exchange.run([("facts", ())])[0])
            for code in paths or {}:
                assert paths is not None
                try:
                    paths[code] = [code] if code in initial else _path(exchange, code)
                except AssertionError:  # not stored: not reached
                    paths[code] = []
        exchange.close()


def _search(run: _Run, initial: list[int], state_goal: Callable[[int], bool] | None,
            edge_goal: Callable[[int, Any], bool] | None, stop_on_violation: bool,
            per_edge: bool) -> Search:
    ex, budget, space = run.exchange, run.budget, run.space
    (seeded,) = ex.run([("seed", (initial,))])
    run.account(seeded)
    run.count = level = len(initial)
    max_states = budget.limits.max_states
    # Without a state limit (whose cut needs the ranks) or a memory limit (tested between
    # levels), a level's settling and the next level's expansion go in one message: one
    # round trip from the driver per level.
    chained = max_states is None and budget.limits.max_memory is None
    expanded, merged = ex.run([("expand", (budget.remaining(),)), ("merge", (level,))])
    while True:
        limit = next((x["limit"] for x in expanded if x["limit"] is not None), None)
        if limit is not None:
            return _finish(run, [], limit)
        sent = sum(x["sent"] for x in expanded) + sum(x["sent"] for x in merged)
        events = [x["event"] for x in expanded if x["event"] is not None]
        first: tuple[int, str] | None = min(events) if events else None
        goals = [x["goal"] for x in merged if x["goal"] is not None]
        goal = min(goals) if goals else None
        new = sum(x["new"] for x in merged)  # (past a goal too: the ranks before it agree)
        need = None if max_states is None else max_states - run.count
        # Where the single search stops in this level, and what it has looked at then:
        # at the first new state satisfying the state goal, unless a reaction that ends
        # the search (an edge goal, a range violation) comes before it.
        kind: str | None = None
        key = below = looked = None
        if goal is not None and (first is None or goal < first[0]) and not \
                run.goals.accepts(next(x["goal_code"] for x in merged if x["goal"] == goal)):
            _again, expanded, merged = ex.run([  # this level again, past the goal
                ("again", run.goals.turned_down), ("expand", (budget.remaining(),)),
                ("merge", (level,))])
            continue
        if goal is not None and (first is None or goal < first[0]):
            kind, key = "goal", goal
            below, looked = goal + 1, goal if per_edge else goal | POS_MASK
        elif first is not None:
            key, kind = first
            below = key
            looked = key if per_edge or kind == "edge" else key | POS_MASK
        following = kind is None and chained
        if need is None:
            steps: list[Step] = [("rank_count", ()), ("settle", (below, looked, _find(kind, key)))]
            if following:
                steps += [("expand", (budget.remaining(),)), ("merge", (None,))]
            done = ex.run(steps)
            counted, committed = done[0], done[1]
            if following:
                expanded, merged = done[2], done[3]
        else:
            wanted = need - 1 if 0 < need <= new else None
            counted, ranked = ex.run([("rank_count", ()), ("rank_set", (wanted,))])
            j: int | None = None
            if need <= 0:  # already there: it stops after the level's first state...
                if level + sum(x["from_first"] for x in ranked) > 1:  # ...if more remain
                    j = 0
            elif wanted is not None:
                j = next(x["key"] for x in ranked if x["key"] is not None) >> POS_BITS
            if j is not None and (key is None or j < key >> POS_BITS):
                kind, below, looked = "max-states", (j + 1) << POS_BITS, \
                    (j << POS_BITS) | POS_MASK
            (committed,) = ex.run([("commit", (below, looked, _find(kind, key)))])
        sent += sum(x["sent"] for x in counted)
        where = next((x["code"] for x in committed if x["code"] is not None), None)
        run.account(committed)
        stored = sum(x["states"] for x in committed)
        run.count += stored
        run.transitions += sum(x["transitions"] for x in committed)
        if kind == "violation":
            run.violations += 1
        elif not stop_on_violation:
            run.violations += sum(x["violations"] for x in committed)
        run.levels.append({"depth": run.depth, "frontier": level, "new": stored,
                           "bytes": sent})
        if where is not None:
            assert key is not None
            path = _path(ex, where)
            if kind == "goal":
                run.depth += 1
                if state_goal is not None and not state_goal(where):
                    raise AssertionError("internal error: state goals disagree")
                return _finish(run, path, None, Found(len(path) - 1))
            if run.custom:  # the caller knows the reactions of its graph
                assert kind is not None
                return _finish(run, path, None, Found(len(path) - 1, None, kind))
            if kind == "edge":
                e = list(space.edges(where))[key & POS_MASK]
                if edge_goal is not None and not edge_goal(where, e):
                    raise AssertionError("internal error: edge goals disagree")
                return _finish(run, path, None, Found(len(path) - 1, e))
            e = next(e for e in space.edges(where) if e.target is None)
            return _finish(run, path, None, Found(len(path) - 1, e, "violation"))
        if kind == "max-states":
            return _finish(run, [], "max-states")
        if stored == 0:
            return _finish(run, [], None)
        run.depth += 1
        level = stored
        run.progress()
        if budget.tick(run.count, run.depth) is not None:
            return _finish(run, [], budget.reached)
        if budget.limits.max_memory is not None and run.peak > budget.limits.max_memory:
            return _finish(run, [], "max-memory")
        if not following:
            expanded, merged = ex.run([("expand", (budget.remaining(),)),
                                       ("merge", (level,))])


def describe_workers(parts: int, kind: str) -> str:
    """``2 worker processes``, ``4 simulated partitions``, ``16 Dask workers``."""
    noun = {"simulated": "simulated partition", "processes": "worker process",
            "dask": "Dask worker"}[kind]
    return f"{parts} {noun}{'' if parts == 1 else ('es' if noun.endswith('s') else 's')}"


def first_goal(test: Callable[[Any], Any] | None, codes: I64, turned_down: I64,
               looking: bool = True) -> int | None:
    """The position of the first of ``codes`` that satisfies the goal ``test`` (its
    numpy form) and is not among the goals ``turned_down`` (a partitioned search's
    driver turned them down); None when none does, or when goals are not ``looking``."""
    if test is None or not looking or not len(codes):
        return None
    hit = np.asarray(test(codes))
    if len(turned_down):
        hit = hit & ~np.isin(codes, turned_down)
    at = np.flatnonzero(hit)
    return int(at[0]) if at.size else None


def _find(kind: str | None, key: int | None) -> tuple[int | None, int | None] | None:
    """What :meth:`Partition.code_of` looks for where a search stops at ``key``: the
    goal's new state, or the state whose reaction is an edge goal or a violation."""
    if kind == "goal":
        return key, None
    if kind in ("edge", "violation"):
        assert key is not None
        return None, key >> POS_BITS
    return None


def _path(ex: Exchange, code: int) -> list[int]:
    """The packed codes from an initial state to ``code``, by the parents' codes that
    each state's owner stored."""
    path = [code]
    while True:
        parent = ex.call_one(owner(path[-1], ex.parts), "parent_of", path[-1])["parent"]
        if parent < 0:
            return path[::-1]
        path.append(parent)


def _path_search(space: StateSpace, budget: Budget, path: list[int], count: int) -> Search:
    """A search that holds only ``path`` (state ``i`` the parent of ``i + 1``) of the
    ``count`` states explored."""
    return Search(space, path, list(range(-1, len(path) - 1)),
                  {c: i for i, c in enumerate(path)}, budget=budget, counted=count,
                  engine="partitioned")


def _finish(run: _Run, path: list[int], limit: str | None,
            found: Found | None = None) -> Search:
    s = _path_search(run.space, run.budget, path, run.count)
    s.transitions, s.depth, s.violations, s.found = (run.transitions, run.depth,
                                                     run.violations, found)
    s.limit, s.complete = limit, limit is None and found is None
    if limit is not None:
        run.budget.reached = limit
    ex = run.exchange
    s.engine = f"partitioned ({describe_workers(ex.parts, ex.kind)}, numpy)"
    s.memory = sum(run.memory)
    s.resident = max(run.peak, resident_memory())
    s.seconds = time.monotonic() - run.start
    s.parallel = run.statistics()
    return s

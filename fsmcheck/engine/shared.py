"""The partitioned search on one machine: worker processes that share the search's memory.

Across machines (:mod:`.parallel` on Dask) every state has an owner, and each level's
successors travel to their owners, are ranked there and come back as keys. On one
machine none of that travel is needed. Two things live in shared memory, mapped before
the workers are forked: the level's states in number order (:class:`_Memory`), and each
worker's *marks*, its view of the visited set, a byte per possible state (visited
before the level, met in its own slice, or neither), written by that worker only. The
single search's numbering (:func:`.search.explore`) is kept as it is, by construction:

1. ``expand``: the level's states (numbers ``lo..hi``) are cut into one contiguous
   slice per worker, in order (in proportion to each worker's measured speed). Worker
   ``p`` marks the other workers' states of the level visited, then expands its slice
   chunk by chunk, with the engine's numpy expansion, exactly as
   :func:`.vector.continue_search` does: the successors neither visited nor met before
   in its slice, each at its first occurrence; it stops at the slice's first state
   goal, edge goal or range violation. These are its *candidates*, in the order the
   single search would meet them.
2. ``store``: every worker drops the candidates that an earlier worker met too (by
   that worker's marks: they are numbered there), all at once; then a chain from worker
   0 to the last: worker ``p`` receives from ``p - 1`` the number of states stored so
   far, passes on that number plus its own, and stores its states (their codes and
   parents' numbers, in its own memory: 12 bytes per state, as the single search) and
   writes them into the shared level for the next one. The level's new states are
   therefore numbered slice after slice, each slice's in the order it met them: the
   single search's order.

The first worker whose slice ends the search (a goal, a violation, the state limit,
applied along the chain as the single search applies it per state) ends it there: the
workers after it store nothing. Counterexamples are the single search's, state for
state: the driver reads the path back from the workers, parent by parent. A goal the
driver turns down (``accept``) is forgotten with the level's candidates (``again``),
and the level is expanded again past it.

It needs marks of one byte per possible state (:data:`.vector.BYTEMAP_STATES`):
concurrent workers then never write the same byte. The shared level is bounded by the
packed space, and its pages serve every level (a page of shared memory costs a fault in
each process the first time it touches it: shared memory has no huge pages here).
Larger spaces take the owner-based partitioned search on worker processes.

Memory: each worker holds 12 bytes per state it stored, its marks (a byte per possible
state) and its members' tables; the shared level 8 bytes per possible state.
"""

from __future__ import annotations

import bisect
import contextlib
import gc
import mmap
import multiprocessing
import time
from collections.abc import Callable
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Any

import numpy as np

from .limits import Budget, LimitReached, Limits, format_size, resident_memory
from .model import StateSpace
from .search import Found, Search
from .vector import (
    BYTEMAP_STATES,
    CHUNK,
    EDGES,
    I64,
    _Column,
    _Expansion,
    first_goal,
    first_occurrences,
    first_stop,
)
from .workers import Goals, answer, messages, start, stop, worker_memory

Summary = dict[str, Any]
VISITED, MET = 255, 1  # a worker's marks: visited before the level, met in its slice
BALANCE = 4096  # states per worker of a level from which its speed is measured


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
    parts: int
    state_goal_array: Callable[[Any], Any] | None
    edge_goal_array: Callable[[Any, Any], Any] | None
    stop_on_violation: bool
    size: int  # possible states (codes 0..size-1)
    # what expands a chunk of states in a worker, made there with its budget (by
    # default the engine's numpy expansion of ``space``; a product's for LTL)
    expansion: Callable[[Budget], Any] | None = None
    max_memory: int | None = None  # each worker's share of --max-memory


class _Memory:
    """The shared arrays: the visited set, and the level's states in number order (the
    level being expanded; then, as the workers store them, the next level's). The
    same pages serve every level, so each worker maps them once: a page of shared
    memory costs a fault per process the first time it is touched (shared memory has
    no huge pages), which a table of every state would pay for every page."""

    def __init__(self, size: int, parts: int):
        self.maps = [mmap.mmap(-1, max(n, 1)) for n in [8 * size] + [size] * parts]
        self.level = np.frombuffer(self.maps[0], dtype=np.int64, count=size)
        # each worker's view of the visited set, a byte per possible state (written by
        # that worker only): VISITED, MET (by this worker, in this level) or 0
        self.marks = [np.frombuffer(m, dtype=np.uint8, count=size) for m in self.maps[1:]]


class _Worker:
    """One worker: its slice of each level, its candidates, its place in the chain."""

    def __init__(self, task: _Task, part: int, memory: _Memory):
        self.task, self.part, self.memory = task, part, memory
        # the memory limit holds in the worker too, while a chunk's reactions are built
        self.budget = Budget(Limits(max_memory=task.max_memory))
        self.expansion = task.expansion(self.budget) if task.expansion is not None else \
            _Expansion(task.space, self.budget, signals=task.edge_goal_array is not None)
        self.turned_down: I64 = np.zeros(0, np.int64)  # goals the driver turned down
        self.looking = True  # whether goals are still looked for
        self.marks = memory.marks[part]
        self.lo = self.hi = 0
        self.found: list[tuple[I64, I64]] = []  # candidates and sources, chunk by chunk
        self.looked = 0  # reactions looked at
        self.counts: I64 = np.zeros(0, np.int64)  # of each state (with a state limit)
        self.bad: I64 = np.zeros(0, np.int64)  # sources of the reactions that leave a range
        self.mine = (0, 0)  # where this worker's states of the level lie in the shared one
        # what ends the search in this slice: ("goal", the goal's number, its code), or
        # ("edge" or "violation", the source's number, the reaction's place among the
        # source's reactions)
        self.event: tuple[str, int, int] | None = None
        # the states this worker stored: packed codes, parents' numbers, and the number
        # of the first state of each run of them (with its place in the columns)
        self.codes = _Column([], np.int64)
        self.parents = _Column([], np.int32)  # (fewer states than 2^26: see takes)
        self.runs: list[tuple[int, int]] = []

    def expand(self, lo: int, hi: int, first: int, end: int, seconds: float | None,
               per_state: bool) -> Summary:
        """Candidates of states ``lo..hi-1`` of the level of states ``first..end-1``
        (module docstring, step 1); ``per_state``: count each state's reactions (for a
        state limit, which may cut the level after any state)."""
        began = time.perf_counter()
        self.budget.restart(seconds)
        task, memory, marks = self.task, self.memory, self.marks
        # The level's states are visited now: the others' (this worker's own are MET)
        mine_lo, mine_hi = self.mine
        marks[memory.level[:max(0, min(mine_lo, end - first))]] = VISITED
        marks[memory.level[max(0, mine_hi):end - first]] = VISITED
        self.mine = (0, 0)
        self.lo, self.hi, self.event = lo, hi, None
        self.found = []
        counts: list[I64] = []
        bad_src: list[I64] = []
        looked_in_all = 0
        per_edge = task.edge_goal_array is not None
        i, chunk = lo, CHUNK
        try:
            while i < hi and self.event is None:
                if i > lo and self.budget.tick() is not None:
                    return {"limit": self.budget.reached}
                stop = min(hi, i + chunk)
                frontier = memory.level[i - first:stop - first]
                with task.space.limited(self.budget):  # time and memory inside a chunk
                    all_src, targets, bits = self.expansion(frontier)
                chunk = max(1, min(CHUNK, EDGES * len(frontier) // max(len(all_src), 1)))
                bad = targets < 0
                hits = np.asarray(task.edge_goal_array(frontier[all_src], bits)) & ~bad \
                    if task.edge_goal_array is not None else None
                cut, stop_kind = first_stop(bad, hits, task.stop_on_violation)
                if stop_kind is not None or bad.any():
                    keep = np.flatnonzero(~bad[:cut])
                    src, tg = all_src[keep], targets[keep]
                else:
                    keep, src, tg = None, all_src, targets
                fresh = np.flatnonzero(marks[tg] == 0)
                firsts = fresh[first_occurrences(tg[fresh], task.size)]
                found, found_src = tg[firsts], src[firsts]
                last, looked = len(frontier) - 1, len(all_src)
                k = first_goal(task.state_goal_array, found, self.turned_down, self.looking)
                if k is not None:
                    found, found_src = found[:k + 1], found_src[:k + 1]
                    row = int(firsts[k]) if keep is None else int(keep[firsts[k]])
                    last = int(found_src[k])
                    looked = row + 1 if per_edge else int(np.searchsorted(all_src, last + 1))
                    self.event = ("goal", i + last, int(found[k]))
                if self.event is None and stop_kind is not None:
                    last = int(all_src[cut])
                    place = cut - int(np.searchsorted(all_src, last))  # among its reactions
                    looked = cut + 1 if per_edge else int(np.searchsorted(all_src, last + 1))
                    self.event = (stop_kind, i + last, place)
                looked_in_all += looked
                if per_state:
                    counts.append(np.bincount(all_src[:looked], minlength=last + 1))
                if not task.stop_on_violation and bad[:looked].any():
                    bad_src.append(all_src[:looked][bad[:looked]] + i)
                marks[found] = MET
                self.found.append((found, found_src + i))
                i = stop
        except LimitReached as stopped:
            return {"limit": stopped.limit}
        empty = np.zeros(0, np.int64)
        self.looked = looked_in_all
        self.counts = np.concatenate(counts) if counts else empty
        self.bad = np.concatenate(bad_src) if bad_src else empty
        return {"limit": None, "event": self.event,
                "candidates": sum(len(f) for f, _s in self.found),
                "seconds": time.perf_counter() - began}

    def store(self, receive: Callable[[], int | None], send: Callable[[int | None], None],
              first: int, max_states: int | None, ended: bool) -> Summary:
        """Step 2 of the module docstring. ``receive()`` gives the number of states stored
        before this worker's (None: an earlier worker ended the level), ``send`` passes
        it on (None when this worker ends the level); ``ended``: an earlier worker's
        slice ended the search. The new level starts at state number ``first``.

        The candidates that an earlier worker met too are dropped first, by that
        worker's marks (shared), while the earlier workers do the same: only the count
        goes from worker to worker."""
        began = time.perf_counter()
        memory = self.memory
        out: Summary = {"stored": 0, "transitions": 0, "violations": 0, "kind": None,
                        "resident": resident_memory(), "memory": self.nbytes, "seconds": 0.0}
        found, self.found = self.found, []
        if not ended and self.part:  # met by an earlier slice: stored there
            kept = []
            for new, src in found:
                fresh = memory.marks[0][new] != MET
                for q in range(1, self.part):
                    fresh &= memory.marks[q][new] != MET
                kept.append((new, src) if fresh.all() else (new[fresh], src[fresh]))
            found = kept
        count = receive()
        if count is None or ended:
            send(None)
            return out
        kind: str | None = None if self.event is None else self.event[0]
        last = None if self.event is None else self.event[1]
        n = sum(len(new) for new, _s in found)
        if max_states is not None and self.hi > self.lo:  # as the single search: after
            # each state it expands (a worker whose slice is empty expands none)
            need = max_states - count
            j: int | None = None
            if need <= 0:
                at_lo = sum(int(np.count_nonzero(src <= self.lo)) for _n, src in found)
                if self.lo + 1 < count + at_lo:
                    j = self.lo
            elif need <= n:
                for _new, src in found:
                    if need <= len(src):
                        j = int(src[need - 1])
                        break
                    need -= len(src)
            if j is not None and (last is None or j < last):
                found = [(new[:k], src[:k]) for new, src in found
                         for k in [int(np.searchsorted(src, j, side="right"))]]
                kind, last = "max-states", j
                n = sum(len(new) for new, _s in found)
        send(None if kind is not None else count + n)
        at = count - first
        self.mine = (at, at + n)
        if n:
            self.runs.append((count, len(self.codes)))
        for new, src in found:
            memory.level[at:at + len(new)] = new
            at += len(new)
            self.codes.extend(new)
            self.parents.extend(src)
        if kind == "max-states":
            assert last is not None
            transitions = int(self.counts[:last - self.lo + 1].sum())
            violations = int(np.count_nonzero(self.bad <= last))
        else:
            transitions, violations = self.looked, len(self.bad)
        out.update(stored=n, kind=kind, transitions=transitions, violations=violations,
                   seconds=time.perf_counter() - began)
        return out

    @property
    def nbytes(self) -> int:
        """What this worker holds: its states, their parents, its members' tables and
        its marks (shared, but written by this worker only)."""
        tables = getattr(self.expansion, "tables", ())
        return int(self.codes.nbytes + self.parents.nbytes + self.marks.nbytes
                   + sum(t.nbytes for t in tables))

    def again(self, rejected: list[int], goals: bool) -> Summary:
        """Forget this level's candidates (the driver turned down the goal that ended it,
        and the level is expanded again, past it): ``rejected`` goals are not goals,
        nor is any state once ``goals`` is False."""
        for found, _src in self.found:
            self.marks[found] = 0
        self.found = []
        self.turned_down = np.array(sorted(rejected), dtype=np.int64)
        self.looking = goals
        return {}

    def facts(self) -> Summary:
        """What the expansion learnt of the states it expanded (a product's deadlocks)."""
        facts = getattr(self.expansion, "facts", None)
        return {} if facts is None else dict(facts())

    def number_of(self, code: int) -> Summary:
        """The number of the state ``code`` when this worker stored it, else None."""
        at = np.flatnonzero(self.codes.view() == code)
        if not len(at):
            return {"number": None}
        k = int(at[0])
        start, first = next(r for r in reversed(self.runs) if r[1] <= k)
        return {"number": start + k - first}

    def state(self, number: int) -> Summary:
        """The packed code and the parent's number of a state this worker stored."""
        k = bisect.bisect_right(self.runs, (number, 1 << 62)) - 1
        start, at = self.runs[k]
        i = at + number - start
        return {"code": self.codes[i], "parent": self.parents[i]}


class _Workers:
    """The forked workers, their control pipes and the pipes of the chain."""

    def __init__(self, task: _Task, memory: _Memory):
        self.parts = task.parts
        ctx = multiprocessing.get_context("fork")
        links = [ctx.Pipe(duplex=False) for _ in range(task.parts - 1)]  # p -> p + 1
        self.control, self.procs = start(
            task.parts, _serve,
            lambda p, theirs: (task, p, memory, theirs, links[p - 1][0] if p else None,
                               links[p][1] if p < task.parts - 1 else None),
            "fsmcheck-worker")
        for a, b in links:
            a.close()
            b.close()

    def all(self, messages: list[Any]) -> list[Summary]:
        for conn, m in zip(self.control, messages, strict=True):
            conn.send(m)
        return [answer(conn) for conn in self.control]

    def one(self, part: int, message: Any) -> Summary:
        self.control[part].send(message)
        summary: Summary = answer(self.control[part])
        return summary

    def close(self) -> None:
        stop(self.control, self.procs)


def _serve(task: _Task, part: int, memory: _Memory, control: Connection,
           before: Connection | None, after: Connection | None) -> None:
    gc.disable()  # numpy arrays make no cycles; the few objects a step makes are freed
    worker = _Worker(task, part, memory)
    for method, args in messages(control):
        try:
            if method == "store":
                given, first, max_states, ended = args
                passed = False

                def receive(given: int | None = given) -> int | None:
                    return given if before is None else before.recv()

                def send(count: int | None) -> None:
                    nonlocal passed
                    passed = True
                    if after is not None:
                        after.send(count)

                summary = worker.store(receive, send, first, max_states, ended)
            else:
                summary = getattr(worker, method)(*args)
            control.send(("ok", summary))
        except Exception as err:
            if method == "store" and after is not None and not passed:
                with contextlib.suppress(OSError):
                    after.send(None)  # the chain goes on: no later worker waits forever
            control.send(("error", f"{type(err).__name__}: {err}"))


def explore_shared(space: StateSpace, budget: Budget, *, parts: int,
                   state_goal: Callable[[int], bool] | None,
                   state_goal_array: Callable[[Any], Any] | None,
                   edge_goal: Callable[[int, Any], bool] | None,
                   edge_goal_array: Callable[[Any, Any], Any] | None,
                   stop_on_violation: bool,
                   report: Callable[[str], None] | None,
                   initial: list[int] | None = None, size: int | None = None,
                   expansion: Callable[[Budget], Any] | None = None,
                   accept: Callable[[int], bool | None] | None = None,
                   facts: list[Summary] | None = None,
                   paths: dict[int, list[int]] | None = None) -> Search:
    """:func:`.parallel.explore_partitioned` on ``parts`` worker processes sharing memory
    (module docstring); the space must be one :func:`takes` takes.

    Another graph than ``space``'s may be searched: ``expansion`` makes, in each worker,
    what expands a chunk of its states (as :class:`.vector._Expansion` does: source
    positions, and targets, -1 for a reaction that leaves a range), from the codes
    ``initial`` among ``0..size-1``; what is found then carries no reaction (the caller
    knows its graph's). ``accept`` decides each state the goal test finds, in the order
    of the single search: True, it is the goal; False, it is not (the level is expanded
    again past it); None, neither is any later one. ``facts`` receives what each
    worker's expansion learnt (its ``facts()``), at the end; for each code in ``paths``,
    the path to it is filled in at the end (the codes from an initial state; empty: not
    reached)."""
    from .parallel import _path_search

    start = time.monotonic()
    initial = list(dict.fromkeys(space.initial() if initial is None else initial))
    possible = space.size if size is None else size
    memory = _Memory(possible, parts)
    codes = np.array(initial, dtype=np.int64)
    memory.level[:len(codes)] = codes
    task = _Task(space, parts, state_goal_array, edge_goal_array, stop_on_violation,
                 possible, expansion, worker_memory(budget, parts))
    workers = _Workers(task, memory)
    goals = Goals(accept)
    count, depth, transitions, violations, peak = len(initial), 0, 0, 0, 0
    runs: list[tuple[int, int]] = []  # (first state number, worker) of each stored run
    levels: list[dict[str, int]] = []
    held = [0] * parts  # bytes each worker holds
    resident = [0] * parts  # each worker's resident memory

    def path_to(number: int) -> list[int]:
        """The packed codes from an initial state to state ``number``."""
        out: list[int] = []
        while number >= len(initial):
            part = runs[bisect.bisect_right(runs, (number, parts)) - 1][1]
            got = workers.one(part, ("state", (number,)))
            out.append(got["code"])
            number = got["parent"]
        out.append(initial[number])
        return out[::-1]

    def finish(limit: str | None, found: Found | None = None,
               path: list[int] | None = None) -> Search:
        s = _path_search(space, budget, path or [], count)
        s.transitions, s.depth, s.violations, s.found = transitions, depth, violations, found
        s.limit, s.complete = limit, limit is None and found is None
        if limit is not None:
            budget.reached = limit
        s.engine = f"partitioned ({parts} worker processes, shared memory, numpy)"
        s.memory = sum(held) + possible * 8  # the workers' (marks included), the level
        s.resident = max(peak, resident_memory())
        s.seconds = time.monotonic() - start
        s.parallel = {"workers": parts, "exchange": "shared memory", "bytes_exchanged": 0,
                      "worker_memory": held, "worker_resident_memory": resident,
                      "levels": levels}
        return s

    try:
        k = goals.first_of(initial, state_goal)
        if k is not None:  # found before any worker starts, after k + 1 states
            count = k + 1
            return finish(None, Found(0), [initial[k]])
        if goals.changed:
            workers.all([("again", goals.turned_down)] * parts)
        lo, hi = 0, count
        # Each worker's share of a level, in proportion to the states per second it
        # expanded in the levels before (equal at first): workers are not equally fast
        # (the one whose core also serves the driver and the pipes is slower).
        speed = [1.0] * parts
        done = [0.0] * parts  # states expanded and seconds spent, per worker (levels
        spent = [0.0] * parts  # large enough to time)
        while lo < hi:
            size = hi - lo
            total = sum(speed)
            cuts = np.cumsum([0.0, *speed]) / total
            bounds = [lo + int(size * c) for c in cuts[:-1]] + [hi]
            seconds = budget.remaining()
            per_state = budget.limits.max_states is not None
            summaries = workers.all([("expand", (bounds[p], bounds[p + 1], lo, hi, seconds,
                                                 per_state)) for p in range(parts)])
            limit = next((x["limit"] for x in summaries if x["limit"] is not None), None)
            if limit is not None:
                return finish(limit)
            ender = next((p for p, x in enumerate(summaries) if x["event"] is not None),
                         None)
            if ender is not None and summaries[ender]["event"][0] == "goal" \
                    and not goals.accepts(summaries[ender]["event"][2]):
                workers.all([("again", goals.turned_down)] * parts)  # this level again,
                continue  # past the goal turned down

            stored = workers.all([("store", (count, hi, budget.limits.max_states,
                                             ender is not None and p > ender))
                                  for p in range(parts)])
            if size >= BALANCE * parts:  # the time to the level's end: expand and store
                for p, (x, y) in enumerate(zip(summaries, stored, strict=True)):
                    done[p] += bounds[p + 1] - bounds[p]
                    spent[p] += x["seconds"] + y["seconds"]
                    speed[p] = done[p] / max(spent[p], 1e-6)
            at = count
            for p, x in enumerate(stored):
                if x["stored"]:
                    runs.append((at, p))
                    at += x["stored"]
            new = at - count
            transitions += sum(x["transitions"] for x in stored)
            if stop_on_violation:
                violations += sum(1 for x in stored if x["kind"] == "violation")
            else:
                violations += sum(x["violations"] for x in stored)
            peak = max(peak, resident_memory() + sum(x["resident"] for x in stored))
            held = [x["memory"] for x in stored]
            resident = [x["resident"] for x in stored]
            levels.append({"depth": depth, "frontier": size, "new": new, "bytes": 0})
            count = at
            kind = next((x["kind"] for x in stored if x["kind"] is not None), None)
            if kind == "max-states":
                return finish("max-states")
            if kind is not None:
                assert ender is not None
                _kind, last, place = summaries[ender]["event"]
                if kind == "goal":
                    depth += 1
                    path = path_to(count - 1)
                    if state_goal is not None and not state_goal(path[-1]):
                        raise AssertionError("internal error: state goals disagree")
                    return finish(None, Found(len(path) - 1), path)
                path = path_to(last)
                code = path[-1]
                if expansion is not None:  # the caller knows the reactions of its graph
                    return finish(None, Found(len(path) - 1, None, kind), path)
                if kind == "edge":
                    e = list(space.edges(code))[place]
                    if edge_goal is not None and not edge_goal(code, e):
                        raise AssertionError("internal error: edge goals disagree")
                    return finish(None, Found(len(path) - 1, e), path)
                e = next(e for e in space.edges(code) if e.target is None)
                return finish(None, Found(len(path) - 1, e, "violation"), path)
            if new == 0:
                return finish(None)
            depth += 1
            lo, hi = hi, count
            if report is not None and time.monotonic() >= budget.next_report:
                rate = count / max(time.monotonic() - start, 1e-9)
                report(f"exploring: {count:,} states, depth {depth}, {rate:,.0f} states/s "
                       f"on {parts} worker processes (shared memory); resident "
                       f"{format_size(peak)}")
                budget.next_report = time.monotonic() + budget.limits.progress_every
            if budget.tick(count, depth) is not None:
                return finish(budget.reached)
            if budget.limits.max_memory is not None and peak > budget.limits.max_memory:
                return finish("max-memory")
        return finish(None)
    finally:
        if paths:
            with contextlib.suppress(RuntimeError):
                for code in paths:
                    paths[code] = _path_of(code, initial, workers, path_to)
        if facts is not None:
            with contextlib.suppress(RuntimeError):
                facts.extend(workers.all([("facts", ())] * parts))
        workers.close()


def _path_of(code: int, initial: list[int], workers: _Workers,
             path_to: Callable[[int], list[int]]) -> list[int]:
    """The path to the state ``code``; [] when no worker stored it."""
    if code in initial:
        return [code]
    for part in range(workers.parts):
        number = workers.one(part, ("number_of", (code,)))["number"]
        if number is not None:
            return path_to(number)
    return []

"""Breadth-first exploration with parent links, limits and progress.

Breadth first, so the first state (or reaction) found that satisfies a goal is at the
smallest depth: counterexamples are shortest. States are numbered in the order they are
found; ``parent[i]`` is the number of the state from which ``i`` was first reached.

Two ways of expanding, one numbering: state by state in Python (every kind of space and
goal), or a frontier at a time with numpy (:mod:`.vector`), which a search switches to at
a level boundary once it has :data:`SWITCH_AT` states, when no goal looks at reactions and
the space is one :func:`.vector.unsupported` accepts. Both number states identically, so
which one ran changes the time taken and the memory used, never the answer.
"""

from __future__ import annotations

import sys
import time
from array import array
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from .limits import (
    Budget,
    LimitReached,
    Limits,
    Progress,
    as_budget,
    current_limits,
    resident_memory,
    use_limits,
)
from .model import Edge, StateSpace, Stuck
from .workers import Workers, current_workers

StateGoal = Callable[[int], bool]  # packed state -> found?
EdgeGoal = Callable[[int, Edge], bool]  # packed source, edge -> found?
ExpandHook = Callable[[int, list[Stuck]], bool]  # packed state, stuck members -> stop?
StateGoalArray = Callable[[Any], Any]  # numpy array of packed states -> boolean mask
EdgeGoalArray = Callable[[Any, Any], Any]  # sources, present signal bits -> boolean mask


@dataclass(slots=True)
class Found:
    """What stopped the search: a state (``edge`` None) or a reaction from ``index``."""

    index: int
    edge: Edge | None = None
    reason: str = "goal"  # "goal", "violation" or "stuck"
    stuck: list[Stuck] = field(default_factory=list)


@dataclass(slots=True)
class Search:
    """The explored part of a state space, and how the exploration ended."""

    space: StateSpace
    states: Sequence[int]  # packed codes, by state number
    parent: Sequence[int]  # state number of each state's parent (-1 for initial states)
    index: Mapping[int, int]  # packed code -> state number
    transitions: int = 0
    depth: int = 0
    complete: bool = False
    limit: str | None = None  # why it stopped early: "max-states", "timeout", "max-memory"
    found: Found | None = None
    seconds: float = 0.0
    violations: int = 0  # reactions found whose assignments leave a variable's range
    engine: str = "per-state"  # how states were expanded (see the module docstring)
    memory: int = 0  # bytes held for the visited set, states and parent links at the end
    resident: int = 0  # bytes of the process's resident memory at the end
    # With ``count_symbols``: the input symbols the reactions counted in ``transitions``
    # cover (a reaction on a cube that leaves k pure inputs free covers 2^k symbols).
    symbol_transitions: int | None = None
    budget: Budget | None = None  # the limits it ran under
    # A partitioned search (:mod:`.parallel`) keeps only the path to what it found in
    # ``states``; ``counted`` is then the number of states explored, and ``parallel``
    # what its workers held and exchanged (per level).
    counted: int | None = None
    parallel: dict[str, Any] | None = None

    def statistics(self) -> dict[str, object]:
        """What was explored, for an inconclusive verdict's JSON (``statistics``), and
        for a partitioned search the workers' memory and the bytes they exchanged."""
        out: dict[str, object] = {
            "limit": self.limit, "states": self.count, "reactions": self.transitions,
            "depth": self.depth, "seconds": round(self.seconds, 3),
            "resident_memory": self.resident}
        if self.parallel is not None:
            out["parallel"] = self.parallel
        return out

    @property
    def bytes_per_state(self) -> float:
        return self.memory / len(self.states) if len(self.states) else 0.0

    @property
    def count(self) -> int:
        return len(self.states) if self.counted is None else self.counted

    def path(self, i: int) -> list[int]:
        """State numbers from an initial state to ``i``."""
        out = [i]
        while self.parent[out[-1]] >= 0:
            out.append(self.parent[out[-1]])
        return out[::-1]

    def edge_between(self, i: int, j: int) -> Edge:
        """A reaction from state ``i`` to state ``j`` (the first one, in table order)."""
        target = self.states[j]
        for e in self.space.edges(self.states[i]):
            if e.target == target:
                return e
        raise AssertionError(f"no reaction from state {i} to {j}")  # pragma: no cover


def explore(space: StateSpace, limits: Limits | Budget | None = None, *,
            state_goal: StateGoal | None = None, edge_goal: EdgeGoal | None = None,
            on_expand: ExpandHook | None = None,
            stop_on_violation: bool = True, vector: bool | None = None,
            state_goal_array: StateGoalArray | None = None,
            edge_goal_array: EdgeGoalArray | None = None,
            count_symbols: bool = False, partitioned: bool = False) -> Search:
    """Explore ``space`` breadth first from its initial states.

    The search stops at the first state satisfying ``state_goal``, the first reaction
    satisfying ``edge_goal``, the first range violation (``stop_on_violation``), when
    ``on_expand`` asks it to, or at a limit; otherwise it explores everything
    (``complete``). ``vector`` forces the numpy expansion on (from the first level,
    where the space allows it) or off; by default it is used for large searches.
    ``state_goal_array``, the same test as ``state_goal`` on a numpy array of packed
    states (:func:`.predicate.compile_state_guard_array`), spares that expansion a Python
    call per new state; ``edge_goal_array`` (source states, present signal bits ->
    mask; :func:`.predicate.compile_guard_array`) likewise lets an ``edge_goal`` run on
    that expansion. ``count_symbols`` also counts the input symbols that the counted
    reactions cover (:attr:`Search.symbol_transitions`, :meth:`StateSpace.symbol_count`):
    what a tool that enumerates input symbols counts as its transitions.

    ``limits`` (none by default) may be a :class:`~.limits.Budget` already running (an
    analysis that shares one between its phases): the time spent before counts.

    ``partitioned`` says that the caller needs only the counts, what was found and the
    path to it (not every state's number): the search then runs on the workers the
    command line asked for (:mod:`.workers`, ``--workers``/``--scheduler``) when the
    space and the goals allow it (:func:`partition_reason`), with the same result.
    """
    budget = as_budget(limits or Limits())
    if partitioned:
        workers = current_workers()
        if workers.wanted(space.size):
            reason = partition_reason(space, state_goal, state_goal_array, edge_goal,
                                      edge_goal_array, on_expand, count_symbols)
            if reason is None:
                return _partitioned(space, budget, workers, state_goal=state_goal,
                                    state_goal_array=state_goal_array, edge_goal=edge_goal,
                                    edge_goal_array=edge_goal_array,
                                    stop_on_violation=stop_on_violation)
            workers.used.append(f"one worker ({reason})")
    states: list[int] = []
    # its limits are looked at while reactions are built, with the states held so far
    with space.limited(budget, states.__len__):
        start = time.monotonic()
        index: dict[int, int] = {}
        parent = array("q")
        s = Search(space, states, parent, index, budget=budget)
        if count_symbols:
            s.symbol_transitions = 0
        vectorise = vector is not False and (edge_goal is None or edge_goal_array is not None) \
            and on_expand is None and _vector_reason(space) is None
        switch_at = 0 if vector else SWITCH_AT
        for code in space.initial():
            if code in index:
                continue
            index[code] = len(states)
            states.append(code)
            parent.append(-1)
            if state_goal is not None and state_goal(code):
                s.found = Found(index[code])
                return _done(s, start)
        max_states = budget.limits.max_states
        successors = space.successors
        fast = edge_goal is None and on_expand is None and not count_symbols
        weight = space.symbol_count
        level_end = len(states)
        depth = 0
        i = 0
        transitions = 0
        edges = space.edges
        collect = on_expand is not None
        tick = budget.tick
        if vectorise and switch_at == 0:
            from .vector import continue_search
            return continue_search(s, budget, start, level_start=0, level_end=level_end,
                                   depth=0, transitions=0, state_goal=state_goal,
                                   state_goal_array=state_goal_array, edge_goal=edge_goal,
                                   edge_goal_array=edge_goal_array,
                                   stop_on_violation=stop_on_violation)
        try:
            while i < len(states):
                if i == level_end:
                    if vectorise and len(states) >= switch_at:
                        from .vector import continue_search
                        return continue_search(s, budget, start, level_start=i, level_end=i,
                                               depth=depth, transitions=transitions,
                                               state_goal=state_goal,
                                               state_goal_array=state_goal_array,
                                               edge_goal=edge_goal, edge_goal_array=edge_goal_array,
                                               stop_on_violation=stop_on_violation)
                    depth += 1
                    level_end = len(states)
                code = states[i]
                if fast:
                    targets = successors(code)
                    transitions += len(targets)
                    for t in targets:
                        if t is None:
                            s.violations += 1
                            if stop_on_violation:
                                e = next(e for e in edges(code) if e.target is None)
                                s.found = Found(i, e, "violation")
                                s.transitions, s.depth = transitions, depth
                                return _done(s, start)
                            continue
                        if t not in index:
                            index[t] = len(states)
                            states.append(t)
                            parent.append(i)
                            if state_goal is not None and state_goal(t):
                                s.found = Found(index[t])
                                s.transitions, s.depth = transitions, depth + 1
                                return _done(s, start)
                    i += 1
                    if i & 127 == 0 and i < len(states) and tick(len(states), depth) is not None:
                        s.limit = budget.reached
                        break
                    if max_states is not None and len(states) >= max_states and i < len(states):
                        s.limit = budget.reached = "max-states"
                        break
                    continue
                stuck: list[Stuck] | None = [] if collect else None
                for e in edges(code, stuck):
                    transitions += 1
                    if count_symbols:
                        s.symbol_transitions = (s.symbol_transitions or 0) + weight(e.care, e.value)
                    if edge_goal is not None and edge_goal(code, e):
                        s.found = Found(i, e)
                        s.transitions, s.depth = transitions, depth
                        return _done(s, start)
                    t = e.target
                    if t is None:
                        s.violations += 1
                        if stop_on_violation:
                            s.found = Found(i, e, "violation")
                            s.transitions, s.depth = transitions, depth
                            return _done(s, start)
                        continue
                    if t not in index:
                        index[t] = len(states)
                        states.append(t)
                        parent.append(i)
                        if state_goal is not None and state_goal(t):
                            s.found = Found(index[t])
                            s.transitions, s.depth = transitions, depth + 1
                            return _done(s, start)
                if collect and on_expand is not None and stuck and on_expand(code, stuck):
                    s.found = Found(i, None, "stuck", stuck)
                    s.transitions, s.depth = transitions, depth
                    return _done(s, start)
                i += 1
                if i & 127 == 0 and i < len(states) and tick(len(states), depth) is not None:
                    s.limit = budget.reached
                    break
                if max_states is not None and len(states) >= max_states and i < len(states):
                    s.limit = budget.reached = "max-states"
                    break
        except LimitReached as stop:  # while a state's reactions were built (StateSpace.pulse)
            s.limit = stop.limit
        s.transitions, s.depth = transitions, depth
        s.complete = s.limit is None
        return _done(s, start)


def partition_reason(space: StateSpace, state_goal: StateGoal | None,
                     state_goal_array: StateGoalArray | None, edge_goal: EdgeGoal | None,
                     edge_goal_array: EdgeGoalArray | None, on_expand: ExpandHook | None,
                     count_symbols: bool) -> str | None:
    """Why a search must run on one worker, or None when it can be partitioned."""
    reason = _vector_reason(space)
    if reason is not None:
        return reason
    if on_expand is not None or count_symbols:
        return "a search that looks at every state's reactions"
    if (state_goal is not None and state_goal_array is None) \
            or (edge_goal is not None and edge_goal_array is None):
        return "a goal without its numpy form"
    return None


def _partitioned(space: StateSpace, budget: Budget, workers: Workers, **goals: Any
                 ) -> Search:
    from .parallel import explore_partitioned

    where: Any = "processes" if workers.cluster is None else workers.cluster
    parts = workers.count if workers.cluster is None else workers.cluster.parts
    s = explore_partitioned(space, budget, parts=parts, where=where, report=workers.report,
                            **goals)
    workers.used.append(s.engine)
    return s


def _done(s: Search, start: float) -> Search:
    s.seconds = time.monotonic() - start
    s.resident = resident_memory()
    if s.engine == "per-state":
        assert isinstance(s.states, list) and isinstance(s.index, dict)
        assert isinstance(s.parent, array)
        s.memory = _memory(s.states, s.index, s.parent)
    return s


SWITCH_AT = 2_000  # states after which a search moves to numpy (importing it: ~50 ms)


def _memory(states: list[int], index: dict[int, int], parent: array) -> int:  # type: ignore[type-arg]
    """Bytes of the per-state search's structures: the dict, the list, the int objects
    (shared by both) and the parent array."""
    ints = 32 * len(states)  # a packed code above 2**30 is a 32-byte int object
    return (sys.getsizeof(index) + sys.getsizeof(states) + ints
            + parent.itemsize * len(parent))


MAX_LOCAL = 1 << 22  # local codes per member that the numpy tables may cover


def _vector_reason(space: StateSpace) -> str | None:
    """Why ``space`` needs the per-state expansion, or None when numpy can do it."""
    if space.asynchronous:
        return "interleaving (async) composition"
    if space.cycles:
        return "a feedback loop resolved constructively"
    if space.observe_mask:
        return "a property that reads inputs the guards do not"
    if len(space.signals) > 62:
        return "more than 62 signals"
    if space.size >= 1 << 62:
        return "a packed state space beyond 62 bits"
    if any(c.size > MAX_LOCAL for c in space.components):
        return f"a member with more than {MAX_LOCAL:,} local states"
    return None


def expansion_of(space: StateSpace) -> str:
    """Which expansion a complete search of ``space`` uses when it grows large, and why
    (for ``fsmcheck info``)."""
    reason = _vector_reason(space)
    return "vector (numpy)" if reason is None else f"per-state ({reason})"


__all__ = [
    "Budget",
    "Found",
    "Limits",
    "Progress",
    "Search",
    "current_limits",
    "expansion_of",
    "explore",
    "use_limits",
]

"""Breadth-first exploration with parent links, limits and progress.

Breadth first, so the first state (or reaction) found that satisfies a goal is at the
smallest depth: counterexamples are shortest. States are numbered in the order they are
found; ``parent[i]`` is the number of the state from which ``i`` was first reached.
"""

from __future__ import annotations

import time
from array import array
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field

from .model import Edge, StateSpace, Stuck

Progress = Callable[[int, int, float], None]  # states, depth, seconds elapsed
StateGoal = Callable[[int], bool]  # packed state -> found?
EdgeGoal = Callable[[int, Edge], bool]  # packed source, edge -> found?
ExpandHook = Callable[[int, list[Stuck]], bool]  # packed state, stuck members -> stop?


@dataclass(frozen=True, slots=True)
class Limits:
    """When to give up: ``None`` means no limit."""

    max_states: int | None = None
    timeout: float | None = None
    progress: Progress | None = None
    progress_every: float = 1.0  # seconds between progress reports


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
    states: list[int]
    parent: array  # type: ignore[type-arg]
    index: dict[int, int]
    transitions: int = 0
    depth: int = 0
    complete: bool = False
    limit: str | None = None  # why it stopped early: "max-states" or "timeout"
    found: Found | None = None
    seconds: float = 0.0
    next_report: float = 0.0  # when to call the progress callback next
    violations: int = 0  # reactions found whose assignments leave a variable's range

    @property
    def count(self) -> int:
        return len(self.states)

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


def explore(space: StateSpace, limits: Limits = Limits(), *, state_goal: StateGoal | None = None,
            edge_goal: EdgeGoal | None = None, on_expand: ExpandHook | None = None,
            stop_on_violation: bool = True) -> Search:
    """Explore ``space`` breadth first from its initial states.

    The search stops at the first state satisfying ``state_goal``, the first reaction
    satisfying ``edge_goal``, the first range violation (``stop_on_violation``), when
    ``on_expand`` asks it to, or at a limit; otherwise it explores everything
    (``complete``).
    """
    start = time.monotonic()
    index: dict[int, int] = {}
    states: list[int] = []
    parent = array("q")
    s = Search(space, states, parent, index)
    for code in space.initial():
        if code in index:
            continue
        index[code] = len(states)
        states.append(code)
        parent.append(-1)
        if state_goal is not None and state_goal(code):
            s.found = Found(index[code])
            return _done(s, start)
    max_states = limits.max_states
    deadline = None if limits.timeout is None else start + limits.timeout
    s.next_report = start + limits.progress_every
    successors = space.successors
    fast = edge_goal is None and on_expand is None
    level_end = len(states)
    depth = 0
    i = 0
    transitions = 0
    edges = space.edges
    collect = on_expand is not None
    while i < len(states):
        if i == level_end:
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
            if i & 1023 == 0 and _stop(s, limits, start, deadline, len(states), depth):
                break
            if max_states is not None and len(states) >= max_states and i < len(states):
                s.limit = "max-states"
                break
            continue
        stuck: list[Stuck] | None = [] if collect else None
        for e in edges(code, stuck):
            transitions += 1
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
        if i & 1023 == 0 and _stop(s, limits, start, deadline, len(states), depth):
            break
        if max_states is not None and len(states) >= max_states and i < len(states):
            s.limit = "max-states"
            break
    s.transitions, s.depth = transitions, depth
    s.complete = s.limit is None
    return _done(s, start)


def _stop(s: Search, limits: Limits, start: float, deadline: float | None, count: int,
          depth: int) -> bool:
    """Report progress when it is time to; True when the time limit is reached."""
    now = time.monotonic()
    if limits.progress is not None and now >= s.next_report:
        limits.progress(count, depth, now - start)
        s.next_report = now + limits.progress_every
    if deadline is not None and now >= deadline:
        s.limit = "timeout"
        return True
    return False


def _done(s: Search, start: float) -> Search:
    s.seconds = time.monotonic() - start
    return s


_LIMITS: ContextVar[Limits | None] = ContextVar("fsmcheck_limits", default=None)


def current_limits() -> Limits:
    """The limits analyses explore with (set by the command line with :func:`use_limits`)."""
    return _LIMITS.get() or Limits()


@contextmanager
def use_limits(limits: Limits) -> Iterator[None]:
    """Explore with ``limits`` inside the ``with`` block.

    >>> with use_limits(Limits(max_states=10)):
    ...     current_limits().max_states
    10
    """
    token = _LIMITS.set(limits)
    try:
        yield
    finally:
        _LIMITS.reset(token)

"""The search core: on-the-fly exploration of any successor relation, with limits.

An analysis describes what it explores as a :class:`Successors` provider, defined beside
the analysis: its initial states, and the successors of a state, each with a *label*
(what the step did: a reaction, an input cube and a move, ...). States are any hashable
values; they are numbered in the order they are found, with a parent link and the label
of the step that found them, so a path is read back from any state
(:meth:`Walk.path`, :meth:`Walk.labels_to`). :func:`search` explores

- breadth first (``order="breadth"``, the default): the first state found that
  satisfies ``goal`` is at the smallest depth, so counterexamples are shortest;
- depth first (``order="depth"``): states are numbered in preorder, and ``on_leave``
  sees each state when all its successors are done (postorder), as a nested depth-first
  search or Tarjan's algorithm needs.

``prune`` skips a new state that adds nothing (a pair subsumed by one already stored:
antichains), and the same :class:`~.limits.Limits` hold everywhere: the search checks
its :class:`~.limits.Budget` before every expansion, so it reports progress and stops at
``--max-states`` (states stored), ``--timeout`` or ``--max-memory``, with what it had
explored. A provider whose expansion of one state is long work calls
:meth:`~.limits.Budget.require` inside it: the walk then ends at that limit too.

The packed integer states of a machine or system (:class:`~.model.StateSpace`) have a
provider of their own, :func:`.search.explore`: this breadth-first search specialised
to integers, with array frontiers (:mod:`.vector`), the same numbering and parent links,
and the same budget. :class:`SpaceSuccessors` shows the correspondence: the core on it
numbers the states as ``explore`` does.

Examples
--------
>>> class Counter:
...     def initial(self): return [0]
...     def successors(self, n): return [("+1", (n + 1) % 5), ("*2", n * 2 % 5)]
>>> w = search(Counter(), goal=lambda n: n == 3)
>>> w.found is not None and w.labels_to(w.found)
['+1', '+1', '+1']
>>> w.count, w.complete
(3, False)
"""

from __future__ import annotations

import time
from collections.abc import Callable, Hashable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Generic, Literal, Protocol, TypeVar

from .limits import Budget, LimitReached, Limits, as_budget, format_size
from .model import Edge, StateSpace

S = TypeVar("S", bound=Hashable)
L = TypeVar("L")
L_co = TypeVar("L_co", covariant=True)

Order = Literal["breadth", "depth"]


class Successors(Protocol[S, L_co]):
    """What :func:`search` explores."""

    def initial(self) -> Iterable[S]:
        """The initial states, in order (repeats are ignored)."""
        ...

    def successors(self, state: S) -> Iterable[tuple[L_co, S]]:
        """The (label, successor) steps from ``state``, in the order to explore them."""
        ...


@dataclass(frozen=True, slots=True)
class Hit(Generic[S, L]):
    """A state satisfying the goal: reached from state number ``source`` by ``label``
    (``source`` -1 and ``label`` None: an initial state). It is not stored."""

    source: int
    label: L | None
    state: S


@dataclass(slots=True)
class Walk(Generic[S, L]):
    """The explored part of a successor relation, and how the exploration ended."""

    states: list[S] = field(default_factory=list)
    parent: list[int] = field(default_factory=list)  # -1 for initial states
    label: list[L | None] = field(default_factory=list)  # the step that found each state
    index: dict[S, int] = field(default_factory=dict)
    expanded: int = 0  # states whose successors were all generated
    steps: int = 0  # (label, successor) steps generated
    depth: int = 0  # breadth first: the level reached; depth first: the deepest path
    complete: bool = False
    limit: str | None = None  # "max-states", "timeout" or "max-memory"
    found: Hit[S, L] | None = None
    seconds: float = 0.0
    budget: Budget | None = None

    @property
    def count(self) -> int:
        return len(self.states)

    def path(self, i: int) -> list[int]:
        """State numbers from an initial state to ``i``."""
        out = [i]
        while self.parent[out[-1]] >= 0:
            out.append(self.parent[out[-1]])
        return out[::-1]

    def labels_to(self, target: int | Hit[S, L]) -> list[L]:
        """The labels of the steps from an initial state to state number ``target`` (or
        to a :class:`Hit`, its last step included)."""
        if isinstance(target, Hit):
            out = [] if target.source < 0 else self.labels_to(target.source)
            if target.label is not None:
                out.append(target.label)
            return out
        return [lb for lb in (self.label[k] for k in self.path(target)[1:])
                if lb is not None]

    def stopped(self, what: str = "states") -> str:
        """Why the walk stopped early, and what it had explored: ``stopped at the time
        limit (--timeout) after 1,024 pairs, depth 9, in 1.00 s``."""
        budget = self.budget or Budget()
        out = (f"stopped at {budget.describe(self.limit)} after {self.count:,} {what}, "
               f"depth {self.depth}")
        if self.limit == "timeout":
            out += f", in {self.seconds:.2f} s"
        elif self.limit == "max-memory":
            out += f", {format_size(budget.statistics(self.count).resident)} resident"
        return out

    def limit_reached(self) -> LimitReached:
        """The walk's limit as the exception deeper code raises (:meth:`Budget.require`),
        for an analysis that stops at it."""
        budget = self.budget or Budget()
        return budget.stop(self.limit or "max-states", self.count, self.depth)

    def statistics(self) -> dict[str, object]:
        """What was explored, for an inconclusive verdict's JSON (``statistics``)."""
        budget = self.budget or Budget()
        return {**budget.statistics(self.count, self.depth, self.limit).to_json(),
                "steps": self.steps}


def search(provider: Successors[S, L], limits: Limits | Budget | None = None, *,
           order: Order = "breadth", goal: Callable[[S], bool] | None = None,
           prune: Callable[[S], bool] | None = None,
           on_leave: Callable[[int], None] | None = None) -> Walk[S, L]:
    """Explore ``provider`` from its initial states.

    Parameters
    ----------
    provider
        The initial states and the labelled successors (:class:`Successors`).
    limits
        The limits (by default the current ones, :func:`~.limits.current_limits`), or a
        running :class:`~.limits.Budget` shared with the analysis's other phases.
        ``max_states`` counts the states stored: the walk stops before storing one more.
    order
        ``"breadth"`` (shortest paths) or ``"depth"`` (preorder numbering).
    goal
        Stop at the first new state (initial ones included) satisfying it: the walk's
        ``found``. It is tested before ``prune`` and before the state limit, so a goal
        reached at the limit is still found.
    prune
        A new state for which it returns True is not stored (nor explored).
    on_leave
        Depth first only: called with a state's number once all its successors are
        done (they are stored or were before), in postorder.

    Returns
    -------
    Walk
        ``complete`` when everything reachable was explored (no goal was met and no
        limit was reached).
    """
    if on_leave is not None and order != "depth":
        raise ValueError("on_leave needs order='depth'")
    budget = as_budget(limits)
    start = time.monotonic()
    w: Walk[S, L] = Walk(budget=budget)
    explore_from = _breadth_first if order == "breadth" else _depth_first
    try:
        explore_from(provider, w, budget, goal, prune, on_leave)
    except LimitReached as stop:  # raised by the provider's own work (Budget.require)
        w.limit = stop.limit
    finally:
        w.seconds = time.monotonic() - start
    return w


class _Stop(Exception):
    """The walk ends here (a goal, or a limit): its ``Walk`` says why."""


def _admit(w: Walk[S, L], budget: Budget, source: int, label: L | None, state: S,
           goal: Callable[[S], bool] | None, prune: Callable[[S], bool] | None) -> bool:
    """Store ``state`` if it is new and not pruned (True when it was stored).

    Raises ``_Stop`` at a goal state or at the state limit."""
    if state in w.index:
        return False
    if goal is not None and goal(state):
        w.found = Hit(source, label, state)
        raise _Stop
    if prune is not None and prune(state):
        return False
    max_states = budget.limits.max_states
    if max_states is not None and len(w.states) >= max_states:
        w.limit = budget.reached = "max-states"
        raise _Stop
    w.index[state] = len(w.states)
    w.states.append(state)
    w.parent.append(source)
    w.label.append(label)
    return True


def _breadth_first(provider: Successors[S, L], w: Walk[S, L], budget: Budget,
                   goal: Callable[[S], bool] | None, prune: Callable[[S], bool] | None,
                   _on_leave: Callable[[int], None] | None) -> None:
    try:
        for state in provider.initial():
            _admit(w, budget, -1, None, state, goal, prune)
        level_end = len(w.states)
        i = 0
        while i < len(w.states):
            if i == level_end:
                w.depth += 1
                level_end = len(w.states)
            if budget.tick(len(w.states), w.depth) is not None:
                w.limit = budget.reached
                return
            for label, t in provider.successors(w.states[i]):
                w.steps += 1
                _admit(w, budget, i, label, t, goal, prune)
            i += 1
            w.expanded = i
    except _Stop:
        return
    w.complete = True


def _depth_first(provider: Successors[S, L], w: Walk[S, L], budget: Budget,
                 goal: Callable[[S], bool] | None, prune: Callable[[S], bool] | None,
                 on_leave: Callable[[int], None] | None) -> None:
    stack: list[tuple[int, Iterator[tuple[L, S]]]] = []
    try:
        for root in provider.initial():
            if not _admit(w, budget, -1, None, root, goal, prune):
                continue
            stack.append((len(w.states) - 1, iter(provider.successors(root))))
            while stack:
                w.depth = max(w.depth, len(stack) - 1)
                i, todo = stack[-1]
                step = next(todo, None)
                if step is None:
                    stack.pop()
                    w.expanded += 1
                    if on_leave is not None:
                        on_leave(i)
                    continue
                w.steps += 1
                label, t = step
                if _admit(w, budget, i, label, t, goal, prune):
                    if budget.tick(len(w.states), len(stack)) is not None:
                        w.limit = budget.reached
                        return
                    stack.append((len(w.states) - 1, iter(provider.successors(t))))
    except _Stop:
        return
    w.complete = True


class SpaceSuccessors:
    """A machine's or system's packed states as a :class:`Successors` provider: each
    step is labelled by its reaction (:class:`~.model.Edge`); reactions that leave a
    variable's range lead nowhere. :func:`.search.explore` is the fast form of
    ``search(SpaceSuccessors(space))`` and numbers the states identically."""

    def __init__(self, space: StateSpace):
        self.space = space

    def initial(self) -> list[int]:
        return self.space.initial()

    def successors(self, state: int) -> Iterator[tuple[Edge, int]]:
        for e in self.space.edges(state):
            if e.target is not None:
                yield e, e.target


__all__ = ["Hit", "Order", "SpaceSuccessors", "Successors", "Walk", "search"]

"""The search core against references written here, and against ``explore``.

Breadth first: every state at its shortest distance (a plain BFS over the same random
graph, written in the test), parents and labels forming real paths. Depth first: the
preorder and postorder of a recursive depth-first search. On a machine's state space,
the core numbers states exactly as the engine's own search does. Limits stop it with
what it had explored.
"""

from __future__ import annotations

from collections import deque

from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.engine.core import SpaceSuccessors, search
from fsmcheck.engine.limits import Budget, Limits
from fsmcheck.engine.model import StateSpace
from fsmcheck.engine.search import explore

from ..compose.helpers import lights
from ..compose.test_composition_properties import systems

Graph = dict[int, list[tuple[str, int]]]


@st.composite
def graphs(draw: st.DrawFn) -> tuple[list[int], Graph]:
    n = draw(st.integers(1, 12))
    nodes = st.integers(0, n - 1)
    succ = {v: draw(st.lists(st.tuples(st.sampled_from("abc"), nodes), max_size=4))
            for v in range(n)}
    return draw(st.lists(nodes, min_size=1, max_size=3)), succ


class Provider:
    def __init__(self, initial: list[int], succ: Graph):
        self._initial, self.succ = initial, succ

    def initial(self) -> list[int]:
        return self._initial

    def successors(self, v: int) -> list[tuple[str, int]]:
        return self.succ[v]


def distances(initial: list[int], succ: Graph) -> dict[int, int]:
    dist = {v: 0 for v in initial}
    queue = deque(dist)
    while queue:
        v = queue.popleft()
        for _a, t in succ[v]:
            if t not in dist:
                dist[t] = dist[v] + 1
                queue.append(t)
    return dist


def follow(initial: list[int], succ: Graph, labels: list[str], start: int, end: int) -> bool:
    """Whether some path labelled ``labels`` leads from ``start`` to ``end``."""
    here = {start}
    for a in labels:
        here = {t for v in here for b, t in succ[v] if b == a}
    return start in initial and end in here


@settings(max_examples=200)
@given(graphs())
def test_breadth_first_finds_every_state_at_its_distance(g: tuple[list[int], Graph]) -> None:
    initial, succ = g
    w = search(Provider(initial, succ), Limits())
    dist = distances(initial, succ)
    assert w.complete and set(w.states) == set(dist)
    for i, v in enumerate(w.states):
        path = w.path(i)
        assert len(path) - 1 == dist[v]
        assert follow(initial, succ, w.labels_to(i), w.states[path[0]], v)
    assert w.depth == max(dist.values())
    assert w.steps == sum(len(succ[v]) for v in dist)


@settings(max_examples=200)
@given(graphs(), st.integers(0, 11))
def test_a_goal_is_found_at_its_shortest_distance(g: tuple[list[int], Graph],
                                                 target: int) -> None:
    initial, succ = g
    w = search(Provider(initial, succ), Limits(), goal=lambda v: v == target)
    dist = distances(initial, succ)
    if target not in dist:
        assert w.found is None and w.complete
        return
    assert w.found is not None and not w.complete and w.found.state == target
    labels = w.labels_to(w.found)
    assert len(labels) == dist[target]
    start = target if w.found.source < 0 else w.states[w.path(w.found.source)[0]]
    assert follow(initial, succ, labels, start, target)
    assert target not in w.index  # a hit is reported, not stored


def reference_dfs(initial: list[int], succ: Graph) -> tuple[list[int], list[int]]:
    pre: list[int] = []
    post: list[int] = []

    def visit(v: int) -> None:
        pre.append(v)
        for _a, t in succ[v]:
            if t not in pre:
                visit(t)
        post.append(v)

    for v in initial:
        if v not in pre:
            visit(v)
    return pre, post


@settings(max_examples=200)
@given(graphs())
def test_depth_first_is_a_recursive_depth_first_search(g: tuple[list[int], Graph]) -> None:
    initial, succ = g
    left: list[int] = []
    w = search(Provider(initial, succ), Limits(), order="depth", on_leave=left.append)
    pre, post = reference_dfs(initial, succ)
    assert w.complete and w.states == pre
    assert [w.states[i] for i in left] == post
    for i in range(w.count):  # each parent link is a step of the graph
        p = w.parent[i]
        if p >= 0:
            assert (w.label[i], w.states[i]) in succ[w.states[p]]


@settings(max_examples=40, deadline=None)
@given(systems())
def test_the_core_numbers_states_as_the_engine_does(system: object) -> None:
    space = StateSpace(system)  # type: ignore[arg-type]
    fast = explore(space, stop_on_violation=False, vector=False)
    w = search(SpaceSuccessors(space), Limits())
    assert list(w.states) == list(fast.states)
    assert list(w.parent) == list(fast.parent)
    assert w.depth == fast.depth
    assert w.steps == fast.transitions - fast.violations


def test_prune_skips_states_and_their_successors() -> None:
    succ: Graph = {0: [("a", 1), ("b", 2)], 1: [("a", 3)], 2: [("a", 3)], 3: []}
    w = search(Provider([0], succ), Limits(), prune=lambda v: v == 1)
    assert w.states == [0, 2, 3] and w.complete


def test_the_state_limit_stops_before_storing_one_more() -> None:
    succ: Graph = {v: [("a", v + 1)] for v in range(100)}
    succ[100] = []
    w = search(Provider([0], succ), Limits(max_states=10))
    assert w.count == 10 and w.limit == "max-states" and not w.complete
    assert w.statistics()["states"] == 10
    # Exactly at the limit with nothing more to store: complete.
    w = search(Provider([0], {0: [("a", 1)], 1: []}), Limits(max_states=2))
    assert w.complete and w.limit is None


def test_time_and_memory_limits_stop_the_walk() -> None:
    succ: Graph = {v: [("a", v + 1)] for v in range(100)}
    succ[100] = []
    for order in ("breadth", "depth"):
        w = search(Provider([0], succ), Limits(timeout=0.0), order=order)  # type: ignore[arg-type]
        assert w.limit == "timeout" and not w.complete and w.count >= 1
        w = search(Provider([0], succ), Limits(max_memory=1), order=order)  # type: ignore[arg-type]
        assert w.limit == "max-memory" and not w.complete
        assert w.statistics()["resident_memory"] > 1  # type: ignore[operator]


def test_a_budget_is_shared_between_phases() -> None:
    space = StateSpace(lights(2, 3).systems["Lights"])  # 81 states
    budget = Budget(Limits(max_states=50))
    first = explore(space, budget)
    assert first.limit == "max-states"
    # The limit was reached: a later phase of the same analysis stops at once.
    assert search(SpaceSuccessors(space), budget).limit is not None

"""The numpy expansion (frontier at a time) against the per-state search and a reference.

The per-state search is itself checked against a brute-force reference over the simulator
in ``tests/compose/test_composition_properties.py``; here the vector expansion must give
the *same search* (state numbering, parent links, transitions, depth, what stopped it)
on random systems, whatever the chunk size and visited set, and agree with the reference
on the reachable set and shortest distances. Counterexamples from it replay.
"""

from __future__ import annotations

import subprocess
import sys
from unittest import mock

import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.invariants import check_never
from fsmcheck.analyses.statespace import replayed, trace_to
from fsmcheck.engine import vector
from fsmcheck.engine.model import Edge, StateSpace
from fsmcheck.engine.predicate import compile_guard, compile_guard_array, compile_state_guard_array
from fsmcheck.engine.search import Limits, Search, expansion_of, explore, use_limits
from fsmcheck.lang.loader import load_text
from fsmcheck.model import expr as E
from fsmcheck.model.system import System

from ..compose.helpers import lights, lights_text
from ..compose.test_composition_properties import (
    _holds_on_state,
    properties,
    reference,
    systems,
)

# Hypothesis's explain phase trips over these strategies' variable-length draws.
PHASES = tuple(p for p in Phase if p != Phase.explain)
# Chunks that split levels, or not (at most this many states, about as many reactions).
settings_ = st.sampled_from([1, 2, 7, vector.CHUNK])
# a byte per possible state, a bit per possible state, or sorted arrays
visited_sets = st.sampled_from([(vector.BYTEMAP_STATES, vector.BITMAP_BITS),
                                (0, vector.BITMAP_BITS), (0, 0)])


def same(a: Search, b: Search) -> None:
    assert list(a.states) == list(b.states)
    assert list(a.parent) == list(b.parent)
    assert (a.transitions, a.depth, a.complete, a.limit, a.violations) == \
        (b.transitions, b.depth, b.complete, b.limit, b.violations)
    fa, fb = a.found, b.found
    assert (fa is None) == (fb is None)
    if fa is not None and fb is not None:
        assert (fa.index, fa.reason, fa.edge) == (fb.index, fb.reason, fb.edge)


def both(space: StateSpace, chunk: int, visited: tuple[int, int],
         **kw: object) -> tuple[Search, Search]:
    plain = explore(space, vector=False, **kw)  # type: ignore[arg-type]
    with mock.patch.object(vector, "CHUNK", chunk), \
            mock.patch.object(vector, "EDGES", chunk), \
            mock.patch.object(vector, "BYTEMAP_STATES", visited[0]), \
            mock.patch.object(vector, "BITMAP_BITS", visited[1]), \
            mock.patch.object(vector._Column, "BLOCK", 4):  # states span storage blocks
        fast = explore(space, vector=True, **kw)  # type: ignore[arg-type]
    at_start = fast.found is not None and fast.parent[fast.found.index] == -1 \
        and fast.found.edge is None
    if expansion_of(space) == "vector (numpy)" and not at_start:  # a goal at an initial
        assert fast.engine.startswith("vector")  # state stops the search before it starts
    return plain, fast


@settings(max_examples=80, deadline=None, phases=PHASES)
@given(systems(), settings_, visited_sets, st.booleans())
def test_vector_search_is_the_per_state_search(system: System, chunk: int, visited: tuple[int, int],
                                               stop: bool) -> None:
    space = StateSpace(system)
    plain, fast = both(space, chunk, visited, stop_on_violation=stop)
    same(plain, fast)
    if fast.found is None:
        ref = reference(system)
        assert fast.complete
        # The same reachable set, each state at its shortest distance.
        for j, code in enumerate(fast.states):
            local = tuple(c.decode(x) for c, x in
                          zip(space.components, space.unpack(code), strict=True))
            assert ref.dist[local] == len(fast.path(j)) - 1
            assert fast.index[code] == j
        assert fast.count == len(ref.dist)
        # Every reference reaction (state, input symbol) is covered by one engine edge per
        # reaction: the engine's cube count weighted by the symbols each cube stands for.
        weighted = sum(1 << (len(system.inputs) - bin(e.care & space.input_mask).count("1"))
                       for code in fast.states for e in space.edges(code))
        assert weighted == len(ref.edges)
    elif fast.found.reason == "violation":
        trace = replayed(system, trace_to(fast, fast.found.index, fast.found.edge))
        assert trace.blocked is not None


@settings(max_examples=60, deadline=None, phases=PHASES)
@given(st.data(), settings_, visited_sets)
def test_state_goals_give_the_shortest_counterexample(data: st.DataObject, chunk: int,
                                                      visited: tuple[int, int]) -> None:
    system = data.draw(systems())
    g = data.draw(properties(system).filter(lambda p: not E.signals_of(p)))
    space = StateSpace(system)
    test = compile_guard(g, space)
    goal = lambda code: test(space.unpack(code), 0)  # noqa: E731
    plain, fast = both(space, chunk, visited, stop_on_violation=False, state_goal=goal)
    same(plain, fast)
    _plain, arrays = both(space, chunk, visited, stop_on_violation=False, state_goal=goal,
                          state_goal_array=compile_state_guard_array(g, space))
    same(plain, arrays)
    ref = reference(system)
    hits = [d for s, d in ref.dist.items() if _holds_on_state(g, s, system)]
    assert (fast.found is not None) == bool(hits)
    if fast.found is not None:
        trace = replayed(system, trace_to(fast, fast.found.index))
        assert len(trace.steps) == min(hits)


@settings(max_examples=60, deadline=None, phases=PHASES)
@given(st.data(), settings_, visited_sets, st.booleans())
def test_edge_goals_give_the_same_search(data: st.DataObject, chunk: int, visited: tuple[int, int],
                                         stop: bool) -> None:
    system = data.draw(systems())
    g = data.draw(properties(system))
    space = StateSpace(system, E.signals_of(g))
    test = compile_guard(g, space)
    mask = space.input_mask

    def goal(code: int, e: Edge) -> bool:
        bits = (e.value & e.care & mask) | (e.outputs & space.visible_mask)
        return e.target is not None and test(space.unpack(code), bits)

    plain, fast = both(space, chunk, visited, stop_on_violation=stop, edge_goal=goal,
                       edge_goal_array=compile_guard_array(g, space))
    same(plain, fast)
    if fast.found is not None and fast.found.reason == "goal":
        replayed(system, trace_to(fast, fast.found.index, fast.found.edge))


@settings(max_examples=40, deadline=None, phases=PHASES)
@given(systems(), settings_, st.integers(1, 30))
def test_state_limit_stops_where_the_per_state_search_stops(system: System, chunk: int,
                                                            limit: int) -> None:
    space = StateSpace(system)
    plain, fast = both(space, chunk, (vector.BYTEMAP_STATES, vector.BITMAP_BITS),
                       stop_on_violation=False, limits=Limits(max_states=limit))
    same(plain, fast)


@pytest.mark.parametrize(("n", "k"), [(2, 3), (3, 8)])
def test_lights_reach_3k_to_the_n_states_on_both_expansions(n: int, k: int) -> None:
    space = StateSpace(lights(n, k).systems["Lights"])
    plain, fast = both(space, 5, (0, 0))
    same(plain, fast)
    assert fast.count == (3 * k) ** n and fast.complete
    assert fast.memory > 0
    if fast.count > 10_000:  # past the tables' fixed cost: 8 + 4 bytes and the visited set
        assert fast.bytes_per_state < 40


def test_large_searches_switch_to_numpy_and_say_so() -> None:
    space = StateSpace(lights(3, 8).systems["Lights"])  # 13,824 states
    with mock.patch("fsmcheck.engine.search.SWITCH_AT", 1000):
        s = explore(space)
    assert s.engine.startswith("vector") and s.count == 13_824
    small = StateSpace(lights(2, 3).systems["Lights"])  # 81 states: below the threshold
    assert explore(small).engine == "per-state"
    assert expansion_of(space) == "vector (numpy)"
    asynchronous = load_text("""machine A {
        input a
        output x
        initial s
        s -> s when a / x
        s -> s else
    }
    system S {
        compose async A, second = A(a -> b, x -> y)
    }
    """).systems["S"]
    assert explore(StateSpace(asynchronous), vector=True).engine == "per-state"
    assert expansion_of(StateSpace(asynchronous)).startswith("per-state (interleaving")


@pytest.mark.parametrize("signals", [False, True])
def test_never_on_the_vector_path_replays(signals: bool) -> None:
    system = lights(3, 6).systems["Lights"]
    g: E.Expr = E.And(tuple(E.Signal(f"sigG{i}") if signals else E.InState("green", f"l{i}")
                            for i in (1, 2, 3)))
    with mock.patch("fsmcheck.engine.search.SWITCH_AT", 100):
        fast = check_never(system, g)
    with mock.patch("fsmcheck.engine.search.SWITCH_AT", 10**9):
        plain = check_never(system, g)
    assert fast.status == plain.status == "fails"
    assert fast.counterexample == plain.counterexample  # both replayed by check_never
    assert fast.message == plain.message


def test_memory_limit_stops_the_search_unknown() -> None:
    system = lights(3, 8).systems["Lights"]
    space = StateSpace(system)
    for v in (True, False):
        s = explore(space, Limits(max_memory=64_000), vector=v)
        assert s.limit == "max-memory" and not s.complete
        assert 0 < s.count < 13_824
    with use_limits(Limits(max_memory=64_000)):
        r = check_never(system, E.InState("nowhere", "l1"))
    assert r.status == "unknown" and "--max-memory" in r.message


def test_cli_max_memory_exits_3_with_statistics(tmp_path: object) -> None:
    from pathlib import Path

    assert isinstance(tmp_path, Path)
    f = tmp_path / "lights.fsm"
    f.write_text(lights_text(3, 8))
    r = subprocess.run([sys.executable, "-m", "fsmcheck", "info", str(f), "Lights",
                        "--max-memory", "64K"], capture_output=True, text=True, check=False)
    assert r.returncode == 3, r.stderr
    assert "stopped by max-memory" in r.stdout
    r = subprocess.run([sys.executable, "-m", "fsmcheck", "info", str(f), "Lights",
                        "--max-memory", "lots"], capture_output=True, text=True, check=False)
    assert r.returncode == 2 and "--max-memory" in r.stderr

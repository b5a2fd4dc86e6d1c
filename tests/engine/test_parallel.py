"""The partitioned search (fsmcheck/engine/parallel.py) against the single search.

The single search (``explore``) is itself checked against brute force in
``tests/engine/test_vector.py`` and ``tests/compose/test_composition_properties.py``.
Here the partitioned search must make the *same search* on 1, 2, 3 and 4 partitions
(simulated in this process, and forked worker processes): the same state count,
reactions, depth, range violations, limit and found goal, and the same path to it, state
by state; the verdicts and counterexamples of the checks that use it are the ones of
the single search, replayed through the simulator.
"""

from __future__ import annotations

import pytest
from hypothesis import Phase, assume, given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.info import describe
from fsmcheck.analyses.invariants import check_always, check_never, check_reachable
from fsmcheck.analyses.statespace import replayed, trace_to
from fsmcheck.engine.dask_cluster import DaskCluster
from fsmcheck.engine.limits import Limits
from fsmcheck.engine.model import Edge, StateSpace
from fsmcheck.engine.parallel import explore_partitioned, owner, owners
from fsmcheck.engine.predicate import compile_guard, compile_guard_array, compile_state_guard_array
from fsmcheck.engine.search import Search, expansion_of, explore
from fsmcheck.engine.workers import Workers, use_workers
from fsmcheck.lang.loader import load_text
from fsmcheck.model import expr as E
from fsmcheck.model.system import System
from fsmcheck.strategies import machines

from ..compose.helpers import lights
from ..compose.test_composition_properties import properties, systems

PHASES = tuple(p for p in Phase if p != Phase.explain)
simulated = st.integers(1, 4)


def same(single: Search, parted: Search) -> None:
    """The partitioned search found what the single one found, the same way."""
    assert (parted.count, parted.transitions, parted.depth, parted.complete, parted.limit,
            parted.violations) == (single.count, single.transitions, single.depth,
                                   single.complete, single.limit, single.violations)
    fa, fb = single.found, parted.found
    assert (fa is None) == (fb is None)
    if fa is not None and fb is not None:
        assert (fa.reason, fa.edge) == (fb.reason, fb.edge)
        path = [single.states[i] for i in single.path(fa.index)]
        assert list(parted.states) == path
        assert [parted.states[i] for i in parted.path(fb.index)] == path


def drawn(space: StateSpace) -> StateSpace:
    """A drawn space that the partitioned search takes (not asynchronous, no feedback
    loops: the numpy expansion); hypothesis draws another one otherwise."""
    assume(expansion_of(space) == "vector (numpy)")
    return space


def compare(space: StateSpace, parts: int, where: object = "simulated", **kw: object
            ) -> Search:
    assert expansion_of(space) == "vector (numpy)", "the partitioned search needs it"
    single = explore(space, vector=True,  # type: ignore[arg-type]
                     **{k: v for k, v in kw.items() if k != "shared"})
    parted = explore_partitioned(space, parts=parts, where=where, **kw)  # type: ignore[arg-type]
    same(single, parted)
    return parted


def test_owners_spread_codes_and_agree_with_one_code() -> None:
    import numpy as np

    codes = np.arange(10_000, dtype=np.int64)
    got = owners(codes, 4)
    assert [int(x) for x in got[:50]] == [owner(c, 4) for c in range(50)]
    assert min(np.bincount(got, minlength=4)) > 2_000  # no partition is starved


@settings(max_examples=30, deadline=None, phases=PHASES)
@given(systems(), simulated, st.booleans())
def test_partitioned_exploration_is_the_single_search(system: System, parts: int,
                                                      stop: bool) -> None:
    space = drawn(StateSpace(system))
    s = compare(space, parts, stop_on_violation=stop)
    if s.found is not None:  # a range violation: the counterexample replays, blocked
        trace = replayed(system, trace_to(s, s.found.index, s.found.edge))
        assert trace.blocked is not None


@settings(max_examples=30, deadline=None, phases=PHASES)
@given(st.data(), simulated, st.booleans())
def test_partitioned_goals_are_the_single_search_goals(data: st.DataObject, parts: int,
                                                       stop: bool) -> None:
    system = data.draw(systems())
    g = data.draw(properties(system))
    if E.signals_of(g):  # a property of reactions: an edge goal
        space = drawn(StateSpace(system, E.signals_of(g)))
        test = compile_guard(g, space)

        def goal(code: int, e: Edge) -> bool:
            bits = (e.value & e.care & space.input_mask) | (e.outputs & space.visible_mask)
            return e.target is not None and test(space.unpack(code), bits)

        s = compare(space, parts, stop_on_violation=stop, edge_goal=goal,
                    edge_goal_array=compile_guard_array(g, space))
    else:
        space = drawn(StateSpace(system))
        test = compile_guard(g, space)
        s = compare(space, parts, stop_on_violation=stop,
                    state_goal=lambda code: test(space.unpack(code), 0),
                    state_goal_array=compile_state_guard_array(g, space))
    if s.found is not None:
        replayed(system, trace_to(s, s.found.index, s.found.edge))


@settings(max_examples=25, deadline=None, phases=PHASES)
@given(systems(), simulated, st.integers(1, 30))
def test_partitioned_state_limit_stops_where_the_single_search_stops(
        system: System, parts: int, limit: int) -> None:
    compare(drawn(StateSpace(system)), parts, stop_on_violation=False,
            limits=Limits(max_states=limit))


@settings(max_examples=15, deadline=None, phases=PHASES)
@given(machines(max_states=4, variables=True), simulated)
def test_partitioned_exploration_of_generated_machines(machine: object, parts: int) -> None:
    space = drawn(StateSpace(machine))  # type: ignore[arg-type]
    compare(space, parts, stop_on_violation=False)


SEVERAL_INITIAL = """
machine Counter {
    input go
    output done
    var n : 0..5 = 0
    initial a, b
    a -> b when go / done do n := n + 1
    a -> a else
    b -> a when go && n < 5 do n := n + 1
    b -> b else
}
system Two {
    compose first = Counter, second = Counter(go -> go2, done -> done2)
}
"""


# Level 1 is eight states, cut in slices between the workers; every one of them leads
# to `z` (and to its own `y` states): the workers meet `z` in several slices at once.
def _cube(k: int) -> str:
    return " && ".join(("" if k >> b & 1 else "!") + v for b, v in enumerate("pqr"))


FAN = "machine Fan {\n    input p, q, r\n    output o\n    initial i\n" + "".join(
    f"    i -> a{k} when {_cube(k)}\n" for k in range(8)) + "".join(
    f"    a{k} -> z when p / o\n    a{k} -> y{k} when !p\n    y{k} -> z\n" for k in range(8)) + \
    "    z -> i when p && q\n    z -> z else\n}\n"


def test_workers_that_meet_the_same_state_store_it_once_where_it_is_first_met() -> None:
    space = StateSpace(load_text(FAN).machines["Fan"])
    z = compile_guard(E.InState("z"), space)
    for parts in (2, 3, 4):
        s = compare(space, parts, "processes")
        assert s.count == 18 and "shared memory" in s.engine
        compare(space, parts, "processes", shared=False)
        s = compare(space, parts, "processes",
                    state_goal=lambda code: z(space.unpack(code), 0),
                    state_goal_array=compile_state_guard_array(E.InState("z"), space))
        assert s.found is not None and s.depth == 2
        for limit in (2, 9, 12, 17):
            compare(space, parts, "processes", limits=Limits(max_states=limit))
    # Two initial states and a state limit of 1: the search stops after the first state;
    # with three workers, the first worker's slice is empty and must not decide it.
    two = StateSpace(load_text("machine Two {\n    input x\n    initial a, b\n"
                               "    a -> b when x\n    a -> a else\n    b -> a when x\n"
                               "    b -> b else\n}\n").machines["Two"])
    for parts in (2, 3, 4):
        compare(two, parts, "processes", limits=Limits(max_states=1))


@pytest.mark.parametrize(("parts", "shared"), [(1, None), (2, True), (4, True), (2, False),
                                               (4, False)])
def test_worker_processes_give_the_single_search(parts: int, shared: bool) -> None:
    """Forked worker processes, sharing memory or owning states: a complete search, a
    goal at depth > 1, a range violation, a state limit, several initial states."""
    space = StateSpace(lights(3, 4).systems["Lights"])
    s = compare(space, parts, "processes", shared=shared)
    assert ("shared memory" in s.engine) == (bool(shared) and parts > 1)
    assert s.count == 12 ** 3 and s.complete
    assert s.parallel is not None and len(s.parallel["worker_memory"]) == parts
    assert len(s.parallel["levels"]) == s.depth + 1
    green = E.And(tuple(E.InState("green", f"l{i}") for i in (1, 2, 3)))
    goal = compile_guard(green, space)
    s = compare(space, parts, "processes", shared=shared,
                state_goal=lambda code: goal(space.unpack(code), 0),
                state_goal_array=compile_state_guard_array(green, space))
    assert s.found is not None and s.depth > 1
    compare(space, parts, "processes", shared=shared, limits=Limits(max_states=500))
    two = StateSpace(load_text(SEVERAL_INITIAL).systems["Two"])
    assert len(two.initial()) == 4
    compare(two, parts, "processes", shared=shared)  # the counter leaves its range
    compare(two, parts, "processes", shared=shared, stop_on_violation=False)


# The shared-memory search on drawn systems: its slices, chain and cuts are its own code,
# not the owners' partitions that the simulated tests above check.
processes = st.integers(2, 3)


@settings(max_examples=20, deadline=None, phases=PHASES)
@given(st.data(), processes, st.booleans(), st.sampled_from([None, 1, 2, 5, 30]))
def test_shared_memory_search_is_the_single_search(data: st.DataObject, parts: int,
                                                   stop: bool, limit: int | None) -> None:
    system = data.draw(systems())
    g = data.draw(properties(system))
    limits = Limits(max_states=limit)
    kind = data.draw(st.sampled_from(["none", "goal"]))
    if kind == "goal" and E.signals_of(g):
        space = drawn(StateSpace(system, E.signals_of(g)))
        test = compile_guard(g, space)

        def goal(code: int, e: Edge) -> bool:
            bits = (e.value & e.care & space.input_mask) | (e.outputs & space.visible_mask)
            return e.target is not None and test(space.unpack(code), bits)

        s = compare(space, parts, "processes", stop_on_violation=stop, limits=limits,
                    edge_goal=goal, edge_goal_array=compile_guard_array(g, space))
    elif kind == "goal":
        space = drawn(StateSpace(system))
        test = compile_guard(g, space)
        s = compare(space, parts, "processes", stop_on_violation=stop, limits=limits,
                    state_goal=lambda code: test(space.unpack(code), 0),
                    state_goal_array=compile_state_guard_array(g, space))
    else:
        space = drawn(StateSpace(system))
        s = compare(space, parts, "processes", stop_on_violation=stop, limits=limits)
    # (a goal among the initial states is found before any worker starts)
    assert "shared memory" in s.engine or (s.found is not None and len(s.states) == 1)
    if s.found is not None:
        replayed(system, trace_to(s, s.found.index, s.found.edge))


def test_checks_on_workers_give_the_single_verdicts_and_counterexamples() -> None:
    system = lights(3, 4).systems["Lights"]
    both = E.And((E.Signal("sigG1"), E.Signal("sigG2")))
    green = E.And((E.InState("green", "l1"), E.InState("yellow", "l2")))
    two = load_text(SEVERAL_INITIAL).systems["Two"]
    checks = [lambda: check_never(system, both), lambda: check_always(system, E.negate(green)),
              lambda: check_reachable(system, green), lambda: check_never(two, E.Const(False)),
              lambda: check_never(system, both, Limits(max_states=300))]
    for run in checks:
        single = run()
        with use_workers(Workers(2)):
            parted = run()
        assert (parted.status, parted.message, parted.counterexample) == \
            (single.status, single.message, single.counterexample)
        assert parted.statistics is not None and "parallel" in parted.statistics
    with use_workers(Workers(2)):
        info = describe(system)
    # (3K)^N states, (3K+1)^N reactions (benchmarks/bench_lights.py), the single depth
    assert (info.reachable, info.transitions, info.diameter) == \
        (12 ** 3, 13 ** 3, describe(system).diameter)
    assert info.parallel is not None and info.engine.startswith("partitioned (2")


def test_auto_workers_keep_small_spaces_on_one_worker() -> None:
    system = lights(2, 3).systems["Lights"]
    workers = Workers(2, auto=True)
    with use_workers(workers):
        r = check_never(system, E.Signal("sigG1"))
    assert r.statistics is None and workers.used == []
    # auto (the command line's default): spaces of 10^6 to 2^26 packed states, the
    # shared-memory search's; explicit counts take every space
    assert [workers.wanted(n) for n in (10**6 - 1, 10**6, 1 << 26, (1 << 26) + 1)] == \
        [False, True, True, False]
    assert Workers(2).wanted(1) and Workers(2).wanted(1 << 40) and not Workers(1).wanted(10**7)


def test_dask_workers_give_the_single_search(dask_cluster: DaskCluster) -> None:
    """A LocalCluster of 2 workers: a complete search, a goal at depth > 1, a range
    violation, a state limit, several initial states (models with few levels: each
    level is a few round trips to the workers)."""
    space = StateSpace(lights(2, 3).systems["Lights"])
    s = compare(space, 2, dask_cluster)
    assert s.count == 9 ** 2 and s.complete and s.engine.startswith("partitioned (2 Dask")
    assert s.parallel is not None and s.parallel["bytes_exchanged"] > 0
    green = E.And((E.InState("green", "l1"), E.InState("yellow", "l2")))
    goal = compile_guard(green, space)
    s = compare(space, 2, dask_cluster, state_goal=lambda code: goal(space.unpack(code), 0),
                state_goal_array=compile_state_guard_array(green, space))
    assert s.found is not None and s.depth > 1
    compare(space, 2, dask_cluster, limits=Limits(max_states=30))
    two = StateSpace(load_text(SEVERAL_INITIAL).systems["Two"])
    s = compare(two, 2, dask_cluster)
    assert s.found is not None and s.found.reason == "violation"


def test_chunks_too_large_for_a_slot_are_expanded_again_by_the_driver() -> None:
    """The shared-memory search's workers write each chunk back through a slot of
    CAPACITY entries; a chunk with more new states (here every one, CAPACITY being 3) is
    expanded again by the driver, and the search is still the single search. Small
    chunks (CHUNK 64) give the workers many, a level at a time and ahead of the merge."""
    from unittest import mock

    from fsmcheck.engine import shared

    space = StateSpace(lights(3, 4).systems["Lights"])
    green = E.And(tuple(E.InState("green", f"l{i}") for i in (1, 2, 3)))
    goal = compile_guard(green, space)
    with mock.patch.object(shared, "CHUNK", 64), mock.patch.object(shared, "CAPACITY", 3):
        for parts in (2, 3):
            s = compare(space, parts, "processes")
            assert s.complete and "shared memory" in s.engine
            assert sum(x["bytes"] for x in s.parallel["levels"]) > 0  # type: ignore[index]
            compare(space, parts, "processes", limits=Limits(max_states=700))
            s = compare(space, parts, "processes",
                        state_goal=lambda code: goal(space.unpack(code), 0),
                        state_goal_array=compile_state_guard_array(green, space))
            assert s.found is not None


def test_a_limit_met_in_a_chunk_ahead_ends_the_search_when_the_merge_reaches_it() -> None:
    """A memory limit reached while a chunk is expanded (here: any chunk holding the
    state ``x``, by a patched expansion, in the workers as in the driver) ends the
    search when the merge comes to that chunk, not before: every state before ``x`` is
    expanded by then (x's own number is the count of states stored before it)."""
    from unittest import mock

    from fsmcheck.engine import shared, vector
    from fsmcheck.engine.limits import Budget

    space = StateSpace(lights(3, 4).systems["Lights"])
    full = explore(space, vector=True)
    x = full.states[1000]
    before = sum(len(list(space.edges(full.states[i]))) for i in range(1000 - 64))
    real = vector.expand_chunk

    def tight(expand: object, fresh: object, frontier: object, *a: object,
              **kw: object) -> object:
        if x in frontier.tolist():  # type: ignore[attr-defined]
            raise Budget(Limits()).stop("max-memory")
        return real(expand, fresh, frontier, *a, **kw)  # type: ignore[arg-type]

    with mock.patch.object(shared, "CHUNK", 64), mock.patch.object(shared, "expand_chunk", tight):
        for parts in (2, 3):
            s = explore_partitioned(space, parts=parts, where="processes")
            assert s.limit == "max-memory" and not s.complete and s.found is None
            assert 1000 < s.count < full.count  # x's chunk and those after: not expanded
            # every state of the chunks before x's (at most 64 states long) was expanded
            assert s.transitions >= before

"""The state-space engine: encoding, successor tables, breadth-first search, limits."""

from __future__ import annotations

import itertools

import pytest

from fsmcheck.engine.component import VIOLATION, Component
from fsmcheck.engine.model import StateSpace
from fsmcheck.engine.search import Limits, current_limits, explore, use_limits
from fsmcheck.lang.loader import load_file, load_text

from ..compose.helpers import lights
from ..conftest import SPECS


def test_traffic_light_has_three_reachable_states() -> None:
    m = load_file(SPECS / "traffic_light.fsm").machine("TrafficLight")
    s = explore(StateSpace(m))
    assert s.complete and s.count == 3
    # red splits on timeR, then isCar (3 cubes: !timeR, timeR && !isCar to red, timeR &&
    # isCar to green); green and yellow read one signal each (2 cubes).
    assert s.transitions == 3 + 2 + 2
    assert s.depth == 2


def test_cubes_split_only_on_what_the_guards_distinguish() -> None:
    m = load_text("""machine M {
        input a, b, c, d, e, f, g, h
        var k : 0..3 = 1
        var on : bool = false
        initial s
        s -> s when a && k == 1 / x do on := h
        s -> s when !a && (b || k > 2)
        s -> s else
        output x
    }""").machine("M")
    c = Component(m, {s: i for i, s in enumerate("abcdefghx")})
    rows = c.cubes(c.initial_codes()[0])
    # k == 1 leaves a (and h, read by the assignment when a holds) and b: 4 cubes, not 2^8.
    assert sorted((care, value) for care, value, _r in rows) == [
        (0b00000011, 0b00000000), (0b00000011, 0b00000010),
        (0b10000001, 0b00000001), (0b10000001, 0b10000001)]
    for _care, value, reactions in rows:
        assert len(reactions) == 1
        if value & 1:
            (r,) = reactions
            assert c.decode(r.target)[1] == (("k", 1), ("on", bool(value & 0b10000000)))


def test_component_encoding_round_trips_every_local_state() -> None:
    m = load_text("""machine M {
        input go
        var n : -2..3 = 0
        var b : bool = true
        initial a
        a -> b when go do n := n + 1, b := !b
        b -> a
    }""").machine("M")
    c = Component(m, {"go": 0})
    assert c.size == 2 * 6 * 2
    seen = set()
    for code in range(c.size):
        mode, vals = c.decode(code)
        assert c.encode(mode, vals) == code
        seen.add((mode, vals))
    assert len(seen) == c.size
    assert c.decode(c.initial_codes()[0]) == ("a", (("n", 0), ("b", True)))


def test_successor_table_is_per_cube_and_marks_range_violations() -> None:
    m = load_text("""machine M {
        input go
        var n : 0..1 = 1
        initial a
        a -> a when go do n := n + 1
        a -> a else
    }""").machine("M")
    c = Component(m, {"go": 0})
    rows = c.cubes(c.initial_codes()[0])
    assert [(care, value) for care, value, _r in rows] == [(1, 0), (1, 1)]
    (r_absent,), (r_go,) = (rs for _c, _v, rs in rows)
    assert r_absent.target == c.initial_codes()[0]
    assert r_go.target == VIOLATION and r_go.violation is not None
    assert "n := 2 leaves the range 0..1" in r_go.violation
    assert c.cubes(c.initial_codes()[0]) is rows  # built once


@pytest.mark.parametrize(("n", "k"), [(1, 1), (1, 4), (2, 2), (2, 3), (3, 2)])
def test_lights_reach_exactly_3k_to_the_n_states(n: int, k: int) -> None:
    space = StateSpace(lights(n, k).systems["Lights"])
    s = explore(space)
    assert s.complete
    assert s.count == (3 * k) ** n


def test_search_is_breadth_first_and_paths_are_shortest() -> None:
    space = StateSpace(lights(1, 3).systems["Lights"])
    s = explore(space)
    depths = [len(s.path(i)) - 1 for i in range(s.count)]
    assert depths == sorted(depths)
    assert max(depths) == s.depth
    for i in range(1, s.count):
        path = s.path(i)
        for a, b in itertools.pairwise(path):
            assert s.edge_between(a, b).target == s.states[b]


def test_max_states_stops_the_search_as_incomplete() -> None:
    space = StateSpace(lights(2, 3).systems["Lights"])
    s = explore(space, Limits(max_states=10))
    assert not s.complete and s.limit == "max-states"
    assert 10 <= s.count < 81


def test_timeout_stops_the_search_and_progress_is_reported() -> None:
    space = StateSpace(lights(3, 4).systems["Lights"])  # 1,728 states
    reports: list[tuple[int, int, float]] = []
    s = explore(space, Limits(timeout=0.0, progress=lambda *a: reports.append(a),
                              progress_every=0.0))
    assert s.limit == "timeout" and not s.complete
    assert reports and reports[0][0] >= 128  # checked every 128 states expanded


def test_progress_says_what_the_work_knows_and_never_a_made_up_zero() -> None:
    """A pulse inside a search's chunk knows the states, not the depth: the depth the
    search gave last goes with them. Work that gives no state count (a table being
    built, a solver's unrolling) reports no states, and a depth only when it gives one;
    none of them reports 0 states or depth 0 it did not say."""
    from fsmcheck.engine.limits import Budget

    reports: list[tuple[int | None, int | None]] = []
    b = Budget(Limits(progress=lambda n, d, _s: reports.append((n, d)), progress_every=0.0))
    b.tick(10, 3)
    b.tick(20)  # a pulse while a chunk at depth 3 is expanded
    b.require()  # a table being built: nothing known
    b.tick(None, 7)  # a bounded unrolling at depth 7
    b.check(40)
    assert reports == [(10, 3), (20, 3), (None, None), (None, 7), (40, 7)]


def test_limits_are_set_for_a_block() -> None:
    assert current_limits().max_states is None
    with use_limits(Limits(max_states=5)):
        assert current_limits().max_states == 5
    assert current_limits().max_states is None

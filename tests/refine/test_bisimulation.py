"""Partition refinement against a naive fixpoint, equivalence evidence, minimise."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.bisimulation import check_bisimulation
from fsmcheck.analyses.minimise import minimise
from fsmcheck.analyses.partition import coarsest_bisimulation
from fsmcheck.analyses.simulate import is_trace
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.fsm_text import to_fsm_text, without_lines
from fsmcheck.model.machine import Machine

from ..conftest import SPECS
from .strategies import machines


def naive_bisimulation(n: int, edges: list[tuple[int, int, int]]) -> list[int]:
    """Signature refinement to a fixpoint: O(n m) per round, obviously right."""
    block = [0] * n
    while True:
        sig = [(block[x], frozenset((a, block[y]) for s, a, y in edges if s == x))
               for x in range(n)]
        ids: dict[object, int] = {}
        new = [ids.setdefault(s, len(ids)) for s in sig]
        if len(set(new)) == len(set(block)):
            return new
        block = new


@st.composite
def labelled_graphs(draw: st.DrawFn) -> tuple[int, list[tuple[int, int, int]]]:
    n = draw(st.integers(1, 9))
    edges = draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, 2),
                                    st.integers(0, n - 1)), max_size=3 * n, unique=True))
    return n, edges


def _same_partition(a: list[int], b: list[int]) -> bool:
    return all((a[i] == a[j]) == (b[i] == b[j]) for i in range(len(a)) for j in range(len(a)))


@settings(max_examples=300)
@given(labelled_graphs())
def test_paige_tarjan_agrees_with_the_naive_fixpoint(g: tuple[int, list[tuple[int, int, int]]]
                                                     ) -> None:
    n, edges = g
    assert _same_partition(coarsest_bisimulation(n, edges), naive_bisimulation(n, edges))


def test_seed_machines_are_not_bisimilar_with_a_replayed_trace() -> None:
    tl = load_file(SPECS / "traffic_light.fsm").machine("TrafficLight")
    lo = load_file(SPECS / "light_order.fsm").machine("LightOrder")
    r = check_bisimulation(tl, lo)
    assert r.status == "fails" and r.counterexample is not None
    assert r.trace_of == "LightOrder"
    assert r.counterexample.seed_notation() == "(absent, red, {sigG})"
    assert is_trace(lo, r.counterexample) is None


def test_same_behaviors_different_branching() -> None:
    spec = load_text("""
machine Early {
    input go
    output a, b, c
    initial s
    s -> t / a
    t -> u / b
    t -> v / c
    u -> u
    v -> v
}
machine Late {
    input go
    output a, b, c
    initial s
    s -> t / a
    s -> w / a
    t -> u / b
    w -> v / c
    u -> u
    v -> v
}""")
    early, late = spec.machine("Early"), spec.machine("Late")
    assert check_bisimulation(early, late).status == "fails"
    r = check_bisimulation(early, late)
    assert "same behaviors" in r.message and r.counterexample is not None
    m = early if r.trace_of == "Early" else late
    assert is_trace(m, r.counterexample) is None


def test_signal_mismatch_is_named() -> None:
    spec = load_text("""
machine A {
    input x
    initial s
    s -> s
}
machine B {
    input y
    initial s
    s -> s
}""")
    r = check_bisimulation(spec.machine("A"), spec.machine("B"))
    assert r.status == "fails" and "input 'x' of A is not an input of B" in r.message


def test_minimise_merges_and_drops_unreachable() -> None:
    m = load_text("""
machine Redundant {
    input t
    output on
    states a, b, c, dead
    initial a
    a -> b when t / on
    a -> a else
    b -> c when t / on
    b -> b else
    c -> b when t / on
    c -> c else
    dead -> a
}""").machine("Redundant")
    r = minimise(m)
    assert r.classes == (("a", "b", "c"),)
    assert r.unreachable == ("dead",)
    assert r.machine.states == ("a",)
    text = to_fsm_text(r.machine)
    back = load_text(text).machine("Redundant")
    assert without_lines(back) == without_lines(r.machine)
    assert check_bisimulation(m, back).holds


def test_minimise_keeps_the_seed_traffic_light() -> None:
    tl = load_file(SPECS / "traffic_light.fsm").machine("TrafficLight")
    r = minimise(tl)
    assert without_lines(r.machine) == without_lines(tl)
    cars = load_file(SPECS / "cars.fsm").machine("Cars")
    assert minimise(cars).classes == (("noCar", "car"),)


@settings(max_examples=200)
@given(machines(name="A"), machines(name="B"))
def test_signature_refinement_agrees_with_paige_tarjan(a: Machine, b: Machine) -> None:
    """The fallback for guard-rich machines gives the same partition as the labels."""
    from fsmcheck.analyses import partition as bisim
    from fsmcheck.analyses.refinement import CubeTable

    ta, tb = CubeTable(a, a.inputs), CubeTable(b, a.inputs)
    members = [(0, s) for s in range(len(a.states))] + [(1, s) for s in range(len(b.states))]
    labelled = bisim.bisimulation_blocks([ta, tb], members)
    saved = bisim.MAX_REGIONS
    bisim.MAX_REGIONS = 0
    try:
        signatures = bisim.bisimulation_blocks([ta, tb], members)
    finally:
        bisim.MAX_REGIONS = saved
    assert _same_partition(labelled, signatures)

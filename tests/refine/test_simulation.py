"""The greatest simulation relation and its failure evidence."""

from __future__ import annotations

from fsmcheck.analyses.simulate import is_trace, reactions
from fsmcheck.analyses.simulation import check_simulation
from fsmcheck.lang.loader import load_file, load_text

from ..conftest import SPECS


def test_light_order_simulates_the_traffic_light() -> None:
    tl = load_file(SPECS / "traffic_light.fsm").machine("TrafficLight")
    lo = load_file(SPECS / "light_order.fsm").machine("LightOrder")
    r = check_simulation(tl, lo, all_pairs=True)
    assert r.holds
    assert r.relation == {("red", "red"), ("green", "green"), ("yellow", "yellow")}


def test_failure_names_the_pair_and_the_unmatched_move() -> None:
    tl = load_file(SPECS / "traffic_light.fsm").machine("TrafficLight")
    lo = load_file(SPECS / "light_order.fsm").machine("LightOrder")
    r = check_simulation(lo, tl)
    assert r.status == "fails" and r.counterexample is not None
    assert r.pair == ("red", "red")
    assert r.counterexample.seed_notation() == "(absent, red, {sigG})"
    assert is_trace(lo, r.counterexample) is None


def test_simulation_is_stronger_than_containment() -> None:
    # The textbook example: a.(b + c) versus a.b + a.c. Same behaviors; the second
    # machine commits early, so the first simulates it but not the other way round.
    spec = load_text("""
machine Late {
    output a, b, c
    initial s
    s -> t / a
    t -> u / b
    t -> u / c
    u -> u
}
machine Early {
    output a, b, c
    initial s
    s -> t / a
    s -> w / a
    t -> u / b
    w -> u / c
    u -> u
}""")
    late, early = spec.machine("Late"), spec.machine("Early")
    assert check_simulation(early, late).holds
    r = check_simulation(late, early)
    assert r.status == "fails" and r.counterexample is not None and r.pair is not None
    # A trace reaching the pair, and a last move the specification cannot match there.
    assert is_trace(late, r.counterexample) is None
    last = r.counterexample.steps[-1]
    assert not [x for x in reactions(early, r.pair[1], last.input) if x.output == last.output]
    assert len(r.counterexample.steps) == 2 and r.spec_states[0] == "s"

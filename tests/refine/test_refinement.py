"""Type refinement and language containment on the seed's machines and their mutants."""

from __future__ import annotations

import pytest

from fsmcheck.analyses.refinement import (
    check_containment,
    find_type_mismatches,
)
from fsmcheck.analyses.simulate import is_trace, reactions
from fsmcheck.engine.limits import Limits
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.machine import Machine, Symbol

from ..conftest import SPECS


def _machine(file: str, name: str) -> Machine:
    return load_file(SPECS / file).machine(name)


def spec_cannot(spec: Machine, behavior: tuple[tuple[Symbol, Symbol], ...]) -> bool:
    """An independent subset simulation: the spec's possible states become empty."""
    current = set(spec.initial)
    for x, y in behavior:
        current = {r.target for s in current for r in reactions(spec, s, x & set(spec.inputs))
                   if r.output == y}
    return not current


def test_traffic_light_refines_light_order() -> None:
    r = check_containment(_machine("traffic_light.fsm", "TrafficLight"),
                          _machine("light_order.fsm", "LightOrder"))
    assert r.holds and r.counterexample is None
    assert r.pairs == 3  # (red,{red}), (green,{green}), (yellow,{yellow})


def test_light_order_does_not_refine_traffic_light() -> None:
    lo = _machine("light_order.fsm", "LightOrder")
    tl = _machine("traffic_light.fsm", "TrafficLight")
    r = check_containment(lo, tl)
    assert r.status == "fails"
    assert r.counterexample is not None
    assert r.counterexample.seed_notation() == "(absent, red, {sigG})"
    assert r.counterexample.final == "green"
    assert r.failing_step == 0 and r.states_before == ("red",)
    assert "at step 0" in r.message and "{red}" in r.message
    assert is_trace(lo, r.counterexample) is None
    assert spec_cannot(tl, r.behavior)


@pytest.mark.parametrize(("name", "trace", "step", "before"), [
    ("SkippedYellow", "({timeR, isCar}, red, {sigG}), ({timeG}, green, {sigR})", 1,
     ("green",)),
    ("WrongOutput", "({timeR, isCar}, red, {sigG}), ({timeG}, green, {sigY}), "
                    "({timeY}, yellow, {sigG})", 2, ("yellow",)),
])
def test_mutants_fail_with_the_shortest_counterexample(name: str, trace: str, step: int,
                                                        before: tuple[str, ...]) -> None:
    mutant = _machine("refinement.fsm", name)
    lo = _machine("light_order.fsm", "LightOrder")
    r = check_containment(mutant, lo)
    assert r.status == "fails" and r.counterexample is not None
    order = mutant.inputs
    assert r.counterexample.seed_notation(order, mutant.outputs) == trace
    assert r.failing_step == step and r.states_before == before
    assert is_trace(mutant, r.counterexample) is None
    assert spec_cannot(lo, r.behavior)
    # Shortest: no behavior of the mutant one reaction shorter escapes the spec (a
    # containment check truncated to that depth would pass). The last prefix does fit.
    assert not spec_cannot(lo, r.behavior[:-1])


def test_spec_file_checks_all_hold() -> None:
    from fsmcheck.checks import run_checks

    outcomes = list(run_checks(load_file(SPECS / "refinement.fsm")))
    assert outcomes and all(getattr(o, "status", None) == "holds" for o in outcomes)


def test_type_refinement_is_by_name_and_reported_first() -> None:
    spec = load_text("""
machine Spec {
    input a, b
    output x
    initial s
    s -> s / x
}
machine NeedsMore {
    input a, c
    output x
    initial s
    s -> s / x
}
machine Quiet {
    input a
    output y
    initial s
    s -> s / y
}
machine Ignores {
    input a
    output x, extra
    initial s
    s -> s when a / x, extra
    s -> s else / x
}""")
    s = spec.machine("Spec")
    r = check_containment(spec.machine("NeedsMore"), s)
    assert r.status == "fails" and r.counterexample is None
    assert r.type_errors == ("NeedsMore requires input 'c', which Spec's environment does "
                             "not provide",)
    assert find_type_mismatches(spec.machine("Quiet"), s) == [
        "Quiet does not produce output 'x' of Spec"]
    # May ignore input b, and may produce more outputs: compared on Spec's signals.
    assert check_containment(spec.machine("Ignores"), s).holds


def test_behaviors_are_compared_on_the_spec_signals() -> None:
    spec = load_text("""
machine Spec {
    input a, b
    output x
    initial s
    s -> s when b / x
    s -> s else
}
machine Impl {
    input a
    output x
    initial s
    s -> s when a / x
    s -> s else
}""")
    r = check_containment(spec.machine("Impl"), spec.machine("Spec"))
    # Impl emits x on {a}, which Spec does not; the failing symbol names Spec's inputs.
    assert r.status == "fails" and r.counterexample is not None
    assert r.behavior == ((frozenset({"a"}), frozenset({"x"})),)
    assert is_trace(spec.machine("Impl"), r.counterexample) is None


def test_stuttering_machines() -> None:
    spec = load_text("""
machine Stutters {
    input go
    output on
    initial s
    stutter
    s -> s / on
}
machine Always {
    input go
    output on
    initial s
    s -> s / on
}""")
    st, al = spec.machine("Stutters"), spec.machine("Always")
    assert check_containment(st, al).status == "fails"  # absent / absent: Always emits on
    r = check_containment(al, st)
    assert r.status == "fails" and r.counterexample is not None
    assert r.counterexample.seed_notation() == "(absent, s, {on})"


def test_blocking_implementation_has_fewer_behaviors() -> None:
    spec = load_text("""
machine Spec {
    input a
    output x
    initial s
    s -> s when a / x
}
machine Impl {
    input a
    output x
    initial s
}""")
    assert check_containment(spec.machine("Impl"), spec.machine("Spec")).holds


def test_a_limit_gives_unknown() -> None:
    tl = _machine("traffic_light.fsm", "TrafficLight")
    lo = _machine("light_order.fsm", "LightOrder")
    assert check_containment(tl, lo, Limits(max_states=1)).status == "unknown"


def test_variables_are_explored_not_refused() -> None:
    spec = load_text("""
machine Counter {
    output tick
    var n : 0..3 = 0
    initial s
    s -> s when n == 3 / tick do n := 0
    s -> s else do n := n + 1
}
machine Ticker {
    output tick
    initial s
    s -> s / tick
    s -> s
}""")
    counter, ticker = spec.machine("Counter"), spec.machine("Ticker")
    assert check_containment(counter, counter).holds
    assert check_containment(counter, ticker).holds
    r = check_containment(ticker, counter)
    assert r.status == "fails" and r.counterexample is not None
    assert r.counterexample.seed_notation() == "(absent, s, {tick})"
    assert r.states_before == ("s[n=0]",)
    assert "s[n=0]" in r.message
def test_check_lines_report_failures_with_a_replayable_counterexample() -> None:
    from fsmcheck.checks import CheckOutcome, NotImplementedCheck, run_checks
    from fsmcheck.model.trace import Trace

    spec = load_text("""
machine Spec {
    input go
    output a
    initial s
    s -> s when go / a
    s -> s else
}
machine Impl {
    input go
    output a
    initial s
    s -> t when go / a
    s -> s else
    t -> t / a
    check refines Spec
    check not simulates Spec
    check not equivalent Spec
}
machine Counter {
    input go
    output a
    var n : 0..1 = 0
    initial s
    s -> s do n := 1 - n
    check refines Spec
}""")
    items = list(run_checks(spec))
    assert not any(isinstance(i, NotImplementedCheck) for i in items)
    counter = items[-1]  # Counter never emits a, so it cannot follow go / a
    assert isinstance(counter, CheckOutcome) and counter.status == "fails"
    counter_trace = Trace.from_json(counter.to_json()["counterexample"])
    assert counter_trace.seed_notation() == "({go}, s, absent)"
    assert is_trace(spec.machine("Counter"), counter_trace) is None
    refines, not_sim, not_eq = items[:3]
    assert isinstance(refines, CheckOutcome) and refines.status == "fails"
    data = refines.to_json()
    trace = Trace.from_json(data["counterexample"])
    assert trace.seed_notation() == "({go}, s, {a}), (absent, t, {a})"
    assert is_trace(spec.machine("Impl"), trace) is None
    assert isinstance(not_sim, CheckOutcome) and not_sim.status == "holds"  # t is stuck on a
    assert isinstance(not_eq, CheckOutcome) and not_eq.status == "holds"

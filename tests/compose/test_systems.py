"""Systems: lowering, cascade composition, renames, hide, async, and their checks."""

from __future__ import annotations

from pathlib import Path

import pytest

from fsmcheck.analyses.invariants import check_never, check_reachable
from fsmcheck.analyses.reachable_part import check_deterministic_reachable
from fsmcheck.analyses.simulate import is_trace, run
from fsmcheck.analyses.system_replay import is_system_trace
from fsmcheck.checks import run_check, run_checks
from fsmcheck.engine.model import StateSpace
from fsmcheck.engine.search import explore
from fsmcheck.errors import FsmError
from fsmcheck.lang.loader import load_text
from fsmcheck.model import expr as E
from fsmcheck.model.machine import ProductState
from fsmcheck.model.trace import Trace

from .helpers import broken, intersection, lights_text

A_B = """
machine A {
    input go
    output x
    initial a0
    a0 -> a1 when go / x
    a0 -> a0 else
    a1 -> a0
}
machine B {
    input x
    output y
    initial b0
    b0 -> b1 when x / y
    b0 -> b0 else
    b1 -> b0 when x
    b1 -> b1 else / y
}
"""


def system(text: str) -> object:
    return load_text(A_B + text)


def test_intersection_checks_all_hold() -> None:
    spec = intersection()
    outcomes = [o for o in run_checks(spec) if not isinstance(o, FsmError)]
    mine = [o for o in outcomes if o.check.subject == "Intersection"]
    assert [o.check.text for o in mine] == [
        "deterministic", "receptive", "never sigG && pedG", "never sigY && pedG",
        "always pedG || pedR", "reachable CycleMonitor.done",
        "reachable PedestrianLight.pedGreen"]
    assert all(o.status == "holds" for o in mine), [o.message for o in mine]


def test_cascade_drives_the_pedestrian_light_in_the_same_reaction() -> None:
    m = intersection().machine("Intersection")
    t = run(m, [frozenset()] * 8)
    assert t.blocked is None
    # Example: the first reaction, the traffic light emits sigR and the pedestrian light,
    # seeing it in the same reaction, turns green.
    assert t.steps[0].output == {"sigR", "pedG"}
    assert isinstance(t.steps[3].state, ProductState)
    assert t.steps[3].output == {"timeR", "isCar", "sigG", "pedG"} - {"pedG"} | {"pedR"}
    assert dict(t.final.parts)["TrafficLight"] == "red"  # type: ignore[attr-defined]
    assert t.to_json()["steps"][0]["state"] == {
        "Environment": "run", "TrafficLight": "red", "PedestrianLight": "pedRed",
        "CycleMonitor": "waiting"}
    assert t.to_json()["steps"][0]["vars"] == {"Environment.count": 0}
    assert Trace.from_json(t.to_json()).steps[0].state == t.steps[0].state
    assert is_system_trace(intersection().systems["Intersection"], t) is None


def test_broken_pedestrian_light_gives_a_shortest_replayed_counterexample(
        tmp_path: Path) -> None:
    spec = broken(tmp_path)
    (check,) = spec.checks
    outcome = run_check(spec, check)
    assert outcome.status == "fails"
    trace = outcome.result.counterexample
    assert trace is not None
    assert len(trace.steps) == 4  # count 0..3: green comes at the fourth reaction
    assert {"sigG", "pedG"} <= trace.steps[-1].output
    system = spec.systems["Broken"]
    assert is_system_trace(system, trace) is None
    assert is_trace(spec.machine("Broken"), trace) is None  # the flattened machine agrees
    # A trace with one output changed does not replay.
    bad = Trace((*trace.steps[:-1], type(trace.steps[-1])(
        trace.steps[-1].state, trace.steps[-1].input, frozenset({"sigG"}),
        trace.steps[-1].vars)), trace.final, trace.final_vars)
    assert is_system_trace(system, bad) is not None


def test_renamed_instances_of_one_machine_and_hide() -> None:
    spec = system("""
system Two {
    compose first = A(x -> x1), second = A(go -> go2, x -> x2)
    hide x2
    check never x1 && go2
}
""")
    s = spec.systems["Two"]
    assert s.inputs == ("go", "go2")
    assert s.outputs == ("x1",)
    space = StateSpace(s)
    assert explore(space).count == 4
    (c,) = spec.checks
    r = run_check(spec, c)
    assert r.status == "fails"  # go2 is an input, x1 an output: both can be present
    assert r.result.counterexample is not None
    assert len(r.result.counterexample.steps) == 1


def test_cascade_order_follows_dependencies_not_declaration() -> None:
    spec = system("system S {\n compose B, A\n check never x && !y && B.b0\n}")
    s = spec.systems["S"]
    assert [s.members[i].name for i in s.order] == ["A", "B"]
    (c,) = spec.checks
    assert run_check(spec, c).status == "holds"  # B sees x in the reaction A emits it


def test_a_cycle_of_instantaneous_dependencies_is_named() -> None:
    text = A_B + """
machine C {
    input y
    output go
    initial c
    c -> c when y / go
    c -> c else
}
system Loop {
    compose A, B, C
}
"""
    with pytest.raises(FsmError) as err:
        load_text(text)
    assert "cycle of instantaneous dependencies in Loop: A.x -> B.y -> C.go -> A" in \
        err.value.render()


@pytest.mark.parametrize(("body", "message"), [
    ("compose A, Nope", "unknown machine 'Nope' in system S"),
    ("compose A, A", "two members are called 'A'"),
    ("compose A, other = A", "'x' is an output of both A and other"),
    ("compose A(q -> r)", "'q' is not a signal of A"),
    ("compose A\n hide y", "cannot hide 'y'"),
    ("compose A, B\n check never Z.b0", "'Z' is not a member of S"),
    ("compose A, B\n check never B.b9", "'b9' is not a state or variable of B"),
    ("compose A, B\n check reachable b7", "'b7' is not a state of a member of S"),
    ("compose async A, B", "in an async composition outputs do not drive inputs"),
])
def test_system_errors_are_located(body: str, message: str) -> None:
    with pytest.raises(FsmError) as err:
        system(f"system S {{\n {body}\n}}")
    text = err.value.render()
    assert message in text
    assert "<string>:" in text


def test_async_composition_interleaves() -> None:
    spec = load_text(A_B + """
system S {
    compose async A, second = A(go -> go2, x -> x2)
    check never x && x2
    check reachable second.a1
}
""")
    space = StateSpace(spec.systems["S"])
    assert explore(space).count == 4
    never, reach = (run_check(spec, c) for c in spec.checks)
    assert never.status == "holds"  # one member reacts per step
    assert reach.status == "holds"
    assert reach.result.counterexample is not None
    assert is_system_trace(spec.systems["S"], reach.result.counterexample) is None
    assert is_trace(spec.machine("S"), reach.result.counterexample) is None


def test_system_determinacy_on_the_reachable_part() -> None:
    # N is not deterministic when a and b are both present; in the system a and b come
    # from members that never emit them together.
    spec = load_text("""
machine P {
    output a, b
    initial p0
    p0 -> p1 / a
    p1 -> p0 / b
}
machine N {
    input a, b
    output z
    initial n
    n -> n when a / z
    n -> n when b
    n -> n when !a && !b
}
system S {
    compose P, N
    check deterministic
}
""")
    (c,) = spec.checks
    r = run_check(spec, c)
    assert r.status == "holds"
    assert "on its reachable part" in r.message and "N is not deterministic" in r.message


def test_system_receptiveness_failure_has_a_reachable_witness_with_valuation() -> None:
    spec = load_text("""
machine Count {
    output tick
    var n : 0..3 = 0
    initial s
    s -> s when n < 3 do n := n + 1
    s -> s when n == 3 / tick
}
machine Picky {
    input tick
    initial q
    q -> q when !tick
}
system S {
    compose Count, Picky
    check receptive
}
""")
    (c,) = spec.checks
    r = run_check(spec, c)
    assert r.status == "fails"
    (w,) = r.result.witnesses
    assert w.vars == (("Count.n", 3),)
    assert w.to_json()["state"] == {"Count": "s", "Picky": "q"}
    assert "on its reachable part" in r.message


def test_extended_machine_determinacy_reports_the_reachable_part() -> None:
    spec = load_text("""
machine M {
    input go
    var n : 0..5 = 0
    initial s
    s -> s when n < 2 do n := n + 1
    s -> s when n > 3 / go2
    s -> s when n > 4
    s -> s when n == 2
    output go2
    check deterministic
}
""")
    (c,) = spec.checks
    r = run_check(spec, c)
    assert r.status == "fails"  # n == 5 enables lines 7 and 8, over all valuations
    assert "over every valuation" in r.message
    assert "on the reachable part (3 states" in r.message


def test_range_violation_is_a_failure_with_a_trace() -> None:
    spec = load_text("""
machine M {
    input go
    var n : 0..2 = 0
    initial s
    s -> s when go do n := n + 1
    s -> s else
    check never false
}
""")
    (c,) = spec.checks
    r = run_check(spec, c)
    assert r.status == "fails"
    t = r.result.counterexample
    assert t is not None and t.blocked is not None
    assert len(t.steps) == 2 and t.final_vars == (("n", 2),)
    assert "n := 3 leaves the range 0..2" in r.message


def test_never_reads_inputs_the_guards_do_not() -> None:
    spec = system("system S {\n compose A\n}")
    r = check_never(spec.systems["S"], E.And((E.Signal("go"), E.InState("a1", "A"))))
    assert r.status == "fails"
    assert r.counterexample is not None
    assert r.counterexample.steps[-1].input == {"go"}


def test_reachable_fails_when_no_run_gets_there() -> None:
    spec = system("system S {\n compose A\n}")
    r = check_reachable(spec.systems["S"], E.InState("a2", "A"))
    assert r.status == "fails" and "no run reaches" in r.message


def test_check_on_a_system_uses_the_deterministic_receptive_registry() -> None:
    r = check_deterministic_reachable(intersection().systems["Intersection"])
    assert r.status == "holds"


FEEDBACK = """
machine A {
    input y
    output x
    initial a
    a  -> a1 when y / x
    a  -> a  else   %s
    a1 -> a1        / x
}
machine B {
    input x
    output y
    initial b
    b -> b when x / y
    b -> b else
}
system Loop {
    compose A, B
    check reachable A.a1
    check never !x
}
"""


def test_a_constructive_feedback_loop_is_resolved() -> None:
    # A emits x whatever y is (must), so B sees x, emits y, and A then takes a -> a1.
    spec = load_text(FEEDBACK % "/ x")
    system = spec.systems["Loop"]
    assert system.cycles == ("A.x -> B.y -> A",)
    reach, never = (run_check(spec, c) for c in spec.checks)
    assert reach.status == "holds" and never.status == "holds"
    trace = reach.result.counterexample
    assert trace is not None and len(trace.steps) == 1
    assert trace.steps[0].output == {"x", "y"}
    assert is_system_trace(system, trace) is None
    flat = spec.machine("Loop")
    assert run(flat, [frozenset()] * 2).outputs == ({"x", "y"}, {"x", "y"})
    assert is_trace(flat, trace) is None


def test_a_feedback_loop_that_is_not_constructive_is_an_error_naming_it() -> None:
    # Both "x and y present" and "both absent" are consistent; neither is constructive.
    with pytest.raises(FsmError) as err:
        load_text(FEEDBACK % "")
    text = err.value.render()
    assert ("cycle of instantaneous dependencies in Loop: A.x -> B.y -> A; it is not "
            "constructive in state (a, b) on input absent: x, y can be neither") in text


def test_async_composition_of_two_members_is_not_deterministic() -> None:
    spec = load_text(A_B + """
system S {
    compose async A, second = A(go -> go2, x -> x2)
    check deterministic
    check receptive
}
""")
    det, rec = (run_check(spec, c) for c in spec.checks)
    assert det.status == "fails"
    assert "A (line 7) and second (line 7) can each react (interleaving)" in det.message
    assert rec.status == "holds"


def test_a_system_composes_again() -> None:
    spec = load_text(lights_text(2, 2) + """
machine Watch {
    input sigG1, sigG2
    output both
    initial w
    w -> w when sigG1 && sigG2 / both
    w -> w else
}
system Both {
    compose Lights, Watch
    check reachable Lights.l2.green
    check never both && Lights.l1.t == 1
}
""")
    both = spec.systems["Both"]
    assert explore(StateSpace(both)).count == 36
    reach, never = (run_check(spec, c) for c in spec.checks)
    assert reach.status == "holds"
    assert never.status == "fails"  # light 1 green for a step already while 2 turns green
    assert never.result.counterexample is not None
    assert is_system_trace(both, never.result.counterexample) is None


def test_a_variable_only_one_member_has_may_be_written_alone() -> None:
    text = """
machine Count {
    output tick
    var n : 0..3 = 0
    initial s
    s -> s when n < 3 do n := n + 1
    s -> s when n == 3 / tick do n := 0
}
machine Idle {
    initial i
    i -> i
}
system S {
    compose Count, Idle
    check always n <= 3
    check never n == 3 && !tick
    check reachable i
}
"""
    spec = load_text(text)
    assert spec.checks[0].arg == E.Compare("<=", E.Var("Count.n"), E.IntLit(3))
    assert [run_check(spec, c).status for c in spec.checks] == ["holds", "holds", "holds"]

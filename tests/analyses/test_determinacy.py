"""Determinacy and receptiveness on hand-written machines: witnesses, lines, variables."""

from __future__ import annotations

from fsmcheck.analyses.determinacy import check_deterministic, check_receptive, find_unreceptive
from fsmcheck.lang.loader import load_text
from fsmcheck.model import expr as E
from fsmcheck.model.expr import holds
from fsmcheck.model.machine import Machine, Transition


def test_witness_names_the_overlapping_lines_in_seed_notation() -> None:
    m = load_text("""machine BrokenLight {
    input  timeR, timeG, timeY, isCar
    output sigR, sigG, sigY
    initial red

    red    -> green  when timeR && isCar  / sigG
    red    -> red    when !timeR          / sigR
    red    -> yellow when isCar           / sigY
    green  -> green
    yellow -> yellow
}""").machine("BrokenLight")
    det = check_deterministic(m)
    assert det.status == "fails"
    assert det.message == "BrokenLight is not deterministic: overlapping guards in red"
    assert [w.describe(m.inputs) for w in det.witnesses] == [
        "update(red, {timeR, isCar}) enables lines 6 and 8",
        "update(red, {isCar}) enables lines 7 and 8",
    ]
    rec = check_receptive(m)
    assert rec.message == "BrokenLight is not receptive: no transition for some input in red"
    assert [w.describe(m.inputs) for w in rec.witnesses] == [
        "update(red, {timeR}) enables no transition"]


def test_a_state_without_transitions_is_not_receptive_on_absent() -> None:
    m = load_text("machine M {\n input a\n initial s\n s -> t when a\n}").machine("M")
    assert [w.describe() for w in check_receptive(m).witnesses] == [
        "update(s, absent) enables no transition",
        "update(t, absent) enables no transition"]


def test_stutter_covers_absent_only() -> None:
    m = load_text("""machine M {
    input a, b
    initial s
    stutter
    s -> s when a
    s -> s when !b
}""").machine("M")
    # on absent only the stuttering reaction: neither the overlap of the two guards nor
    # a gap is reported there; on {b} nothing is enabled, on {a} both are.
    assert [w.describe() for w in check_deterministic(m).witnesses] == [
        "update(s, {a}) enables lines 5 and 6"]
    assert [w.describe() for w in check_receptive(m).witnesses] == [
        "update(s, {b}) enables no transition"]
    plain = load_text("machine M {\n input a\n initial s\n s -> s when a\n}").machine("M")
    assert not check_receptive(plain).holds
    stuttering = load_text("machine M {\n input a\n initial s\n stutter\n s -> s when a\n}"
                           ).machine("M")
    assert check_receptive(stuttering).holds


def test_variables_are_free_within_their_ranges() -> None:
    m = load_text("""machine Counter {
    output tick
    var count : 0..3 = 0
    initial run
    run -> run when count < 2 / tick do count := count + 1
    run -> run when count >= 1 && count < 3 do count := 0
}""").machine("Counter")
    (w,) = check_deterministic(m).witnesses
    assert w.vars == (("count", 1),) and w.transitions == (5, 6)
    assert w.describe() == "update(run with count=1, absent) enables lines 5 and 6"
    assert w.to_json() == {"state": "run", "input": [], "transitions": [5, 6],
                           "vars": {"count": 1}}
    (gap,) = check_receptive(m).witnesses
    assert gap.vars == (("count", 3),) and gap.transitions == ()
    fixed = load_text("machine C {\n var n : 0..3 = 0\n initial s\n s -> s when n < 2\n"
                      " s -> s when n >= 2\n}").machine("C")
    assert check_deterministic(fixed).message == (
        "C is deterministic (decided over every valuation of its variables within their "
        "ranges)")


def test_forty_inputs_are_decided_without_enumeration() -> None:
    """2^40 input symbols: only an answer over the guard formulas can finish here."""
    n = 40
    names = [f"i{k}" for k in range(n)]
    lines = [f"    s -> s when {' && '.join(f'!{p}' for p in names[:k])}"
             f"{' && ' if k else ''}{names[k]} / o" for k in range(n)]
    text = ("machine Wide {\n" f"    input {', '.join(names)}\n    output o\n    initial s\n"
            + "\n".join(lines) + "\n    s -> s else\n}\n")
    m = load_text(text).machine("Wide")
    assert check_deterministic(m).holds and check_receptive(m).holds
    # drop the '!i0 &&' of the last guard: exactly i0 and i39 present enables lines 5 and 44
    overlapping = text.replace(f"when !i0 && {' && '.join(f'!{p}' for p in names[1:n - 1])}",
                               f"when {' && '.join(f'!{p}' for p in names[1:n - 1])}")
    m2 = load_text(overlapping).machine("Wide")
    (w,) = check_deterministic(m2).witnesses
    assert w.input == frozenset({"i0", "i39"}) and w.transitions == (5, 44)
    assert all(holds(t.guard, w.input) for t in m2.transitions if t.line in w.transitions)


def test_several_initial_states() -> None:
    m = load_text("machine M {\n initial a, b\n a -> a\n b -> b\n}").machine("M")
    r = check_deterministic(m)
    assert r.message == "M is not deterministic: 2 initial states"
    assert [w.to_json() for w in r.witnesses] == [
        {"state": None, "input": [], "transitions": [], "initial": ["a", "b"]}]




def test_witnesses_do_not_depend_on_earlier_queries() -> None:
    """z3's first model depends on everything asked before in the process (in this loop
    the witness of M used to flip between {a} and {c} after a few rounds); witnesses are
    canonical, so the same machine always gets the same one."""
    a, b, c = E.Signal("a"), E.Signal("b"), E.Signal("c")
    m = Machine("M", ("a", "b", "c"), ("x", "y"), ("s0",), ("s0",),
                (Transition("s0", "s0", E.Not(E.Or((a, c, E.FALSE)))),), stutter=True)
    seen = set()
    for k in range(30):
        seen.add(find_unreceptive(m)[0].input)
        g = E.And((a, E.Not(b))) if k % 2 else E.Or((c, b))
        find_unreceptive(Machine("P", ("a", "b", "c"), (), ("s",), ("s",),
                                 (Transition("s", "s", g),)))
    assert seen == {frozenset({"c"})}  # a is decided first: absent whenever it can be
